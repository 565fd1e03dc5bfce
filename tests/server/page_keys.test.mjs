// The web page's API-key field against a server with two keys, in headless
// chromium (as tests/web/page.test.mjs drives the page): with a key the page
// runs a job that belongs to that key (the other key gets 404 for it); without
// one it shows the 401 with its hint.
import assert from 'node:assert/strict';
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { after, before, test } from 'node:test';
import { launchChromium } from '../web/browser.mjs';
import { assertError, assertJob, request, startServer } from './helpers.mjs';
import { tetraGlb } from './meshes.mjs';

const KEY_A = 'sk_page_team_a_4e8b1d7c2a9f';
const KEY_B = 'sk_page_team_b_7a3c9e1f5d2b';

let server;
let context;
let dir;
before(async () => {
  dir = mkdtempSync(path.join(os.tmpdir(), 'nonobtuse-page-keys-'));
  const file = path.join(dir, 'keys');
  writeFileSync(file, `${KEY_A} id=team-a\n${KEY_B} id=team-b\n`);
  server = await startServer({ args: ['--api-key-file', file] });
  context = await launchChromium(path.join(dir, 'profile'));
});
after(async () => {
  await context?.close();
  assert.equal((await server.stop()).code, 0);
  rmSync(dir, { recursive: true, force: true });
});

async function runPage(key) {
  const page = await context.newPage();
  const problems = [];
  page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
  await page.goto(`${server.url}/`, { waitUntil: 'load', timeout: 30_000 });
  if (key !== undefined) {
    await page.click('summary:has-text("API key")');
    await page.fill('#api-key', key);
  }
  await page.setInputFiles('#file', { name: 'tetra.glb', mimeType: 'model/gltf-binary', buffer: tetraGlb() });
  await page.click('#start');
  await page.waitForFunction(() => document.body.dataset.job, null, { timeout: 120_000 });
  const state = await page.evaluate(() => document.body.dataset.job);
  const error = await page.locator('#error').textContent();
  await page.close();
  return { state, error, problems };
}

test("with a key in the field the page's job is that key's", async () => {
  const before = server.events('job_queued').length;
  const { state, error, problems } = await runPage(KEY_A);
  assert.equal(state, 'succeeded', error);
  assert.deepEqual(problems, []);
  const queued = server.events('job_queued').slice(before);
  assert.equal(queued.length, 1);
  assert.equal(queued[0].key_id, 'team-a');
  const id = queued[0].job_id;
  // Every call the page made (submit, polls, result, report) carried the key.
  const calls = server.events('request').filter((l) => l.path.startsWith('/v1/'));
  assert.ok(calls.length >= 4);
  for (const l of calls) assert.equal(l.key_id, 'team-a', `${l.method} ${l.path} ${l.status}`);
  assert.ok(calls.some((l) => l.path === `/v1/jobs/${id}/result` && l.status === 200));
  assertJob(await request(`${server.url}/v1/jobs/${id}`, { headers: { authorization: `Bearer ${KEY_A}` } }));
  assertError(await request(`${server.url}/v1/jobs/${id}`, { headers: { authorization: `Bearer ${KEY_B}` } }), 404, 'job_not_found');
});

test('without a key, or with a wrong one, the page shows the 401 and where to put the key', async () => {
  for (const key of [undefined, 'not-a-key']) {
    const { state, error, problems } = await runPage(key);
    assert.equal(state, 'failed');
    assert.match(error, /unauthorized/);
    assert.match(error, /Enter the key under “API key”/);
    assert.deepEqual(problems, []);
  }
});
