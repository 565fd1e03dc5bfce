// `nonobtuse remesh` end to end: files the Khronos validator accepts, reports
// that follow the schema, the geometry kept where the method keeps it.
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { test } from 'node:test';
import { makeValidator } from '../tools/validate_json.mjs';
import { mesh, models, run, tempDir, validateGltf } from './helpers.mjs';

const validate = makeValidator();

test('remesh --method none on every shared Draco GLB: valid glTF, same triangles', (t) => {
  const dir = tempDir(t);
  const outputs = [];
  for (const model of models) {
    for (const [ext, extra] of [['glb', []], ['gltf', []], ['draco.glb', ['--draco']]]) {
      const out = path.join(dir, `${model}.${ext}`);
      const rep = path.join(dir, `${model}.${ext}.json`);
      const r = run('remesh', '--method', 'none', mesh(`${model}.draco.glb`), '-o', out, '--report', rep, '-q', ...extra);
      assert.equal(r.code, 0, r.stderr);
      const report = JSON.parse(readFileSync(rep, 'utf8'));
      assert.deepEqual(validate('run_report', report), [], `${model}.${ext}`);
      assert.equal(report.output.faces, report.input.faces);
      assert.equal(report.method, 'none');
      for (const stage of ['read', 'remesh', 'report', 'write', 'total']) assert.ok(stage in report.timings_ms);
      const back = JSON.parse(run('report', out).stdout);
      assert.equal(back.faces, report.input.faces, `${model}.${ext}: faces read back`);
      assert.equal(back.obtuse_triangles, report.output.obtuse_triangles, `${model}.${ext}: report describes the file`);
      if (ext === 'draco.glb') {
        assert.equal(report.encoding.draco, true);
        assert.equal(report.encoding.position_bits, 16);
        assert.ok(report.error.hausdorff_percent_bbox < 1e-2);
      } else {
        assert.equal(report.encoding.max_position_shift, 0, `${model}.${ext}: method none keeps every position`);
        assert.ok(report.error.hausdorff_percent_bbox < 1e-12, `${model}.${ext}`);
      }
      outputs.push(out);
    }
  }
  const results = validateGltf(outputs);
  for (const out of outputs) {
    assert.ok(results[out], `validator ran on ${out}`);
    assert.equal(results[out].errors, 0, `${out}: ${results[out].messages.join('; ')}`);
  }
});

test('remesh writes the simple formats, and they read back the same', (t) => {
  const dir = tempDir(t);
  const ref = JSON.parse(run('report', mesh('spot.obj')).stdout);
  for (const ext of ['obj', 'ply', 'off', 'stl']) {
    const out = path.join(dir, `spot.${ext}`);
    const r = run('remesh', '--method', 'none', mesh('spot.obj'), '-o', out, '-q');
    assert.equal(r.code, 0, r.stderr);
    const back = JSON.parse(run('report', out).stdout);
    assert.equal(back.faces, ref.faces, ext);
    assert.equal(back.vertices, ref.vertices, ext);
    assert.equal(back.obtuse_triangles, ref.obtuse_triangles, ext);
  }
});

test('remesh output is deterministic', (t) => {
  const dir = tempDir(t);
  const a = path.join(dir, 'a.glb');
  const b = path.join(dir, 'b.glb');
  assert.equal(run('remesh', '--method', 'none', mesh('homer.draco.glb'), '-o', a, '-q', '--draco').code, 0);
  assert.equal(run('remesh', '--method', 'none', mesh('homer.draco.glb'), '-o', b, '-q', '--draco').code, 0);
  assert.ok(readFileSync(a).equals(readFileSync(b)));
});

test('--draco-bits trades size for accuracy, and the report says what it did to the angles', (t) => {
  const dir = tempDir(t);
  const reports = {};
  for (const bits of ['8', '16']) {
    const out = path.join(dir, `f${bits}.glb`);
    const rep = path.join(dir, `f${bits}.json`);
    assert.equal(run('remesh', '--method', 'none', mesh('fandisk.obj'), '-o', out, '--draco', '--draco-bits', bits, '--report', rep, '-q').code, 0);
    reports[bits] = JSON.parse(readFileSync(rep, 'utf8'));
  }
  assert.ok(reports['8'].error.hausdorff > reports['16'].error.hausdorff);
  assert.equal(reports['8'].encoding.position_bits, 8);
  // 8 bits moves vertices far enough to change the angles; the report shows before and after.
  assert.notEqual(reports['8'].output.max_angle_deg, reports['8'].encoding.before.max_angle_deg);
  assert.equal(reports['8'].encoding.before.obtuse_triangles, 2831);
});

test('--method guaranteed --draco: quantisation is refined until the bound holds as decoded', (t) => {
  const dir = tempDir(t);
  const out = path.join(dir, 'g.glb');
  const rep = path.join(dir, 'g.json');
  const r = run('remesh', '--method', 'guaranteed', mesh('spot.draco.glb'), '-o', out, '--draco', '--report', rep, '-q', '--no-distance');
  assert.equal(r.code, 0, r.stderr);
  const report = JSON.parse(readFileSync(rep, 'utf8'));
  assert.deepEqual(validate('run_report', report), []);
  assert.equal(report.method, 'guaranteed');
  assert.equal(report.encoding.draco, true);
  assert.equal(report.encoding.before.obtuse_triangles, 0);
  assert.equal(report.bound_met, true);
  assert.equal(report.output.obtuse_triangles, 0);
  assert.equal(report.output.triangles_below_min_angle, 0);
  // The default 16 bits moves the guaranteed method's near-90° angles across the bound.
  assert.ok(report.encoding.position_bits > 16, `bits ${report.encoding.position_bits}`);
  assert.ok(report.warnings.some((w) => /raised from 16 to \d+ bits/.test(w)), report.warnings.join('\n'));
  // An independent read of the written file agrees: Draco-decoded, every angle in bound.
  const check = run('report', out);
  assert.equal(check.code, 0, check.stderr);
  const q = JSON.parse(check.stdout);
  assert.equal(q.obtuse_triangles, 0);
  assert.equal(q.triangles_below_min_angle, 0);
  assert.equal(q.boundary_edges, 0);
  assert.equal(validateGltf([out])[out].errors, 0);
});

test("an OBJ's vt reach the GLB as TEXCOORD_0, its UV seams counted in the report", (t) => {
  const dir = tempDir(t);
  const out = path.join(dir, 'spot.glb');
  const rep = path.join(dir, 'spot.json');
  const r = run('remesh', mesh('spot.obj'), '-o', out, '--report', rep, '-q');
  assert.equal(r.code, 0, r.stderr);
  const report = JSON.parse(readFileSync(rep, 'utf8'));
  assert.deepEqual(validate('run_report', report), []);
  assert.ok(report.units[0].attributes.seam_edges > 0, JSON.stringify(report.units[0].attributes));
  assert.ok(report.units[0].attributes.charts > 1);
  const glb = readFileSync(out);
  const doc = JSON.parse(glb.subarray(20, 20 + glb.readUInt32LE(12)).toString('utf8'));
  assert.ok('TEXCOORD_0' in doc.meshes[0].primitives[0].attributes);
  const results = validateGltf([out]);
  assert.equal(results[out].errors, 0, results[out].messages.join('; '));
});
