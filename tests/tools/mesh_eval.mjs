// An evaluator independent of the C++ core, for cross-checking its reports:
// parses OBJ and (uncompressed) GLB itself and measures angles with the law of
// cosines (acos), where the core uses atan2.
import { readFileSync } from 'node:fs';

export function readObj(file) {
  const positions = [];
  const faces = [];
  for (const line of readFileSync(file, 'utf8').split('\n')) {
    const t = line.trim().split(/\s+/);
    if (t[0] === 'v') positions.push([+t[1], +t[2], +t[3]]);
    if (t[0] === 'f') {
      const idx = t.slice(1).map((s) => {
        const i = parseInt(s.split('/')[0], 10);
        return i < 0 ? positions.length + i : i - 1;
      });
      for (let k = 1; k + 1 < idx.length; ++k) faces.push([idx[0], idx[k], idx[k + 1]]);
    }
  }
  return { positions, faces };
}

export function readGlb(file) {
  const b = readFileSync(file);
  if (b.readUInt32LE(0) !== 0x46546c67) throw new Error(`${file}: not a GLB`);
  const jsonLength = b.readUInt32LE(12);
  const doc = JSON.parse(b.subarray(20, 20 + jsonLength).toString('utf8'));
  const binStart = 20 + jsonLength + 8;
  const bin = b.subarray(binStart, binStart + b.readUInt32LE(20 + jsonLength));
  const view = (accessor) => {
    const a = doc.accessors[accessor];
    const v = doc.bufferViews[a.bufferView];
    return { a, offset: (v.byteOffset ?? 0) + (a.byteOffset ?? 0), stride: v.byteStride };
  };
  const positions = [];
  const faces = [];
  for (const mesh of doc.meshes) {
    for (const prim of mesh.primitives) {
      if ((prim.mode ?? 4) !== 4) continue;
      if (prim.extensions?.KHR_draco_mesh_compression) throw new Error('Draco is not handled here');
      const base = positions.length;
      const p = view(prim.attributes.POSITION);
      const stride = p.stride ?? 12;
      for (let i = 0; i < p.a.count; ++i) {
        const o = p.offset + i * stride;
        positions.push([bin.readFloatLE(o), bin.readFloatLE(o + 4), bin.readFloatLE(o + 8)]);
      }
      const ix = view(prim.indices);
      const size = { 5121: 1, 5123: 2, 5125: 4 }[ix.a.componentType];
      const read = (i) => {
        const o = ix.offset + i * size;
        return size === 1 ? bin.readUInt8(o) : size === 2 ? bin.readUInt16LE(o) : bin.readUInt32LE(o);
      };
      for (let t = 0; t < ix.a.count / 3; ++t) {
        faces.push([base + read(3 * t), base + read(3 * t + 1), base + read(3 * t + 2)]);
      }
    }
  }
  return { positions, faces };
}

const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const len = (a) => Math.sqrt(dot(a, a));

function corner(p, q, r) {
  const u = sub(q, p);
  const v = sub(r, p);
  const c = dot(u, v) / (len(u) * len(v));
  return (Math.acos(Math.min(1, Math.max(-1, c))) * 180) / Math.PI;
}

export function evaluate({ positions, faces }, minBound = 30, maxBound = 90) {
  let minAngle = 180;
  let maxAngle = 0;
  let obtuse = 0;
  let belowMin = 0;
  const edges = new Map();
  const used = new Set();
  for (const [a, b, c] of faces) {
    const P = positions[a];
    const Q = positions[b];
    const R = positions[c];
    const angles = [corner(P, Q, R), corner(Q, R, P), corner(R, P, Q)];
    const lo = Math.min(...angles);
    const hi = Math.max(...angles);
    minAngle = Math.min(minAngle, lo);
    maxAngle = Math.max(maxAngle, hi);
    if (hi > maxBound + 1e-6) ++obtuse;
    if (lo < minBound - 1e-6) ++belowMin;
    for (const [x, y] of [[a, b], [b, c], [c, a]]) {
      const key = Math.min(x, y) * 4294967296 + Math.max(x, y);
      edges.set(key, (edges.get(key) ?? 0) + 1);
    }
    used.add(a).add(b).add(c);
  }
  let boundary = 0;
  let nonManifold = 0;
  for (const n of edges.values()) {
    if (n === 1) ++boundary;
    if (n > 2) ++nonManifold;
  }
  return {
    vertices: positions.length,
    unreferenced_vertices: positions.length - used.size,
    faces: faces.length,
    boundary_edges: boundary,
    non_manifold_edges: nonManifold,
    euler_characteristic: used.size - edges.size + faces.length,
    min_angle_deg: minAngle,
    max_angle_deg: maxAngle,
    obtuse_triangles: obtuse,
    triangles_below_min_angle: belowMin,
  };
}
