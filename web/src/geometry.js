// Meshes as the page draws and measures them: one triangle soup per file, a
// Float32Array of 9 floats per triangle in world space, whatever the file's
// nodes, primitives and indices were (the angle view and its counts); and the
// file's scene as three's loaders read it, with its materials, textures, UVs,
// vertex colours and skins (the material view).
import { Matrix4, Mesh, MeshStandardMaterial, Vector3 } from 'three';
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

// The file as {soup, scene}: its triangles, and the Object3D three loaded
// (a .drc has no material: its mesh gets a plain one, with its colours if any);
// or an Error saying why it could not be read.
export async function loadModel(buffer, format) {
  try {
    if (format === 'drc') {
      const geometry = await parseDraco(buffer);
      const out = new Float32Array(triangleCount(geometry) * 9);
      soupOf(geometry, new Matrix4(), out, 0);
      const material = new MeshStandardMaterial({
        vertexColors: Boolean(geometry.getAttribute('color')),
        // As GLTFLoader does for a primitive without NORMAL.
        flatShading: !geometry.getAttribute('normal'),
      });
      return { soup: out, scene: new Mesh(geometry, material) };
    }
    const scene = await parseGltf(buffer);
    return { soup: soupOfScene(scene), scene };
  } catch (err) {
    throw new Error(`the browser could not read this ${format} file: ${err?.message ?? err}`);
  }
}
