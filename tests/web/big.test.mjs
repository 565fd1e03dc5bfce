// The page on a big mesh in a real browser (headless chromium, see browser.mjs):
// a 1M-face torus the test builds itself as a GLB, uploaded through the page
// and passed through the service with method none (decode, weld, report,
// encode: a few seconds), must preview, come back and show without freezing
// the tab: every main-thread task (PerformanceObserver 'longtask') from the
// moment the file is picked until its preview is shown, and from the moment
// the result has arrived until it is shown, and while the whole picture is
// drawn again, lasts at most FREEZE_BOUND_MS; and the counts the page shows
// are exact. Measured with SwiftShader on a 2-core machine shared with other
// work, before the page read big meshes in slices and drew them over several
// frames: 2.3-2.9 s from the result's arrival (one frame drawing the result
// beside its input), 1.2-2.1 s for the preview, 2.0-2.2 s for a redraw, 2.3 s
// for the material view (2M faces: 3.1, 5.5, 5.0, 5.3 s); after: 0.3-0.8 s
// each (2M faces: 0.3-0.7 s).
import assert from 'node:assert/strict';
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { test } from 'node:test';
import { openPage, withServerAndBrowser } from './browser.mjs';

const JOB_TIMEOUT_MS = 60_000;
const FREEZE_BOUND_MS = 2000;

// A torus of n x m quads, each cut into two triangles: 2nm faces, nm vertices,
// closed and manifold, nothing degenerate (the service's weld and report keep
// every face).
function torus(n, m) {
  const positions = new Float32Array(n * m * 3);
  for (let i = 0; i < n; ++i) {
    const u = (2 * Math.PI * i) / n;
    for (let j = 0; j < m; ++j) {
      const v = (2 * Math.PI * j) / m;
      const k = 3 * (i * m + j);
      positions[k] = (1 + 0.4 * Math.cos(v)) * Math.cos(u);
      positions[k + 1] = (1 + 0.4 * Math.cos(v)) * Math.sin(u);
      positions[k + 2] = 0.4 * Math.sin(v);
    }
  }
  const indices = new Uint32Array(n * m * 6);
  let t = 0;
  for (let i = 0; i < n; ++i) {
    for (let j = 0; j < m; ++j) {
      const a = i * m + j;
      const b = ((i + 1) % n) * m + j;
      const c = ((i + 1) % n) * m + ((j + 1) % m);
      const d = i * m + ((j + 1) % m);
      indices.set([a, b, c, a, c, d], t);
      t += 6;
    }
  }
  return { positions, indices };
}

// One node, one indexed primitive, in a GLB.
function glbOf({ positions, indices }) {
  const min = [Infinity, Infinity, Infinity];
  const max = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < positions.length; ++i) {
    min[i % 3] = Math.min(min[i % 3], positions[i]);
    max[i % 3] = Math.max(max[i % 3], positions[i]);
  }
  const json = {
    asset: { version: '2.0' },
    scene: 0,
    scenes: [{ nodes: [0] }],
    nodes: [{ mesh: 0 }],
    meshes: [{ primitives: [{ attributes: { POSITION: 0 }, indices: 1 }] }],
    buffers: [{ byteLength: positions.byteLength + indices.byteLength }],
    bufferViews: [
      { buffer: 0, byteOffset: 0, byteLength: positions.byteLength, target: 34962 },
      { buffer: 0, byteOffset: positions.byteLength, byteLength: indices.byteLength, target: 34963 },
    ],
    accessors: [
      { bufferView: 0, componentType: 5126, count: positions.length / 3, type: 'VEC3', min, max },
      { bufferView: 1, componentType: 5125, count: indices.length, type: 'SCALAR' },
    ],
  };
  let text = Buffer.from(JSON.stringify(json));
  text = Buffer.concat([text, Buffer.alloc(((text.length + 3) & ~3) - text.length, 0x20)]);
  const bin = Buffer.concat([Buffer.from(positions.buffer), Buffer.from(indices.buffer)]);
  const chunk = (bytes, type) => {
    const head = Buffer.alloc(8);
    head.writeUInt32LE(bytes.length, 0);
    head.writeUInt32LE(type, 4);
    return Buffer.concat([head, bytes]);
  };
  const body = Buffer.concat([chunk(text, 0x4e4f534a), chunk(bin, 0x004e4942)]);
  const head = Buffer.alloc(12);
  head.writeUInt32LE(0x46546c67, 0);
  head.writeUInt32LE(2, 4);
  head.writeUInt32LE(12 + body.length, 8);
  return Buffer.concat([head, body]);
}

// Injected before the page's own scripts: every long task of the main thread.
function watchLongTasks() {
  window.__longTasks = [];
  new PerformanceObserver((list) => {
    for (const e of list.getEntries()) window.__longTasks.push({ start: e.startTime, duration: e.duration });
  }).observe({ type: 'longtask', buffered: true });
}

// The longest main-thread task that ended after `since` (performance.now() of the page).
// Two frames and a moment later, so that the observer has had the last task.
async function longestSince(page, since) {
  await page.evaluate(() => new Promise((resolve) => requestAnimationFrame(() => requestAnimationFrame(() => setTimeout(resolve, 200)))));
  return page.evaluate((since) => {
    const tasks = window.__longTasks.filter((t) => t.start + t.duration > since);
    return { longest: Math.max(0, ...tasks.map((t) => t.duration)), tasks: tasks.length };
  }, since);
}

// The longest main-thread task from `action` until the viewer has drawn the whole picture again.
async function timed(page, action) {
  const [since, frames] = await page.evaluate(() => [performance.now(), Number(document.getElementById('canvas').dataset.frames)]);
  await action();
  await page.waitForFunction((n) => document.getElementById('canvas').dataset.complete === 'true' && Number(document.getElementById('canvas').dataset.frames) > n, frames, { timeout: 60_000 });
  return longestSince(page, since);
}

const fixture = withServerAndBrowser();

test('a 1M-face mesh: preview, result and counts without a main-thread task over 2 s', async (t) => {
  // NONOBTUSE_WEB_BIG_FACES: another size, by hand (about that many faces).
  const m = Math.round(Math.sqrt(Number(process.env.NONOBTUSE_WEB_BIG_FACES ?? 1_000_000) / 4));
  const n = 2 * m;
  const faces = 2 * n * m;
  const glb = glbOf(torus(n, m));
  // From a file: a buffer would be sent to the page through the protocol and
  // rebuilt there, seconds of the page's main thread that are the test's own.
  const dir = mkdtempSync(path.join(os.tmpdir(), 'nonobtuse-big-'));
  t.after(() => rmSync(dir, { recursive: true, force: true }));
  const file = path.join(dir, 'torus.glb');
  writeFileSync(file, glb);
  await fixture.context.addInitScript(watchLongTasks);
  const { page, problems } = await openPage(fixture);
  await page.waitForFunction(() => [...document.getElementById('method').options].some((o) => o.value === 'none'), null, { timeout: 30_000 });

  // The input preview, decoded in the browser.
  const picked = await page.evaluate(() => performance.now());
  await page.setInputFiles('#file', file);
  await page.waitForFunction(() => document.getElementById('label-input').dataset.faces > 0, null, { timeout: 60_000 });
  await page.waitForFunction(() => document.getElementById('canvas').dataset.complete === 'true', null, { timeout: 60_000 });
  const preview = await longestSince(page, picked);
  assert.equal(await page.evaluate(() => document.getElementById('label-input').dataset.faces), String(faces));

  // The result: from its download's end until the page shows it.
  await page.selectOption('#method', 'none');
  await page.click('#start');
  await page.waitForFunction(() => document.body.dataset.job, null, { timeout: JOB_TIMEOUT_MS });
  assert.equal(await page.evaluate(() => document.body.dataset.job), 'succeeded', await page.locator('#error').textContent());
  // Drawn in full: the viewer draws a big mesh a slice per frame.
  await page.waitForFunction(() => document.getElementById('canvas').dataset.complete === 'true', null, { timeout: 60_000 });
  const arrived = await page.evaluate(() => performance.getEntriesByType('resource').find((e) => /\/v1\/jobs\/[^/]+\/result$/.test(e.name))?.responseEnd);
  assert.ok(arrived > picked, 'the result was downloaded');
  const result = await longestSince(page, arrived);

  // A redraw of the whole picture (as at each move of the camera): the wireframe
  // switched off; then the material view, the files' scenes as three loaded them.
  const redraw = await timed(page, () => page.click('#wireframe'));
  const material = await timed(page, () => page.selectOption('#shading', 'material'));
  console.log(`${faces} faces: longest main-thread task ${preview.longest.toFixed(0)} ms in the preview (${preview.tasks} long tasks), ${result.longest.toFixed(0)} ms from the result's arrival until shown (${result.tasks}), ${redraw.longest.toFixed(0)} ms redrawing both (${redraw.tasks}), ${material.longest.toFixed(0)} ms drawing both in the material view (${material.tasks})`);

  const label = await page.evaluate(() => ({ ...document.getElementById('label-output').dataset }));
  assert.equal(label.faces, String(faces));
  const cell = async (key) => Number((await page.locator(`#report td[data-key="${key}"][data-side="output"]`).textContent()).replace(/,/g, ''));
  assert.equal(await cell('faces'), faces);
  // The page's own counts over the result agree with the service's report.
  assert.equal(Number(label.obtuse), await cell('obtuse'));
  assert.equal(Number(label.belowMin), await cell('below_min'));
  assert.ok(preview.longest <= FREEZE_BOUND_MS, `the preview froze the page for ${preview.longest} ms > ${FREEZE_BOUND_MS} ms`);
  assert.ok(result.longest <= FREEZE_BOUND_MS, `showing the result froze the page for ${result.longest} ms > ${FREEZE_BOUND_MS} ms`);
  assert.ok(redraw.longest <= FREEZE_BOUND_MS, `redrawing froze the page for ${redraw.longest} ms > ${FREEZE_BOUND_MS} ms`);
  assert.ok(material.longest <= FREEZE_BOUND_MS, `the material view froze the page for ${material.longest} ms > ${FREEZE_BOUND_MS} ms`);
  assert.deepEqual(problems, []);
  await page.close();
});
