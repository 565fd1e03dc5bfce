// The page's material view in a real browser (headless chromium, WebGL on
// SwiftShader; see browser.mjs): upload the textured Duck, remesh it with the
// default method, switch the viewer to the material shading and compare the
// input half and the output half pixel by pixel. They are drawn from the same
// camera, so an output that keeps the Duck's texture mapping looks like the
// input; one whose UVs are lost (a test-only hook of the page removes them)
// does not.
import assert from 'node:assert/strict';
import { mkdirSync } from 'node:fs';
import path from 'node:path';
import { test } from 'node:test';
import { openPage, withServerAndBrowser } from './browser.mjs';
import { meshes, root } from '../server/helpers.mjs';

const artifacts = process.env.NONOBTUSE_TEST_ARTIFACTS ?? path.join(root, 'build/test-artifacts');
const duck = path.join(meshes, '../assets/Duck.glb');
const JOB_TIMEOUT_MS = 120_000;

// The viewer's clear colour (web/src/viewer.js BACKGROUND).
const BACKGROUND = [244, 244, 240];

// The comparison: the mean absolute difference per channel (0–255) between
// the input half and the output half, at the same offsets within each half,
// over the pixels where either half drew the mesh (the background is the same
// on both sides and would only dilute it). Measured on the Duck, method local
// (4,212 → 4,936 faces), canvas 890x560 in the 1280x1000 window of
// browser.mjs, 5 runs (SwiftShader renders deterministically: the same value
// each run):
//   input vs output, materials as loaded:    1.26
//   input vs output, output's UVs dropped:   18.02
//   both sides' UVs dropped:                  1.21
//   the input with vs without its UVs:       17.30
// So the normal difference is nearly all geometry (the remeshed silhouette and
// its shading, as when neither side has UVs), not texture; losing the UVs
// costs about 17 levels (the eyes, the beak, the shading of the texture are
// gone: every pixel takes the texel at (0, 0)). BOUND = 2.5 is 2x the normal
// value, room for other triangles from a changed remeshing method or another
// chromium's rasteriser, and 7x below the UV-less output. Smaller losses come
// near it: the beak is 4.5 % of the Duck's pixels, and its orange turned
// yellow would add about 1.4 (estimated from the input half), 2.7 in all.
const BOUND = 2.5;

const fixture = withServerAndBrowser();

// Runs `action` and waits for the viewer to draw the whole picture after it
// (a big one takes several frames, web/src/viewer.js).
async function drawnAfter(page, action) {
  const frames = await page.evaluate(() => Number(document.getElementById('canvas').dataset.frames ?? 0));
  await action();
  await page.waitForFunction((n) => {
    const canvas = document.getElementById('canvas');
    return Number(canvas.dataset.frames ?? 0) > n && canvas.dataset.complete === 'true';
  }, frames, { timeout: 10_000 });
}

// Keeps the canvas's pixels in the page under `name` (several pictures are compared).
function grab(page, name) {
  return page.evaluate((name) => {
    const canvas = document.getElementById('canvas');
    const copy = document.createElement('canvas');
    copy.width = canvas.width;
    copy.height = canvas.height;
    const g = copy.getContext('2d');
    g.drawImage(canvas, 0, 0);
    window.__shots ??= {};
    window.__shots[name] = g.getImageData(0, 0, copy.width, copy.height);
  }, name);
}

// Compares one half of picture `a` with one half of picture `b` ('input' or
// 'output'), at the same offsets within each half: the mean absolute
// difference per channel (0–255) over the pixels where either drew the mesh,
// and how many pixels each drew.
function compare(page, [a, sideA], [b, sideB]) {
  return page.evaluate(([a, sideA, b, sideB, bg]) => {
    const A = window.__shots[a];
    const B = window.__shots[b];
    const { width, height } = A;
    // As web/src/viewer.js lays the halves out: same width, the output's flush right.
    const half = Math.floor(width / 2);
    const start = (side) => (side === 'input' ? 0 : width - half);
    const [xa, xb] = [start(sideA), start(sideB)];
    const drew = (d, i) => Math.abs(d[i] - bg[0]) + Math.abs(d[i + 1] - bg[1]) + Math.abs(d[i + 2] - bg[2]) > 12;
    let union = 0;
    let inA = 0;
    let inB = 0;
    let sum = 0;
    for (let y = 0; y < height; ++y) {
      for (let x = 0; x < half; ++x) {
        const i = 4 * (y * width + x + xa);
        const j = 4 * (y * width + x + xb);
        const da = drew(A.data, i);
        const db = drew(B.data, j);
        inA += da;
        inB += db;
        if (!da && !db) continue;
        ++union;
        for (let c = 0; c < 3; ++c) sum += Math.abs(A.data[i + c] - B.data[j + c]);
      }
    }
    return { width, height, drewA: inA, drewB: inB, union, mad: Number((sum / (3 * Math.max(union, 1))).toFixed(3)) };
  }, [a, sideA, b, sideB, BACKGROUND]);
}

test('the Duck in the material view: the output looks like the input, and not once its UVs are gone', async () => {
  const { page, problems } = await openPage(fixture, '/?debug');
  await page.setInputFiles('#file', duck);
  await page.waitForFunction(() => document.getElementById('label-input').dataset.faces > 0, null, { timeout: 30_000 });
  await page.click('#start');
  await page.waitForFunction(() => document.body.dataset.job, null, { timeout: JOB_TIMEOUT_MS });
  assert.equal(await page.evaluate(() => document.body.dataset.job), 'succeeded', await page.locator('#error').textContent());
  await page.waitForFunction(() => document.getElementById('label-output').dataset.faces > 0);

  await grab(page, 'angles');
  await drawnAfter(page, () => page.selectOption('#shading', 'material'));
  assert.equal(await page.locator('#wireframe').isDisabled(), true);
  assert.equal(await page.locator('#legend').isHidden(), true);
  await grab(page, 'material');
  mkdirSync(artifacts, { recursive: true });
  await page.locator('#canvas').screenshot({ path: path.join(artifacts, 'web-material.png') });
  const seen = await compare(page, ['material', 'input'], ['material', 'output']);
  console.log(`material view, input vs output: ${JSON.stringify(seen)}`);
  for (const n of [seen.drewA, seen.drewB]) assert.ok(n > 0.05 * seen.width * seen.height * 0.5, `both halves drew the Duck: ${JSON.stringify(seen)}`);
  // The shading changed: the material view is not the angle colouring.
  const switched = await compare(page, ['angles', 'input'], ['material', 'input']);
  console.log(`input, angle view vs material view: ${JSON.stringify(switched)}`);
  assert.ok(switched.mad > 2 * BOUND, `the material view differs from the angle view: ${JSON.stringify(switched)}`);
  assert.ok(seen.mad < BOUND, `input vs output in the material view: mean absolute difference ${seen.mad} < ${BOUND}`);

  // The same comparison notices an output without its texture mapping...
  let dropped;
  await drawnAfter(page, async () => {
    dropped = await page.evaluate(() => window.__nonobtuseDebug.dropUvs('output'));
  });
  assert.ok(dropped > 0, 'the output had UVs to drop');
  await grab(page, 'no-uv');
  await page.locator('#canvas').screenshot({ path: path.join(artifacts, 'web-material-no-uv.png') });
  const noUv = await compare(page, ['no-uv', 'input'], ['no-uv', 'output']);
  console.log(`material view, input vs output without UVs: ${JSON.stringify(noUv)}`);
  assert.ok(noUv.mad > BOUND, `without its UVs the output differs by ${noUv.mad} > ${BOUND}`);
  // ...and it is the UVs: the input without them looks like that output, and
  // unlike itself with them (so the input did show its texture).
  await drawnAfter(page, async () => {
    await page.evaluate(() => window.__nonobtuseDebug.dropUvs('input'));
  });
  await grab(page, 'both-no-uv');
  const both = await compare(page, ['both-no-uv', 'input'], ['both-no-uv', 'output']);
  const inputTexture = await compare(page, ['material', 'input'], ['both-no-uv', 'input']);
  console.log(`both without UVs: ${JSON.stringify(both)}; the input with vs without UVs: ${JSON.stringify(inputTexture)}`);
  assert.ok(both.mad < BOUND, `both without UVs: ${both.mad} < ${BOUND}`);
  assert.ok(inputTexture.mad > BOUND, `the input's texture showed: ${inputTexture.mad} > ${BOUND}`);
  assert.deepEqual(problems, []);
  await page.close();
});

test('the debug hooks exist only on a page opened with ?debug', async () => {
  const { page } = await openPage(fixture);
  await page.waitForFunction(() => document.getElementById('shading'));
  assert.equal(await page.evaluate(() => typeof window.__nonobtuseDebug), 'undefined');
  await page.close();
});
