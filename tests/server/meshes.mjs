// Small meshes built in memory: a valid tetrahedron GLB for fast requests, and
// broken variants for the bad-upload tests.

function pad4(buf, fill) {
  const n = (4 - (buf.length % 4)) % 4;
  return n ? Buffer.concat([buf, Buffer.alloc(n, fill)]) : buf;
}

// A GLB with one primitive. `positions` flat xyz, `indices` flat; `patch(json)` may edit the document.
export function makeGlb({ positions, indices, mode = 4, patch } = {}) {
  const pos = Buffer.from(new Float32Array(positions).buffer);
  const idx = pad4(Buffer.from(new Uint16Array(indices).buffer), 0);
  const bin = Buffer.concat([pos, idx]);
  const min = [0, 1, 2].map((k) => Math.min(...positions.filter((_, i) => i % 3 === k)));
  const max = [0, 1, 2].map((k) => Math.max(...positions.filter((_, i) => i % 3 === k)));
  const doc = {
    asset: { version: '2.0', generator: 'nonobtuse tests' },
    buffers: [{ byteLength: bin.length }],
    bufferViews: [
      { buffer: 0, byteOffset: 0, byteLength: pos.length, target: 34962 },
      { buffer: 0, byteOffset: pos.length, byteLength: indices.length * 2, target: 34963 },
    ],
    accessors: [
      { bufferView: 0, componentType: 5126, count: positions.length / 3, type: 'VEC3', min, max },
      { bufferView: 1, componentType: 5123, count: indices.length, type: 'SCALAR' },
    ],
    meshes: [{ primitives: [{ attributes: { POSITION: 0 }, indices: 1, mode }] }],
    nodes: [{ mesh: 0 }],
    scenes: [{ nodes: [0] }],
    scene: 0,
  };
  if (patch) patch(doc);
  const json = pad4(Buffer.from(JSON.stringify(doc)), 0x20);
  const header = Buffer.alloc(12);
  header.write('glTF', 0, 'ascii');
  header.writeUInt32LE(2, 4);
  header.writeUInt32LE(12 + 8 + json.length + 8 + bin.length, 8);
  const chunk = (type, data) => {
    const h = Buffer.alloc(8);
    h.writeUInt32LE(data.length, 0);
    h.write(type, 4, 'ascii');
    return Buffer.concat([h, data]);
  };
  return Buffer.concat([header, chunk('JSON', json), chunk('BIN\0', bin)]);
}

// A regular tetrahedron (4 vertices, 4 faces), outward-facing.
export const tetraPositions = [1, 1, 1, -1, -1, 1, -1, 1, -1, 1, -1, -1];
export const tetraIndices = [0, 1, 2, 0, 3, 1, 0, 2, 3, 1, 3, 2];

export function tetraGlb(patch) {
  return makeGlb({ positions: tetraPositions, indices: tetraIndices, patch });
}

// The same mesh as a .gltf with its buffer as a data: URI.
export function tetraGltf() {
  const glb = tetraGlb();
  const jsonLen = glb.readUInt32LE(12);
  const doc = JSON.parse(glb.subarray(20, 20 + jsonLen).toString());
  const bin = glb.subarray(20 + jsonLen + 8);
  doc.buffers[0].uri = `data:application/octet-stream;base64,${bin.toString('base64')}`;
  return Buffer.from(JSON.stringify(doc));
}

// The glTF JSON and BIN chunks of a GLB.
export function glbChunks(glb) {
  const jsonLen = glb.readUInt32LE(12);
  const json = JSON.parse(glb.subarray(20, 20 + jsonLen).toString());
  const binLen = glb.readUInt32LE(20 + jsonLen);
  const bin = glb.subarray(28 + jsonLen, 28 + jsonLen + binLen);
  return { json, bin };
}

// The Draco bitstream of the first KHR_draco_mesh_compression primitive: a raw .drc file.
export function dracoBitstream(glb) {
  const { json, bin } = glbChunks(glb);
  const ext = json.meshes[0].primitives[0].extensions.KHR_draco_mesh_compression;
  const view = json.bufferViews[ext.bufferView];
  return bin.subarray(view.byteOffset ?? 0, (view.byteOffset ?? 0) + view.byteLength);
}
