// A job belongs to the API key that created it: two keys crossed over every job
// endpoint (the other key's answer is the 404 of an unknown id, byte for byte),
// operator and metrics keys, the quota per key, per-key metrics, key rotation by
// SIGHUP and by a changed file, --metrics-listen, and the key file's errors.
import assert from 'node:assert/strict';
import { spawnSync } from 'node:child_process';
import http from 'node:http';
import { mkdtempSync, renameSync, rmSync, writeFileSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { after, before, describe, test } from 'node:test';
import { assertError, assertJob, request, serverBin, sleep, startServer, submit, waitJob } from './helpers.mjs';
import { tetraGlb } from './meshes.mjs';

const KEYS = {
  a: 'sk_team_a_8d1f0c2b9e7a4d5f',
  b: 'sk_team_b_3c6e9a1d7f2b8e4c',
  c: 'sk_team_c_5a7d2e9c1b4f6a8d',
  ops: 'sk_operator_9b2d4f6a8c1e3d5f',
  prom: 'sk_metrics_1e3c5a7d9f2b4c6e',
};
const bearer = (k) => ({ authorization: `Bearer ${KEYS[k]}` });
const slow = (ms) => ({ 'x-nonobtuse-test-delay-ms': String(ms) });

let dir;
before(() => {
  dir = mkdtempSync(path.join(os.tmpdir(), 'nonobtuse-tenants-'));
});
after(() => rmSync(dir, { recursive: true, force: true }));

// Writes the key file the way an operator should: a new file renamed over the old.
function writeKeys(file, lines) {
  writeFileSync(`${file}.tmp`, `${lines.join('\n')}\n`);
  renameSync(`${file}.tmp`, file);
}

function keyFile(name, lines) {
  const file = path.join(dir, name);
  writeKeys(file, lines);
  return file;
}

// Polls the server's log for an event, bounded in time and in polls.
async function waitEvent(server, name, count = 1, timeoutMs = 10_000) {
  const end = Date.now() + timeoutMs;
  for (let i = 0; i < 1_000 && server.events(name).length < count && Date.now() < end; ++i) await sleep(20);
  assert.ok(server.events(name).length >= count, `event ${name} x${count} within ${timeoutMs} ms`);
  return server.events(name).at(count - 1);
}

function assertNoKeyInClear(text, what) {
  for (const [name, key] of Object.entries(KEYS)) assert.ok(!text.includes(key), `${what} holds key ${name} in clear`);
}

function metricValue(text, name, labels) {
  const want = Object.entries(labels).map(([k, v]) => `${k}="${v}"`);
  for (const line of text.split('\n')) {
    const m = /^([a-z_]+)(?:\{(.*)\})? (\S+)$/.exec(line);
    if (!m || m[1] !== name) continue;
    const have = m[2] ? m[2].split(',') : [];
    if (want.length === have.length && want.every((w) => have.includes(w))) return Number(m[3]);
  }
  return undefined;
}

describe('two keys, an operator key and a metrics key', () => {
  let server;
  let file;
  before(async () => {
    file = keyFile('keys', [
      '# two teams, an operator and the scraper',
      `${KEYS.a} id=team-a`,
      `${KEYS.b} id=team-b`,
      `${KEYS.ops} id=ops role=operator`,
      `${KEYS.prom} id=prom role=metrics`,
    ]);
    server = await startServer({
      args: ['--api-key-file', file, '--workers', '2', '--enable-test-hooks', '--max-jobs-per-client', '2', '--metrics-auth'],
    });
  });
  after(async () => {
    assert.equal((await server.stop()).code, 0);
    assertNoKeyInClear(JSON.stringify(server.logs), 'the log');
  });

  // Every job endpoint, asked with `headers`; the same X-Request-Id each time, so
  // that two answers for the same id can be compared byte for byte.
  async function probe(id, headers) {
    const h = { ...headers, 'x-request-id': 'probe' };
    const base = `${server.url}/v1/jobs/${id}`;
    const out = {};
    for (const [name, url, method] of [
      ['get', base, 'GET'],
      ['result', `${base}/result`, 'GET'],
      ['result-transcoded', `${base}/result?format=gltf&draco=true`, 'GET'],
      ['result-bad-query', `${base}/result?format=nope`, 'GET'],
      ['report', `${base}/report`, 'GET'],
      ['delete', base, 'DELETE'],
    ]) {
      const r = await request(url, { method, headers: h });
      out[name] = { status: r.status, type: r.headers.get('content-type'), body: r.text() };
    }
    return out;
  }

  test("every job endpoint with the other key is the 404 of an unknown id, both ways", async () => {
    for (const [owner, other] of [['a', 'b'], ['b', 'a']]) {
      const job = assertJob(await submit(server, tetraGlb(), { headers: bearer(owner) }), 202);
      assert.equal((await waitJob(server, job.id, { headers: bearer(owner) })).status, 'succeeded');

      const foreign = await probe(job.id, bearer(other));
      for (const [name, r] of Object.entries(foreign)) {
        assert.equal(r.status, 404, `${name} of ${owner}'s job with ${other}'s key: ${r.body}`);
        const body = JSON.parse(r.body);
        assert.equal(body.error.code, 'job_not_found', name);
        assert.equal(body.error.job_id, undefined, `${name}: the 404 names no job`);
      }
      // The other key's DELETE neither cancelled nor deleted anything.
      const still = assertJob(await request(`${server.url}/v1/jobs/${job.id}`, { headers: bearer(owner) }));
      assert.equal(still.status, 'succeeded');
      assert.equal((await request(`${server.url}/v1/jobs/${job.id}/result`, { headers: bearer(owner) })).status, 200);
      assert.equal((await request(`${server.url}/v1/jobs/${job.id}/report`, { headers: bearer(owner) })).status, 200);

      // Once the owner deleted it the id is unknown: the other key's answers are the same bytes as before.
      assert.equal((await request(`${server.url}/v1/jobs/${job.id}`, { method: 'DELETE', headers: bearer(owner) })).status, 204);
      assert.deepEqual(await probe(job.id, bearer(other)), foreign, 'a foreign job answers exactly like an unknown id');
      assert.deepEqual(await probe(job.id, bearer(owner)), foreign, "and like the owner's own answer for a deleted job");
      assertError(await request(`${server.url}/v1/jobs/${job.id}`, { headers: bearer(other) }), 404, 'job_not_found');

      const denied = server.events('job_access_denied').filter((e) => e.job_id === job.id);
      assert.equal(denied.length, 6, 'each refused request is logged');
      for (const e of denied) {
        assert.equal(e.key_id, `team-${other}`);
        assert.equal(e.owner, `team-${owner}`);
      }
      const lines = server.events('request').filter((l) => l.path.startsWith(`/v1/jobs/${job.id}`) && l.status === 404);
      assert.ok(lines.length >= 12 && lines.every((l) => ['team-a', 'team-b'].includes(l.key_id)), 'request lines carry the key id');
    }
  });

  test("another key's DELETE of a running job leaves it running", async () => {
    const job = assertJob(await submit(server, tetraGlb(), { headers: { ...bearer('a'), ...slow(1500) } }), 202);
    await waitJob(server, job.id, { headers: bearer('a'), until: (j) => j.status === 'running' });
    assertError(await request(`${server.url}/v1/jobs/${job.id}`, { method: 'DELETE', headers: bearer('b') }), 404, 'job_not_found');
    const now = assertJob(await request(`${server.url}/v1/jobs/${job.id}`, { headers: bearer('a') }));
    assert.equal(now.status, 'running');
    assert.equal(now.cancel_requested, false);
    assert.equal((await waitJob(server, job.id, { headers: bearer('a') })).status, 'succeeded');
  });

  test('Idempotency-Key of one key never replays the job of another', async () => {
    const h = { 'idempotency-key': 'shared-key-name' };
    const a = assertJob(await submit(server, tetraGlb(), { headers: { ...bearer('a'), ...h } }), 202);
    const b = await submit(server, tetraGlb(), { headers: { ...bearer('b'), ...h } });
    assertJob(b, 202);
    assert.notEqual(b.json.id, a.id);
    assert.equal(b.headers.get('idempotent-replayed'), null);
    await waitJob(server, a.id, { headers: bearer('a') });
    await waitJob(server, b.json.id, { headers: bearer('b') });
  });

  test('an operator key sees, reads and deletes every job; a metrics key only reads /metrics', async () => {
    const job = assertJob(await submit(server, tetraGlb(), { headers: bearer('a') }), 202);
    assert.equal((await waitJob(server, job.id, { headers: bearer('ops') })).status, 'succeeded');
    assert.equal((await request(`${server.url}/v1/jobs/${job.id}/result`, { headers: bearer('ops') })).status, 200);
    const report = await request(`${server.url}/v1/jobs/${job.id}/report`, { headers: bearer('ops') });
    assert.equal(report.status, 200);
    assert.equal((await request(`${server.url}/v1/jobs/${job.id}`, { method: 'DELETE', headers: bearer('ops') })).status, 204);
    assertError(await request(`${server.url}/v1/jobs/${job.id}`, { headers: bearer('a') }), 404, 'job_not_found');
    // The operator's own jobs are its own: a team key does not see them.
    const mine = assertJob(await submit(server, tetraGlb(), { headers: bearer('ops') }), 202);
    assertError(await request(`${server.url}/v1/jobs/${mine.id}`, { headers: bearer('a') }), 404, 'job_not_found');
    await waitJob(server, mine.id, { headers: bearer('ops') });

    for (const [method, p] of [['POST', '/v1/jobs'], ['GET', `/v1/jobs/${mine.id}`], ['GET', '/v1/openapi.yaml']]) {
      const r = await request(`${server.url}${p}`, { method, headers: { 'content-type': 'model/gltf-binary', ...bearer('prom') }, body: method === 'POST' ? tetraGlb() : undefined });
      assertError(r, 401, 'unauthorized');
      assert.match(r.json.error.message, /\/metrics only/);
    }
    for (const headers of [{}, bearer('a'), { authorization: 'Bearer nope' }]) {
      const r = await request(`${server.url}/metrics`, { headers });
      assertError(r, 401, 'unauthorized');
      assert.match(r.headers.get('www-authenticate'), /^Bearer/);
    }
    for (const k of ['prom', 'ops']) {
      const r = await request(`${server.url}/metrics`, { headers: bearer(k) });
      assert.equal(r.status, 200, k);
      assert.match(r.text(), /^nonobtuse_jobs\{state="succeeded"\} \d+$/m);
    }
    const text = (await request(`${server.url}/metrics`, { headers: bearer('prom') })).text();
    assertNoKeyInClear(text, '/metrics');
    assert.ok(metricValue(text, 'nonobtuse_key_jobs_submitted_total', { key_id: 'team-a' }) >= 4, text);
    assert.ok(metricValue(text, 'nonobtuse_key_jobs_submitted_total', { key_id: 'team-b' }) >= 2);
    assert.ok(metricValue(text, 'nonobtuse_key_jobs_submitted_total', { key_id: 'ops' }) >= 1);
    assert.ok(metricValue(text, 'nonobtuse_key_jobs_finished_total', { key_id: 'team-a', status: 'succeeded' }) >= 4);
    assert.ok(metricValue(text, 'nonobtuse_key_job_access_denied_total', { key_id: 'team-b' }) >= 7);
    assert.equal(metricValue(text, 'nonobtuse_api_keys', { role: 'client' }), 2);
    assert.equal(metricValue(text, 'nonobtuse_api_keys', { role: 'operator' }), 1);
    assert.equal(metricValue(text, 'nonobtuse_api_keys', { role: 'metrics' }), 1);
    // Health and readiness stay open to probes.
    for (const p of ['/healthz', '/readyz']) assert.equal((await request(server.url + p)).status, 200, p);
  });

  test('the quota and its 429 count per key', async () => {
    const held = [];
    for (let i = 0; i < 2; ++i) held.push(assertJob(await submit(server, tetraGlb(), { headers: { ...bearer('a'), ...slow(3000) } }), 202).id);
    const refused = await submit(server, tetraGlb(), { headers: bearer('a') });
    assertError(refused, 429, 'quota_exceeded');
    assert.match(refused.json.error.message, /API key 'team-a' already has 2 queued or running jobs/);
    // The other key's quota is its own; the operator's too.
    const b = assertJob(await submit(server, tetraGlb(), { headers: bearer('b') }), 202);
    const o = assertJob(await submit(server, tetraGlb(), { headers: bearer('ops') }), 202);
    const text = (await request(`${server.url}/metrics`, { headers: bearer('ops') })).text();
    assert.equal(metricValue(text, 'nonobtuse_key_rejects_total', { key_id: 'team-a', reason: 'quota_exceeded' }), 1);
    assert.equal(metricValue(text, 'nonobtuse_key_rejects_total', { key_id: 'team-b', reason: 'quota_exceeded' }), undefined);
    assert.equal(metricValue(text, 'nonobtuse_key_jobs_active', { key_id: 'team-a' }), 2);
    for (const id of held) {
      const r = await request(`${server.url}/v1/jobs/${id}`, { method: 'DELETE', headers: bearer('a') });
      assert.ok([200, 202].includes(r.status), `${r.status}`);
    }
    await waitJob(server, b.id, { headers: bearer('b') });
    await waitJob(server, o.id, { headers: bearer('ops') });
    for (const id of held) assert.equal((await waitJob(server, id, { headers: bearer('a') })).status, 'cancelled');
    assert.equal(metricValue((await request(`${server.url}/metrics`, { headers: bearer('ops') })).text(), 'nonobtuse_key_jobs_active', { key_id: 'team-a' }), undefined);
  });
});

test('SIGHUP re-reads the keys: a removed key fails at once, its running job finishes for the operator alone', async () => {
  const file = keyFile('rotate-hup', [`${KEYS.a} id=team-a`, `${KEYS.b} id=team-b`, `${KEYS.ops} id=ops role=operator`]);
  // No polling: only the signal re-reads the file.
  const server = await startServer({ args: ['--api-key-file', file, '--api-key-poll-s', '0', '--workers', '1', '--enable-test-hooks'] });
  try {
    const job = assertJob(await submit(server, tetraGlb(), { headers: { ...bearer('a'), ...slow(1500) } }), 202);
    await waitJob(server, job.id, { headers: bearer('a'), until: (j) => j.status === 'running' });
    writeKeys(file, [`${KEYS.b} id=team-b`, `${KEYS.ops} id=ops role=operator`, `${KEYS.c} id=team-c`]);
    await sleep(100);
    assert.equal((await request(`${server.url}/v1/jobs/${job.id}`, { headers: bearer('a') })).status, 200, 'nothing changes before the signal');
    assertError(await submit(server, tetraGlb(), { headers: bearer('c') }), 401, 'unauthorized');

    server.proc.kill('SIGHUP');
    const reloaded = await waitEvent(server, 'api_keys_reloaded');
    assert.equal(reloaded.trigger, 'SIGHUP');
    assert.deepEqual(reloaded.added_ids, ['team-c']);
    assert.deepEqual(reloaded.removed_ids, ['team-a']);
    assert.equal(reloaded.keys, 3);
    for (const p of [`/v1/jobs/${job.id}`, `/v1/jobs/${job.id}/result`, '/v1/openapi.yaml']) {
      assertError(await request(`${server.url}${p}`, { headers: bearer('a') }), 401, 'unauthorized');
    }
    const c = assertJob(await submit(server, tetraGlb(), { headers: bearer('c') }), 202);

    // The removed key's job runs to its end; its result is the operator's alone.
    assert.equal((await waitJob(server, job.id, { headers: bearer('ops') })).status, 'succeeded');
    assert.equal((await request(`${server.url}/v1/jobs/${job.id}/result`, { headers: bearer('ops') })).status, 200);
    for (const k of ['b', 'c']) assertError(await request(`${server.url}/v1/jobs/${job.id}/result`, { headers: bearer(k) }), 404, 'job_not_found');
    assert.equal((await waitJob(server, c.id, { headers: bearer('c') })).status, 'succeeded');

    // A broken file is refused and the keys in use stay.
    writeKeys(file, [`${KEYS.b} id=team-b`, `${KEYS.b} id=team-b`]);
    server.proc.kill('SIGHUP');
    const failed = await waitEvent(server, 'api_keys_reload_failed');
    assert.match(failed.error, /line 2: repeats the key of line 1/);
    assert.equal(failed.keys_in_use, 3);
    assert.equal((await request(`${server.url}/v1/jobs/${c.id}`, { headers: bearer('c') })).status, 200);
    assert.equal((await request(`${server.url}/healthz`)).status, 200, 'SIGHUP does not stop the server');
  } finally {
    assert.equal((await server.stop()).code, 0);
  }
  assertNoKeyInClear(JSON.stringify(server.logs), 'the log');
});

test('a sync request whose key is removed while its job runs gets 401, not the result', async () => {
  const file = keyFile('rotate-sync', [`${KEYS.a} id=team-a`, `${KEYS.b} id=team-b`]);
  const server = await startServer({ args: ['--api-key-file', file, '--api-key-poll-s', '0', '--enable-test-hooks'] });
  try {
    const sync = (k) =>
      request(`${server.url}/v1/remesh`, {
        method: 'POST',
        headers: { 'content-type': 'model/gltf-binary', ...bearer(k), ...slow(2000) },
        body: tetraGlb(),
      });
    const a = sync('a');
    const b = sync('b');
    await waitEvent(server, 'job_queued', 2);
    writeKeys(file, [`${KEYS.b} id=team-b`]);
    server.proc.kill('SIGHUP');
    await waitEvent(server, 'api_keys_reloaded');
    const refused = await a;
    assertError(refused, 401, 'unauthorized');
    assert.match(refused.json.error.message, /removed while the job ran/);
    assert.equal(refused.headers.get('x-nonobtuse-job-id'), null, 'not even the job id');
    const kept = await b;
    assert.equal(kept.status, 200, kept.text().slice(0, 300));
    assert.equal(kept.headers.get('content-type'), 'model/gltf-binary');
  } finally {
    assert.equal((await server.stop()).code, 0);
  }
});

test("a removed key's job sends no webhook; the other key's does", async () => {
  const received = [];
  const hook = http.createServer((req, res) => {
    received.push(req.url);
    req.resume();
    req.on('end', () => {
      res.statusCode = 204;
      res.end();
    });
  });
  await new Promise((r) => hook.listen(0, '127.0.0.1', r));
  const file = keyFile('rotate-hook', [`${KEYS.a} id=team-a`, `${KEYS.b} id=team-b`, `${KEYS.ops} id=ops role=operator`]);
  const server = await startServer({
    args: ['--api-key-file', file, '--api-key-poll-s', '0', '--enable-test-hooks', '--workers', '2', '--webhook-allow-hosts', '127.0.0.1'],
  });
  try {
    const hookUrl = (k) => `callback_url=${encodeURIComponent(`http://127.0.0.1:${hook.address().port}/${k}`)}`;
    const jobs = {};
    for (const k of ['a', 'b']) {
      jobs[k] = assertJob(await submit(server, tetraGlb(), { query: hookUrl(k), headers: { ...bearer(k), ...slow(1500) } }), 202).id;
    }
    writeKeys(file, [`${KEYS.b} id=team-b`, `${KEYS.ops} id=ops role=operator`]);
    server.proc.kill('SIGHUP');
    await waitEvent(server, 'api_keys_reloaded');
    const b = await waitJob(server, jobs.b, { headers: bearer('b'), until: (j) => j.callback.state !== 'pending', timeoutMs: 15_000 });
    assert.equal(b.callback.state, 'delivered');
    const a = await waitJob(server, jobs.a, { headers: bearer('ops'), until: (j) => j.callback.state !== 'pending', timeoutMs: 15_000 });
    assert.equal(a.status, 'succeeded');
    assert.equal(a.callback.state, 'failed');
    assert.equal(a.callback.attempts, 0);
    assert.deepEqual(received, ['/b']);
    const skipped = await waitEvent(server, 'webhook_skipped');
    assert.equal(skipped.job_id, jobs.a);
    assert.equal(skipped.key_id, 'team-a');
  } finally {
    assert.equal((await server.stop()).code, 0);
    hook.close();
  }
});

test('the key file is re-read when it changes, without a signal', async () => {
  const file = keyFile('rotate-poll', [`${KEYS.a} id=team-a`, `${KEYS.b} id=team-b`]);
  const server = await startServer({ args: ['--api-key-file', file, '--api-key-poll-s', '0.1'] });
  try {
    const job = assertJob(await submit(server, tetraGlb(), { headers: bearer('a') }), 202);
    await waitJob(server, job.id, { headers: bearer('a') });
    // Team a rotates its key: the new key under the same id keeps the team's jobs.
    writeKeys(file, [`${KEYS.c} id=team-a`, `${KEYS.b} id=team-b`]);
    const reloaded = await waitEvent(server, 'api_keys_reloaded');
    assert.equal(reloaded.trigger, 'file_changed');
    assert.deepEqual(reloaded.removed_ids, []);
    assertError(await request(`${server.url}/v1/jobs/${job.id}`, { headers: bearer('a') }), 401, 'unauthorized');
    assert.equal(assertJob(await request(`${server.url}/v1/jobs/${job.id}`, { headers: bearer('c') })).id, job.id);
    // An edit in place (no rename) is seen too.
    writeFileSync(file, `${KEYS.c} id=team-a\n`);
    await waitEvent(server, 'api_keys_reloaded', 2);
    assertError(await request(`${server.url}/v1/jobs/${job.id}`, { headers: bearer('b') }), 401, 'unauthorized');
  } finally {
    assert.equal((await server.stop()).code, 0);
  }
});

test('--metrics-listen serves /metrics alone on its own address, with --metrics-auth there', async () => {
  const plain = await startServer({ args: ['--metrics-listen', '127.0.0.1:0'] });
  try {
    const metricsUrl = plain.events('listening')[0].metrics_url;
    assert.match(metricsUrl, /^http:\/\/127\.0\.0\.1:\d+\/metrics$/);
    assert.notEqual(new URL(metricsUrl).port, new URL(plain.url).port);
    const m = await request(metricsUrl);
    assert.equal(m.status, 200);
    assert.match(m.text(), /^nonobtuse_queue_capacity 64$/m);
    assert.doesNotMatch(m.text(), /nonobtuse_key_/, 'no per-key series without keys');
    assertError(await request(`${plain.url}/metrics`), 404, 'not_found');
    const base = metricsUrl.replace(/\/metrics$/, '');
    for (const p of ['/healthz', '/v1/jobs/0', '/']) assertError(await request(base + p), 404, 'not_found');
    // The API itself is unchanged: no key needed without --api-key-file.
    const job = assertJob(await submit(plain, tetraGlb()), 202);
    assert.equal((await waitJob(plain, job.id)).status, 'succeeded');
  } finally {
    assert.equal((await plain.stop()).code, 0);
  }

  const file = keyFile('metrics-listen', [`${KEYS.a} id=team-a`, `${KEYS.prom} id=prom role=metrics`]);
  const keyed = await startServer({ args: ['--api-key-file', file, '--metrics-listen', '127.0.0.1:0', '--metrics-auth'] });
  try {
    const metricsUrl = keyed.events('listening')[0].metrics_url;
    assertError(await request(metricsUrl), 401, 'unauthorized');
    assertError(await request(metricsUrl, { headers: bearer('a') }), 401, 'unauthorized');
    assert.equal((await request(metricsUrl, { headers: bearer('prom') })).status, 200);
    assertError(await request(`${keyed.url}/metrics`, { headers: bearer('prom') }), 404, 'not_found');
  } finally {
    assert.equal((await keyed.stop()).code, 0);
  }
});

test('without --api-key-file SIGHUP keeps its default and ends the server', async () => {
  const server = await startServer();
  server.proc.kill('SIGHUP');
  const { signal } = await server.exited;
  assert.equal(signal, 'SIGHUP');
});

test('key file and metrics options are checked at start, naming the line but never the key', () => {
  const run = (args) => spawnSync(serverBin, ['--port', '0', ...args], { encoding: 'utf8', timeout: 10_000 });
  const cases = [
    [[`${KEYS.a} id=team-a`, `${KEYS.b} id=team-a role=operator`], /line 2: id 'team-a' has role client on an earlier line/],
    [[`${KEYS.a} ${KEYS.b}`], /line 1: field 2 is not id=NAME or role=/],
    [[`${KEYS.a} id=a/b`], /line 1: id 'a\/b' is not/],
    [['# nothing'], /holds no key/],
  ];
  for (const [i, [lines, message]] of cases.entries()) {
    const r = run(['--api-key-file', keyFile(`bad-${i}`, lines)]);
    assert.equal(r.status, 2, r.stderr);
    assert.match(r.stderr, message);
    assertNoKeyInClear(r.stderr, 'the error');
  }
  let r = run(['--metrics-auth']);
  assert.equal(r.status, 2);
  assert.match(r.stderr, /metrics-auth: needs --api-key-file with a role=metrics or role=operator key/);
  r = run(['--metrics-auth', '--api-key-file', keyFile('clients-only', [`${KEYS.a}`])]);
  assert.equal(r.status, 2);
  for (const bad of ['9100', 'localhost:', '::1:9100', '[::1:9100', 'host:70000']) {
    r = run(['--metrics-listen', bad]);
    assert.equal(r.status, 2, `${bad}: ${r.stderr}`);
    assert.match(r.stderr, /metrics-listen/);
  }
  const help = spawnSync(serverBin, ['--help'], { encoding: 'utf8' }).stdout;
  for (const flag of ['--api-key-poll-s', '--metrics-auth', '--metrics-listen', '--metrics-key-ids', 'KEY [id=NAME] [role=client|operator|metrics]']) {
    assert.ok(help.includes(flag), flag);
  }
});
