// --api-key-file: every /v1 route needs "Authorization: Bearer KEY"; health,
// readiness, metrics and CORS preflights do not.
import assert from 'node:assert/strict';
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { after, before, test } from 'node:test';
import { assertError, assertJob, request, startServer, submit, waitJob } from './helpers.mjs';
import { tetraGlb } from './meshes.mjs';

let server;
let dir;
const key = 'k_test_0123456789abcdef';
const auth = { authorization: `Bearer ${key}` };

before(async () => {
  dir = mkdtempSync(path.join(os.tmpdir(), 'nonobtuse-auth-'));
  const file = path.join(dir, 'keys');
  writeFileSync(file, `# keys of the test\n\n  ${key}  \nother-key\n`);
  // The key file is given through the environment: variables and flags share names.
  server = await startServer({ env: { NONOBTUSE_API_KEY_FILE: file, NONOBTUSE_CORS_ORIGINS: '*' }, args: ['--max-jobs-per-client', '1'] });
});
after(async () => {
  assert.equal((await server.stop()).code, 0);
  rmSync(dir, { recursive: true, force: true });
});

test('without a valid key every /v1 route is 401 with WWW-Authenticate', async () => {
  const routes = [
    ['POST', '/v1/jobs'], ['POST', '/v1/remesh'], ['GET', `/v1/jobs/${'0'.repeat(32)}`],
    ['GET', `/v1/jobs/${'0'.repeat(32)}/result`], ['DELETE', `/v1/jobs/${'0'.repeat(32)}`],
    ['GET', '/v1/openapi.yaml'], ['GET', '/v1/schemas/job.schema.json'], ['GET', '/v1/nothing'],
  ];
  for (const headers of [{}, { authorization: 'Bearer wrong' }, { authorization: key }, { authorization: `Basic ${key}` }, { authorization: `Bearer ${key}x` }]) {
    for (const [method, p] of routes) {
      const body = method === 'POST' ? tetraGlb() : undefined;
      const r = await request(`${server.url}${p}`, { method, headers: { 'content-type': 'model/gltf-binary', ...headers }, body });
      assertError(r, 401, 'unauthorized');
      assert.match(r.headers.get('www-authenticate'), /^Bearer/);
    }
  }
});

test('with a key the API works; health, readiness, metrics and preflights need none', async () => {
  const job = assertJob(await submit(server, tetraGlb(), { headers: auth }), 202);
  assert.equal((await waitJob(server, job.id, { headers: auth })).status, 'succeeded');
  assert.equal((await request(`${server.url}/v1/jobs/${job.id}/result`, { headers: auth })).status, 200);
  const other = assertJob(await submit(server, tetraGlb(), { headers: { authorization: 'Bearer other-key' } }), 202);
  // Finished before the next test, whose quota of one active job per key it would take.
  await waitJob(server, other.id, { headers: { authorization: 'Bearer other-key' } });
  for (const p of ['/healthz', '/readyz', '/metrics']) assert.equal((await request(server.url + p)).status, 200, p);
  const pre = await request(`${server.url}/v1/jobs`, { method: 'OPTIONS', headers: { origin: 'http://x.example', 'access-control-request-method': 'POST' } });
  assert.equal(pre.status, 204);
  assert.equal(pre.headers.get('access-control-allow-origin'), '*');
  assert.match(pre.headers.get('access-control-allow-headers'), /Authorization/);
});

test('quota and idempotency are per key', async () => {
  const slowKeyA = { ...auth, 'idempotency-key': 'same' };
  const a = assertJob(await submit(server, tetraGlb(), { headers: slowKeyA }), 202);
  const b = assertJob(await submit(server, tetraGlb(), { headers: { authorization: 'Bearer other-key', 'idempotency-key': 'same' } }), 202);
  assert.notEqual(a.id, b.id, 'the same Idempotency-Key under two API keys names two jobs');
  await waitJob(server, a.id, { headers: auth });
  await waitJob(server, b.id, { headers: { authorization: 'Bearer other-key' } });
});
