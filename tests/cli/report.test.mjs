// `nonobtuse report` against an independent evaluation of the same files.
import assert from 'node:assert/strict';
import { test } from 'node:test';
import { evaluate, readGlb, readObj } from '../tools/mesh_eval.mjs';
import { makeValidator } from '../tools/validate_json.mjs';
import { mesh, models, run } from './helpers.mjs';

const validate = makeValidator();
const exactKeys = ['vertices', 'unreferenced_vertices', 'faces', 'boundary_edges', 'non_manifold_edges',
  'euler_characteristic', 'obtuse_triangles', 'triangles_below_min_angle'];

function report(...args) {
  const r = run('report', ...args);
  assert.equal(r.code, 0, r.stderr);
  const j = JSON.parse(r.stdout);
  assert.deepEqual(validate('mesh_report', j), []);
  return j;
}

for (const model of models) {
  for (const [file, reader] of [[`${model}.obj`, readObj], [`${model}.glb`, readGlb]]) {
    test(`report ${file} matches the independent evaluator`, () => {
      const j = report(mesh(file));
      const ref = evaluate(reader(mesh(file)));
      for (const k of exactKeys) assert.equal(j[k], ref[k], `${file}: ${k}`);
      assert.ok(Math.abs(j.min_angle_deg - ref.min_angle_deg) < 1e-3, `${file}: min angle ${j.min_angle_deg} vs ${ref.min_angle_deg}`);
      assert.ok(Math.abs(j.max_angle_deg - ref.max_angle_deg) < 1e-3, `${file}: max angle ${j.max_angle_deg} vs ${ref.max_angle_deg}`);
      const histogram = j.angle_histogram.reduce((s, b) => s + b.count, 0);
      assert.equal(histogram, 3 * j.faces);
    });
  }
}

test('report of a Draco GLB has the counts of its OBJ', () => {
  for (const model of models) {
    const j = report(mesh(`${model}.draco.glb`));
    const o = report(mesh(`${model}.obj`));
    assert.equal(j.faces, o.faces, model);
    assert.equal(j.vertices, o.vertices - o.unreferenced_vertices, `${model}: Draco drops unreferenced vertices`);
    assert.equal(j.boundary_edges, o.boundary_edges, model);
  }
});

test('report --min-angle changes the below-min count and the bound', () => {
  const a = report(mesh('spot.obj'), '--min-angle', '10');
  assert.equal(a.triangles_below_min_angle, 0);
  assert.deepEqual(a.angle_bound_deg, [10, 90]);
  const ref = evaluate(readObj(mesh('spot.obj')), 40, 90);
  const b = report(mesh('spot.obj'), '--min-angle', '40');
  assert.equal(b.triangles_below_min_angle, ref.triangles_below_min_angle);
});

test('report --ref: Hausdorff of a file against itself is 0, against its float32 copy tiny', () => {
  const same = report(mesh('spot.obj'), '--ref', mesh('spot.obj'));
  // Zero up to the rounding of a closest-point computation in double precision.
  assert.ok(same.hausdorff_percent_bbox < 1e-12, `${same.hausdorff_percent_bbox}`);
  assert.ok(same.rms_percent_bbox < 1e-12);
  const glb = report(mesh('fandisk.glb'), '--ref', mesh('fandisk.obj'));
  assert.ok(glb.hausdorff_percent_bbox < 1e-4, `${glb.hausdorff_percent_bbox}`);
  assert.ok(glb.hausdorff > 0);
  const draco = report(mesh('fandisk.draco.glb'), '--ref', mesh('fandisk.obj'));
  // 14-bit quantisation: at most about half a step per axis, far below 0.01 % of the diagonal.
  assert.ok(draco.hausdorff_percent_bbox > glb.hausdorff_percent_bbox);
  assert.ok(draco.hausdorff_percent_bbox < 1e-2, `${draco.hausdorff_percent_bbox}`);
});
