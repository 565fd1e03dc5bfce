// The page in a real browser (Debian's chromium, headless, WebGL on SwiftShader,
// driven by playwright-core): upload a shared mesh, follow the job to its end,
// check the report table and the pixels the viewer drew, save a screenshot;
// and a garbage upload shows the API's error message.
import assert from 'node:assert/strict';
import { mkdirSync, readFileSync } from 'node:fs';
import path from 'node:path';
import { test } from 'node:test';
import { openPage, withServerAndBrowser } from './browser.mjs';
import { meshes, request, root } from '../server/helpers.mjs';

const artifacts = process.env.NONOBTUSE_TEST_ARTIFACTS ?? path.join(root, 'build/test-artifacts');
const JOB_TIMEOUT_MS = 120_000;

// The viewer's clear colour (web/src/viewer.js BACKGROUND), and a test for the
// obtuse pink of web/src/quality.js under any shading factor the shader applies.
const BACKGROUND = [244, 244, 240];
const PINK = { minRed: 60, redOverGreen: 0.45, blueOverGreen: 0.2 };

const fixture = withServerAndBrowser();

// Pixels of the viewer's canvas, by half: how many differ from the background, how many are pink.
function canvasPixels(page) {
  return page.evaluate(([bg, pink]) => {
    const canvas = document.getElementById('canvas');
    const copy = document.createElement('canvas');
    copy.width = canvas.width;
    copy.height = canvas.height;
    const g = copy.getContext('2d');
    g.drawImage(canvas, 0, 0);
    const { data } = g.getImageData(0, 0, copy.width, copy.height);
    const half = Math.floor(copy.width / 2);
    const sides = [{ total: 0, drawn: 0, pink: 0 }, { total: 0, drawn: 0, pink: 0 }];
    for (let i = 0; i < data.length; i += 4) {
      const side = sides[(i / 4) % copy.width < half ? 0 : 1];
      const [r, gr, b] = [data[i], data[i + 1], data[i + 2]];
      ++side.total;
      if (Math.abs(r - bg[0]) + Math.abs(gr - bg[1]) + Math.abs(b - bg[2]) > 12) ++side.drawn;
      if (r > pink.minRed && r - gr > pink.redOverGreen * r && b - gr > pink.blueOverGreen * r) ++side.pink;
    }
    return { width: copy.width, height: copy.height, input: sides[0], output: sides[1] };
  }, [BACKGROUND, PINK]);
}

const cell = (page, key, side) => page.locator(`#report td[data-key="${key}"][data-side="${side}"]`).textContent();

test('upload spot, remesh, 0 obtuse in the report and in the output view; the canvas drew both meshes', async () => {
  const { page, problems } = await openPage(fixture);
  await page.setInputFiles('#file', path.join(meshes, 'spot.draco.glb'));
  // The input preview is decoded in the browser (Draco, in three's wasm decoder).
  await page.waitForFunction(() => document.getElementById('label-input').dataset.faces > 0, null, { timeout: 30_000 });
  await page.selectOption('#method', 'local');
  await page.click('#start');
  await page.waitForFunction(() => document.body.dataset.job, null, { timeout: JOB_TIMEOUT_MS });
  const state = await page.evaluate(() => document.body.dataset.job);
  assert.equal(state, 'succeeded', await page.locator('#error').textContent());

  assert.equal(await cell(page, 'obtuse', 'output'), '0');
  assert.equal(await cell(page, 'below_min', 'output'), '0');
  const inputObtuse = Number((await cell(page, 'obtuse', 'input')).replace(/,/g, ''));
  assert.ok(inputObtuse > 0, 'spot has obtuse triangles before');
  // The page's own count over the downloaded GLB agrees with the server's report.
  const labels = await page.evaluate(() => ({
    input: { ...document.getElementById('label-input').dataset },
    output: { ...document.getElementById('label-output').dataset },
  }));
  assert.equal(labels.output.obtuse, '0');
  assert.equal(Number(labels.output.faces), Number((await cell(page, 'faces', 'output')).replace(/,/g, '')));
  assert.equal(Number(labels.input.obtuse), inputObtuse);
  assert.ok(await page.locator('#angle-chart svg rect.bar.output').count() >= 18, 'angle histogram drawn');
  assert.ok(await page.locator('#valence-chart svg rect.bar.input').count() >= 3, 'valence histogram drawn');
  assert.equal(await page.locator('#download-mesh').isEnabled(), true);
  assert.equal(await page.locator('#download-report').isEnabled(), true);
  // The download is the GLB the page showed, whole.
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#download-mesh')]);
  assert.equal(download.suggestedFilename(), 'spot.draco.remeshed.glb');
  const saved = readFileSync(await download.path());
  assert.equal(saved.subarray(0, 4).toString('latin1'), 'glTF');
  assert.equal(saved.readUInt32LE(8), saved.length);

  // Both meshes were drawn; pink (obtuse) shows on the input side only.
  await page.waitForFunction(() => document.getElementById('canvas').dataset.complete === 'true');
  await page.evaluate(() => new Promise((resolve) => requestAnimationFrame(() => requestAnimationFrame(resolve))));
  const px = await canvasPixels(page);
  for (const side of ['input', 'output']) {
    assert.ok(px[side].drawn > 0.05 * px[side].total, `${side} half drew the mesh: ${JSON.stringify(px)}`);
  }
  assert.ok(px.input.pink > 50, `obtuse triangles in pink on the input: ${JSON.stringify(px)}`);
  assert.equal(px.output.pink, 0, 'no pink on the output');

  mkdirSync(artifacts, { recursive: true });
  const shot = path.join(artifacts, 'web.png');
  await page.screenshot({ path: shot, fullPage: true });
  console.log(`screenshot: ${shot} (canvas ${px.width}x${px.height}, drawn ${px.input.drawn}/${px.output.drawn} px, pink ${px.input.pink}/${px.output.pink})`);
  assert.deepEqual(problems, []);
  await page.close();
});

test("the θ fields take the method's range, and a value out of it shows the API's message", async () => {
  const { page, problems } = await openPage(fixture);
  await page.waitForFunction(() => document.getElementById('method').options.length > 1, null, { timeout: 30_000 });
  await page.selectOption('#method', 'guaranteed');
  assert.match(await page.locator('#angle-range').textContent(), /guaranteed: θmin 0–35°, θmax 90–180°/);
  assert.equal(await page.locator('#min-angle').getAttribute('max'), '35');
  await page.selectOption('#method', 'local');
  assert.equal(await page.locator('#min-angle').getAttribute('max'), '60');
  assert.match(await page.locator('#angle-range').textContent(), /θmin below θmax/);

  await page.selectOption('#method', 'guaranteed');
  await page.fill('#min-angle', '40');
  assert.equal(await page.locator('#min-angle').evaluate((e) => e.validity.valid), false);
  await page.setInputFiles('#file', path.join(meshes, 'spot.draco.glb'));
  await page.click('#start');
  await page.locator('#error').waitFor({ state: 'visible', timeout: 30_000 });
  const shown = await page.locator('#error').textContent();
  assert.match(shown, /min_angle_deg: must be in \[0, 35\] degrees for method guaranteed/);
  assert.match(shown, /invalid_options/);
  assert.equal(await page.evaluate(() => document.body.dataset.job), 'failed');
  assert.deepEqual(problems.filter((p) => p.startsWith('page error')), []);
  await page.close();
});

test('a garbage upload shows the API error message on the page', async () => {
  const { page, problems } = await openPage(fixture);
  const garbage = Buffer.from('glTF this is not a mesh, just some bytes that start like one'.repeat(4));
  await page.setInputFiles('#file', { name: 'garbage.glb', mimeType: 'model/gltf-binary', buffer: garbage });
  await page.click('#start');
  await page.locator('#error').waitFor({ state: 'visible', timeout: 30_000 });
  const shown = await page.locator('#error').textContent();
  // The same upload through the API directly: the page shows its message and code.
  const direct = await request(`${fixture.server.url}/v1/jobs`, { method: 'POST', headers: { 'content-type': 'model/gltf-binary' }, body: garbage });
  assert.ok(direct.status >= 400 && direct.status < 500, `${direct.status}`);
  assert.ok(shown.includes(direct.json.error.message), `page shows "${shown}", the API said "${direct.json.error.message}"`);
  assert.ok(shown.includes(direct.json.error.code));
  assert.equal(await page.evaluate(() => document.body.dataset.job), 'failed');
  // The browser's own preview failed too, as a note and not as an uncaught error.
  assert.deepEqual(problems.filter((p) => p.startsWith('page error')), []);
  await page.close();
});
