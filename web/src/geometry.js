// Meshes as the page draws and measures them: one triangle soup per file, a
// Float32Array of 9 floats per triangle in world space, whatever the file's
// nodes, primitives and indices were.
import { Matrix4, Vector3 } from 'three';
import { DRACOLoader } from 'three/addons/loaders/DRACOLoader.js';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

let draco = null;
function dracoLoader() {
  if (!draco) {
    draco = new DRACOLoader();
    // Served beside the page (web/build.mjs copies three's decoder): no CDN.
    draco.setDecoderPath(document.querySelector('meta[name="draco-decoder-path"]').content);
  }
  return draco;
}

function soupOf(geometry, matrix, out, offset) {
  const position = geometry.getAttribute('position');
  const index = geometry.getIndex();
  const count = index ? index.count : position.count;
  const v = new Vector3();
  for (let k = 0; k + 2 < count; k += 3) {
    for (let j = 0; j < 3; ++j) {
      const i = index ? index.getX(k + j) : k + j;
      v.fromBufferAttribute(position, i).applyMatrix4(matrix);
      out[offset++] = v.x;
      out[offset++] = v.y;
      out[offset++] = v.z;
    }
  }
  return offset;
}

function triangleCount(geometry) {
  const index = geometry.getIndex();
  return Math.floor((index ? index.count : geometry.getAttribute('position').count) / 3);
}

function soupOfScene(scene) {
  scene.updateMatrixWorld(true);
  const parts = [];
  scene.traverse((o) => {
    // Triangle meshes only: glTF points and lines have no angles to show.
    if (o.isMesh && !o.isPoints && !o.isLine && o.geometry?.getAttribute('position')) parts.push(o);
  });
  const total = parts.reduce((n, m) => n + triangleCount(m.geometry), 0);
  const out = new Float32Array(total * 9);
  let offset = 0;
  for (const m of parts) offset = soupOf(m.geometry, m.matrixWorld, out, offset);
  return out;
}

function parseGltf(buffer) {
  const loader = new GLTFLoader();
  loader.setDRACOLoader(dracoLoader());
  return new Promise((resolve, reject) => loader.parse(buffer, '', (gltf) => resolve(gltf.scene), reject));
}

function parseDraco(buffer) {
  return new Promise((resolve, reject) => dracoLoader().parse(buffer, resolve, reject));
}

// The file's triangles, or an Error saying why they could not be read.
export async function loadTriangles(buffer, format) {
  try {
    if (format === 'drc') {
      const geometry = await parseDraco(buffer);
      const out = new Float32Array(triangleCount(geometry) * 9);
      soupOf(geometry, new Matrix4(), out, 0);
      return out;
    }
    return soupOfScene(await parseGltf(buffer));
  } catch (err) {
    throw new Error(`the browser could not read this ${format} file: ${err?.message ?? err}`);
  }
}
