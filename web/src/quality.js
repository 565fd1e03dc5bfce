// Per-triangle angle classes of a triangle soup (9 floats per triangle), with
// the definitions of core/quality/mesh_quality.cpp so the counts under each
// view agree with the report: corner angles by atan2(|cross|, dot), a tolerance
// of 1e-6° on the bound, degenerate triangles counted as obtuse.
import { inSlices } from './slices.js';

export const OK = 0;
export const BELOW_MIN = 1;
export const OBTUSE = 2;

const TOLERANCE_DEG = 1e-6;
const DEGENERATE_CROSS_REL = 1e-14;
const RAD_TO_DEG = 180 / Math.PI;

function crossNorm(ux, uy, uz, vx, vy, vz) {
  const cx = uy * vz - uz * vy;
  const cy = uz * vx - ux * vz;
  const cz = ux * vy - uy * vx;
  return Math.sqrt(cx * cx + cy * cy + cz * cz);
}

// Classifies the triangles [from, to) into q (see classifyTriangles).
function classifyRange(pos, from, to, minAngleDeg, maxAngleDeg, q) {
  const { classes } = q;
  let { obtuse, belowMin, minDeg, maxDeg } = q;
  for (let f = from, i = 9 * from; f < to; ++f, i += 9) {
    const ax = pos[i], ay = pos[i + 1], az = pos[i + 2];
    const bx = pos[i + 3], by = pos[i + 4], bz = pos[i + 5];
    const cx = pos[i + 6], cy = pos[i + 7], cz = pos[i + 8];
    const abx = bx - ax, aby = by - ay, abz = bz - az;
    const bcx = cx - bx, bcy = cy - by, bcz = cz - bz;
    const cax = ax - cx, cay = ay - cy, caz = az - cz;
    // Corner k is spanned by the two edges leaving it.
    const crossA = crossNorm(abx, aby, abz, -cax, -cay, -caz);
    const crossB = crossNorm(bcx, bcy, bcz, -abx, -aby, -abz);
    const crossC = crossNorm(cax, cay, caz, -bcx, -bcy, -bcz);
    const lab = abx * abx + aby * aby + abz * abz;
    const lbc = bcx * bcx + bcy * bcy + bcz * bcz;
    const lca = cax * cax + cay * cay + caz * caz;
    // The corner opposite the longest edge has the least cancellation (as in core).
    let longest = lbc;
    let cross = crossA;
    if (lca > longest) (longest = lca), (cross = crossB);
    if (lab > longest) (longest = lab), (cross = crossC);
    const degenerate = lab === 0 || lbc === 0 || lca === 0 || !(cross > DEGENERATE_CROSS_REL * longest);
    let lo = 0;
    let hi = 180;
    if (!degenerate) {
      const a = Math.atan2(crossA, -(abx * cax + aby * cay + abz * caz)) * RAD_TO_DEG;
      const b = Math.atan2(crossB, -(bcx * abx + bcy * aby + bcz * abz)) * RAD_TO_DEG;
      const c = Math.atan2(crossC, -(cax * bcx + cay * bcy + caz * bcz)) * RAD_TO_DEG;
      lo = Math.min(a, b, c);
      hi = Math.max(a, b, c);
    }
    if (lo < minDeg) minDeg = lo;
    if (hi > maxDeg) maxDeg = hi;
    // Counted apart, as in the report; a triangle that is both shows as obtuse.
    const isObtuse = hi > maxAngleDeg + TOLERANCE_DEG;
    const isBelow = lo < minAngleDeg - TOLERANCE_DEG;
    obtuse += isObtuse;
    belowMin += isBelow;
    classes[f] = isObtuse ? OBTUSE : isBelow ? BELOW_MIN : OK;
  }
  Object.assign(q, { obtuse, belowMin, minDeg, maxDeg });
}

function emptyClasses(faces) {
  return { classes: new Uint8Array(faces), faces, obtuse: 0, belowMin: 0, minDeg: 180, maxDeg: 0 };
}

function finished(q) {
  if (!q.faces) Object.assign(q, { minDeg: NaN, maxDeg: NaN });
  return q;
}

// Returns {classes: Uint8Array per triangle, faces, obtuse, belowMin, minDeg, maxDeg}.
export function classifyTriangles(pos, minAngleDeg, maxAngleDeg) {
  const q = emptyClasses(Math.floor(pos.length / 9));
  classifyRange(pos, 0, q.faces, minAngleDeg, maxAngleDeg, q);
  return finished(q);
}

// The same a slice at a time (web/src/slices.js), for big meshes: resolves to
// what classifyTriangles returns.
export async function classifyTrianglesInSlices(pos, minAngleDeg, maxAngleDeg) {
  const q = emptyClasses(Math.floor(pos.length / 9));
  await inSlices(q.faces, (from, to) => classifyRange(pos, from, to, minAngleDeg, maxAngleDeg, q));
  return finished(q);
}

// sRGB bytes of each class; the legend's swatches in style.css use the same.
export const CLASS_COLOURS = {
  [OK]: [214, 214, 208],
  [BELOW_MIN]: [64, 150, 230],
  [OBTUSE]: [255, 92, 170],
};

// Per-vertex colours (3 bytes per vertex, 3 vertices per triangle) of the classes.
export function classColours(classes, out = new Uint8Array(classes.length * 9)) {
  // Each class's 9 bytes, a triangle's three vertices.
  const rgb = [OK, BELOW_MIN, OBTUSE].map((c) => Uint8Array.from({ length: 9 }, (_, k) => CLASS_COLOURS[c][k % 3]));
  for (let f = 0, i = 0; f < classes.length; ++f) {
    const c = rgb[classes[f]];
    for (let k = 0; k < 9; ++k) out[i++] = c[k];
  }
  return out;
}
