// Exit codes and messages: 0 done, 1 internal, 2 usage, 3 bad input, 4 bound not met with --strict.
import assert from 'node:assert/strict';
import { readFileSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import { test } from 'node:test';
import { mesh, run, tempDir } from './helpers.mjs';

test('usage errors exit 2 with a message', (t) => {
  const dir = tempDir(t);
  const out = path.join(dir, 'o.glb');
  const cases = [
    [[], /usage/],
    [['frobnicate'], /unknown command 'frobnicate'/],
    [['remesh'], /needs an INPUT/],
    [['remesh', mesh('spot.obj')], /needs -o OUTPUT/],
    [['remesh', mesh('spot.obj'), '-o', out, '--method', 'magic'], /unknown method 'magic'/],
    [['remesh', mesh('spot.obj'), '-o', out, '--bogus'], /unknown option '--bogus'/],
    [['remesh', mesh('spot.obj'), '-o', path.join(dir, 'o.xyz')], /output format/],
    [['remesh', mesh('spot.obj'), '-o', out, '--target-faces', '100', '--target-edge', '0.1'], /not both/],
    [['remesh', mesh('spot.obj'), '-o', out, '--target-edge', 'abc'], /not a number/],
    [['remesh', mesh('spot.obj'), '-o', out, '--min-angle', '70'], /--min-angle: must be in \[0, 60\] degrees/],
    // Each method's own bounds, refused before any work (the file is never read).
    [['remesh', 'no-such-file.obj', '-o', out, '--method', 'guaranteed', '--max-angle', '85'],
      /--max-angle: must be in \[90, 180\] degrees for method guaranteed/],
    [['remesh', 'no-such-file.obj', '-o', out, '--method', 'guaranteed', '--min-angle', '40'],
      /--min-angle: must be in \[0, 35\] degrees for method guaranteed/],
    [['remesh', 'no-such-file.obj', '-o', out, '--min-angle', '60', '--max-angle', '60'],
      /--min-angle: must be below max_angle_deg for method local/],
    [['remesh', mesh('spot.obj'), '-o', out, '--draco-bits', '40'], /draco-bits/],
    [['report'], /needs a MESH/],
  ];
  for (const [args, message] of cases) {
    const r = run(...args);
    assert.equal(r.code, 2, `${args.join(' ')}: ${r.stderr}`);
    assert.match(r.stderr, message, args.join(' '));
  }
});

test('bad input exits 3 and names the problem', (t) => {
  const dir = tempDir(t);
  const glb = readFileSync(mesh('spot.glb'));
  const files = {
    'truncated.glb': [glb.subarray(0, 200), /truncated/],
    'magic.glb': [Buffer.concat([Buffer.from('glTX'), glb.subarray(4)]), /magic/],
    'empty.obj': [Buffer.alloc(0), /empty/],
    'broken.gltf': [Buffer.from('{"asset": {"version": "2.0"}, "meshes": [}'), /JSON/],
    'points.obj': [Buffer.from('v 0 0 0\nv 1 0 0\nv 0 1 0\n'), /no triangles/],
    'nan.obj': [Buffer.from('v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n'), /vertex|finite|NaN|nan/i],
    'range.obj': [Buffer.from('v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n'), /9|range/],
    'garbage.drc': [Buffer.from('DRACO\x02\x02\x01\x01\x00\x00garbagegarbage'), /Draco/],
  };
  for (const [name, [bytes, message]] of Object.entries(files)) {
    const file = path.join(dir, name);
    writeFileSync(file, bytes);
    for (const args of [['report', file], ['remesh', file, '-o', path.join(dir, 'out.glb'), '-q']]) {
      const r = run(...args);
      assert.equal(r.code, 3, `${args.join(' ')}: ${r.stderr}`);
      assert.match(r.stderr, /bad input/);
      assert.match(r.stderr, message, name);
      assert.ok(r.stderr.includes(file), `${name}: the message names the file`);
    }
  }
  const missing = run('report', path.join(dir, 'nope.glb'));
  assert.equal(missing.code, 3);
  assert.match(missing.stderr, /cannot open/);
});

test('--strict exits 4 when the bound is not met, 0 when it is', (t) => {
  const dir = tempDir(t);
  const out = path.join(dir, 'o.glb');
  const strict = run('remesh', '--method', 'none', mesh('spot.obj'), '-o', out, '--strict', '-q');
  assert.equal(strict.code, 4, strict.stderr);
  assert.match(strict.stderr, /outside \[30°, 90°\]/);
  // A regular right-isosceles grid meets [30°, 90°] as it is.
  const grid = ['v 0 0 0', 'v 1 0 0', 'v 1 1 0', 'v 0 1 0', 'f 1 2 3', 'f 1 3 4'].join('\n');
  const file = path.join(dir, 'square.obj');
  writeFileSync(file, grid);
  const ok = run('remesh', '--method', 'none', file, '-o', out, '--strict', '-q');
  assert.equal(ok.code, 0, ok.stderr);
});

test('--help of each command lists its options with defaults', () => {
  const remesh = run('remesh', '--help');
  assert.equal(remesh.code, 0);
  for (const s of ['--target-faces', '--target-edge', '--min-angle', '(default: 30)', '--max-angle', '(default: 90)',
    '--feature-angle', '(default: 60)', '--draco', '(default: 16)', '--report', '--strict', '--quiet']) {
    assert.ok(remesh.stdout.includes(s), s);
  }
  const report = run('report', '--help');
  assert.equal(report.code, 0);
  assert.ok(report.stdout.includes('--ref'));
  assert.equal(run('help').code, 0);
});

test('the options schema lists exactly the methods the CLI offers', async () => {
  const { readFileSync } = await import('node:fs');
  const schemaPath = new URL('../../proto/schemas/remesh_options.schema.json', import.meta.url);
  const schema = JSON.parse(readFileSync(schemaPath, 'utf8'));
  const help = run('remesh', '--help').stdout;
  const listed = help.match(/remeshing method: ([a-z, ]+) \(default/)[1].split(', ');
  assert.deepEqual([...schema.properties.method.enum].sort(), [...listed].sort());
});
