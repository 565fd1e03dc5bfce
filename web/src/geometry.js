// Meshes as the page draws and measures them: one triangle soup per file, a
// Float32Array of 9 floats per triangle in world space, whatever the file's
// nodes, primitives and indices were (the angle view and its counts); and the
// file's scene as three's loaders read it, with its materials, textures, UVs,
// vertex colours and skins (the material view).
import { Matrix4, Mesh, MeshStandardMaterial, Vector3 } from 'three';
import { DRACOLoader } from 'three/addons/loaders/DRACOLoader.js';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { inSlices } from './slices.js';

let draco = null;
function dracoLoader() {
  if (!draco) {
    draco = new DRACOLoader();
    // Served beside the page (web/build.mjs copies three's decoder): no CDN.
    draco.setDecoderPath(document.querySelector('meta[name="draco-decoder-path"]').content);
  }
  return draco;
}

// Appends the world-space triangles of `geometry` to `out` at `offset`; resolves to the new offset.
async function soupOf(geometry, matrix, out, offset) {
  const position = geometry.getAttribute('position');
  const index = geometry.getIndex();
  const count = index ? index.count : position.count;
  const ids = index?.array;
  const v = new Vector3();
  const e = matrix.elements;
  // Plain float positions read straight from their array; anything else
  // (interleaved, quantized) through three's accessors.
  const plain = position.isBufferAttribute && !position.isInterleavedBufferAttribute && !position.normalized && position.itemSize === 3 && position.array instanceof Float32Array;
  const p = position.array;
  await inSlices(Math.floor(count / 3), (from, to) => {
    let o = offset + from * 9;
    for (let k = from * 3; k < to * 3; ++k) {
      const i = ids ? ids[k] : k;
      let x, y, z;
      if (plain) {
        x = p[3 * i];
        y = p[3 * i + 1];
        z = p[3 * i + 2];
      } else {
        v.fromBufferAttribute(position, i);
        (x = v.x), (y = v.y), (z = v.z);
      }
      const w = 1 / (e[3] * x + e[7] * y + e[11] * z + e[15]);
      out[o++] = (e[0] * x + e[4] * y + e[8] * z + e[12]) * w;
      out[o++] = (e[1] * x + e[5] * y + e[9] * z + e[13]) * w;
      out[o++] = (e[2] * x + e[6] * y + e[10] * z + e[14]) * w;
    }
  });
  return offset + Math.floor(count / 3) * 9;
}

function triangleCount(geometry) {
  const index = geometry.getIndex();
  return Math.floor((index ? index.count : geometry.getAttribute('position').count) / 3);
}

async function soupOfScene(scene) {
  scene.updateMatrixWorld(true);
  const parts = [];
  scene.traverse((o) => {
    // Triangle meshes only: glTF points and lines have no angles to show.
    if (o.isMesh && !o.isPoints && !o.isLine && o.geometry?.getAttribute('position')) parts.push(o);
  });
  const total = parts.reduce((n, m) => n + triangleCount(m.geometry), 0);
  const out = new Float32Array(total * 9);
  let offset = 0;
  for (const m of parts) offset = await soupOf(m.geometry, m.matrixWorld, out, offset);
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
      await soupOf(geometry, new Matrix4(), out, 0);
      const material = new MeshStandardMaterial({
        vertexColors: Boolean(geometry.getAttribute('color')),
        // As GLTFLoader does for a primitive without NORMAL.
        flatShading: !geometry.getAttribute('normal'),
      });
      return { soup: out, scene: new Mesh(geometry, material) };
    }
    const scene = await parseGltf(buffer);
    return { soup: await soupOfScene(scene), scene };
  } catch (err) {
    throw new Error(`the browser could not read this ${format} file: ${err?.message ?? err}`);
  }
}
