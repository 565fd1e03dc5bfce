// Replicas sharing one Redis (--queue redis://): every endpoint from any replica,
// a replica killed (-9) or paused (SIGSTOP) mid-job, a stale result fenced out,
// Redis stopped and restarted, SIGTERM handing work back, and job ownership by
// API key across replicas. Each run starts its own redis-server on a free
// loopback port with a temporary directory. redis-server comes from
// packages.txt: when it is missing this suite fails, it is not skipped.
import assert from 'node:assert/strict';
import { spawn, spawnSync } from 'node:child_process';
import { mkdtempSync, readdirSync, rmSync, writeFileSync } from 'node:fs';
import http from 'node:http';
import net from 'node:net';
import os from 'node:os';
import path from 'node:path';
import { after, before, describe, test } from 'node:test';
import { assertError, assertJob, request, sleep, startServer, submit, tools, validate, waitJob } from './helpers.mjs';
import { tetraGlb } from './meshes.mjs';

const slow = (ms) => ({ 'x-nonobtuse-test-delay-ms': String(ms) });
// Short where a lease is meant to lapse (failover); long elsewhere, so that a
// healthy replica on a loaded CI machine never misses its renewals.
const LEASE_S = 2;
const CALM_LEASE_S = 10;

let dir;
let redis;

function freePort() {
  return new Promise((resolve, reject) => {
    const s = net.createServer();
    s.once('error', reject);
    s.listen(0, '127.0.0.1', () => {
      const { port } = s.address();
      s.close(() => resolve(port));
    });
  });
}

function redisCli(port, ...args) {
  const r = spawnSync('redis-cli', ['-h', '127.0.0.1', '-p', String(port), '--raw', ...args], {
    encoding: 'utf8',
    timeout: 10_000,
  });
  if (r.error) throw r.error;
  return r.stdout.trim();
}

// A redis-server of our own: loopback, a free port, its files in `dir`; AOF on
// when asked (the restart test), no RDB snapshots.
async function startRedis({ port, aof = false, dataDir }) {
  const which = spawnSync('redis-server', ['--version'], { encoding: 'utf8' });
  assert.ok(!which.error, 'redis-server is not on PATH (packages.txt installs it): this suite needs it');
  port ??= await freePort();
  const proc = spawn('redis-server', [
    '--bind', '127.0.0.1', '--port', String(port), '--dir', dataDir, '--save', '',
    '--appendonly', aof ? 'yes' : 'no', '--appendfsync', 'always', '--protected-mode', 'yes',
  ], { stdio: ['ignore', 'pipe', 'pipe'] });
  let out = '';
  proc.stdout.on('data', (c) => (out += c));
  const exited = new Promise((resolve) => proc.on('exit', resolve));
  const end = Date.now() + 10_000;
  for (let i = 0; i < 500 && Date.now() < end; ++i) {
    if (proc.exitCode !== null) break;
    if (redisCli(port, 'PING') === 'PONG') {
      return {
        port,
        proc,
        url: `redis://127.0.0.1:${port}`,
        async stop(signal = 'SIGTERM') {
          if (proc.exitCode === null && proc.signalCode === null) proc.kill(signal);
          const t = setTimeout(() => proc.kill('SIGKILL'), 10_000);
          await exited;
          clearTimeout(t);
        },
      };
    }
    await sleep(20);
  }
  proc.kill('SIGKILL');
  throw new Error(`redis-server did not start on ${port}: ${out.slice(-500)}`);
}

function replica(url, args = [], { lease = LEASE_S } = {}) {
  return startServer({
    args: ['--queue', url, '--enable-test-hooks', '--workers', '1', '--lease-s', String(lease),
      '--drain-grace-s', '10', ...args],
  });
}

function validateGltf(buf, name) {
  const f = path.join(dir, `${name}.glb`);
  writeFileSync(f, buf);
  const r = spawnSync(process.execPath, [path.join(tools, 'validate_gltf.mjs'), f], { encoding: 'utf8', timeout: 120_000 });
  return JSON.parse(r.stdout.trim().split('\n')[0]);
}

// The replica whose worker started `id` (attempt `attempt`), from the job_started log lines.
async function runnerOf(replicas, id, attempt = 1, timeoutMs = 10_000) {
  const end = Date.now() + timeoutMs;
  for (let i = 0; i < 1000 && Date.now() < end; ++i) {
    for (const r of replicas) {
      if (r.events('job_started').some((e) => e.job_id === id && e.attempt === attempt)) return r;
    }
    await sleep(20);
  }
  throw new Error(`no replica started job ${id} (attempt ${attempt}) in ${timeoutMs} ms`);
}

function metric(text, name, labels = '') {
  const line = text.split('\n').find((l) => l.startsWith(`${name}${labels} `) || (labels === '' && l.startsWith(`${name} `)));
  return line ? Number(line.split(' ').pop()) : 0;
}

function pendingInGroup(port) {
  return Number(redisCli(port, 'XPENDING', 'nonobtuse:queue', 'workers').split('\n')[0]);
}

before(async () => {
  // Compiles the schemas now (about a second on a busy machine), not while a test's job runs.
  validate('job', {});
  validate('error', {});
  dir = mkdtempSync(path.join(os.tmpdir(), 'nonobtuse-redis-'));
  redis = await startRedis({ dataDir: dir });
});
after(async () => {
  await redis?.stop();
  rmSync(dir, { recursive: true, force: true });
});

describe('two replicas, one Redis', () => {
  let a;
  let b;
  before(async () => {
    const args = ['--webhook-allow-hosts', '127.0.0.1'];
    [a, b] = await Promise.all([replica(redis.url, args, { lease: CALM_LEASE_S }), replica(redis.url, args, { lease: CALM_LEASE_S })]);
  });
  after(async () => {
    await Promise.all([a?.stop(), b?.stop()]);
  });

  test('jobs posted round-robin are read, fetched and deleted on the other replica', async () => {
    const ids = [];
    for (let i = 0; i < 4; ++i) {
      // 300 ms each, so that one worker cannot take them all.
      const r = await submit(i % 2 ? b : a, tetraGlb(), { headers: slow(300) });
      const job = assertJob(r, 202);
      assert.ok(job.attempts <= 1);
      ids.push(job.id);
    }
    for (let i = 0; i < ids.length; ++i) {
      const other = i % 2 ? a : b;
      const job = await waitJob(other, ids[i]);
      assert.equal(job.status, 'succeeded', JSON.stringify(job.error));
      assert.equal(job.attempts, 1);
      assert.ok(job.report, 'the report travels with the job');
      const res = await request(`${other.url}/v1/jobs/${ids[i]}/result`);
      assert.equal(res.status, 200);
      assert.equal(res.buf.length, job.output.bytes);
      assert.equal(validateGltf(res.buf, `rr${i}`).errors, 0);
      const rep = await request(`${other.url}/v1/jobs/${ids[i]}/report`);
      assert.equal(rep.status, 200);
      assert.equal(rep.json.method, job.report.method);
    }
    // Both replicas' workers took part (one worker each, four jobs).
    const ranOn = new Set(ids.map((id) => [a, b].find((r) => r.events('job_started').some((e) => e.job_id === id))));
    assert.equal(ranOn.size, 2, 'jobs ran on both replicas');
    // DELETE on the replica the job was not posted to; then it is gone from both.
    const del = await request(`${b.url}/v1/jobs/${ids[0]}`, { method: 'DELETE' });
    assert.equal(del.status, 204);
    assertError(await request(`${a.url}/v1/jobs/${ids[0]}`), 404, 'job_not_found');
    assertError(await request(`${b.url}/v1/jobs/${ids[0]}/result`), 404, 'job_not_found');
    assert.equal(pendingInGroup(redis.port), 0);
  });

  test('a queued job cancelled on the other replica never runs; a running one stops', async () => {
    // Occupy both workers, then queue one more and cancel it from the other side.
    const busy = [];
    for (let i = 0; i < 2; ++i) busy.push(assertJob(await submit(a, tetraGlb(), { headers: slow(2500) }), 202).id);
    const queued = assertJob(await submit(a, tetraGlb()), 202).id;
    const del = await request(`${b.url}/v1/jobs/${queued}`, { method: 'DELETE' });
    const cancelled = assertJob(del, 200);
    assert.equal(cancelled.status, 'cancelled');
    // A running job cancelled from the replica not running it stops within one lease period.
    const t0 = Date.now();
    const stop = await request(`${b.url}/v1/jobs/${busy[0]}`, { method: 'DELETE' });
    assert.ok([200, 202].includes(stop.status), `DELETE running: ${stop.status}`);
    const end = await waitJob(a, busy[0]);
    assert.equal(end.status, 'cancelled');
    // Seen at the running replica's next renewal (every 0.5 s here); generous for a loaded CI box.
    assert.ok(Date.now() - t0 < 5000, `cancel took ${Date.now() - t0} ms`);
    await waitJob(a, busy[1]);
    const never = await waitJob(b, queued);
    assert.equal(never.status, 'cancelled');
    assert.equal(never.started_at, null, 'the cancelled job never started');
    assert.ok(![a, b].some((r) => r.events('job_started').some((e) => e.job_id === queued)));
  });

  test('the webhook comes from whichever replica ran the job; its state is seen on both', async () => {
    const received = [];
    const hook = http.createServer((req, res) => {
      let body = '';
      req.on('data', (c) => (body += c));
      req.on('end', () => {
        received.push(JSON.parse(body));
        res.statusCode = 204;
        res.end();
      });
    });
    await new Promise((r) => hook.listen(0, '127.0.0.1', r));
    try {
      const url = `http://127.0.0.1:${hook.address().port}/done`;
      const job = assertJob(await submit(a, tetraGlb(), { query: `callback_url=${encodeURIComponent(url)}` }), 202);
      for (const r of [a, b]) {
        const done = await waitJob(r, job.id, { until: (j) => j.callback.state !== 'pending', timeoutMs: 15_000 });
        assert.equal(done.callback.state, 'delivered');
        assert.equal(done.callback.attempts, 1);
      }
      assert.equal(received.length, 1);
      assert.equal(received[0].id, job.id);
      assert.equal(received[0].status, 'succeeded');
      assert.equal(received[0].attempts, 1);
    } finally {
      hook.close();
    }
  });

  test('POST /v1/remesh (synchronous) is answered by the replica that took it', async () => {
    const r = await request(`${b.url}/v1/remesh`, { method: 'POST', headers: { 'content-type': 'model/gltf-binary', accept: 'application/json' }, body: tetraGlb() });
    assert.equal(r.status, 200);
    assert.equal(r.json.output.faces > 0, true);
    assertError(await request(`${a.url}/v1/jobs/${r.headers.get('x-nonobtuse-job-id')}`), 404, 'job_not_found');
  });

  test('/metrics reports the shared queue depth and this replica\'s own counters', async () => {
    const m = await request(`${a.url}/metrics`);
    const text = m.text();
    assert.match(text, /^nonobtuse_queue_depth \d+/m);
    assert.equal(metric(text, 'nonobtuse_redis_up'), 1);
  });
});

describe('failover', () => {
  test('kill -9 of the replica running a job: the other finishes it (attempt 2)', async () => {
    const [a, b] = await Promise.all([replica(redis.url), replica(redis.url)]);
    try {
      const id = assertJob(await submit(a, tetraGlb(), { headers: slow(2000) }), 202).id;
      const runner = await runnerOf([a, b], id);
      const survivor = runner === a ? b : a;
      await sleep(200);
      const killedAt = Date.now();
      runner.proc.kill('SIGKILL');
      await runner.exited;
      const job = await waitJob(survivor, id, { timeoutMs: 20_000 });
      const tookMs = Date.now() - killedAt;
      assert.equal(job.status, 'succeeded', JSON.stringify(job.error));
      assert.equal(job.attempts, 2);
      assert.ok(survivor.events('job_reclaimed').some((e) => e.job_id === id));
      const res = await request(`${survivor.url}/v1/jobs/${id}/result`);
      assert.equal(res.status, 200);
      assert.equal(validateGltf(res.buf, 'failover').errors, 0);
      assert.equal(pendingInGroup(redis.port), 0, 'nothing pending in the group');
      // Lease + its detection (0.5 s) + the 2 s job again: well under 12 s.
      assert.ok(tookMs < 12_000, `failover took ${tookMs} ms`);
      console.log(`# failover after kill -9: ${tookMs} ms to succeeded (lease ${LEASE_S} s, job 2 s)`);
    } finally {
      await Promise.all([a.stop(), b.stop()]);
    }
  });

  test('SIGSTOP past the lease: the other completes it, the paused one\'s late result is fenced out', async () => {
    const [a, b] = await Promise.all([replica(redis.url), replica(redis.url)]);
    try {
      const id = assertJob(await submit(a, tetraGlb(), { headers: slow(2500) }), 202).id;
      const paused = await runnerOf([a, b], id);
      const other = paused === a ? b : a;
      paused.proc.kill('SIGSTOP');
      const job = await waitJob(other, id, { timeoutMs: 20_000 });
      assert.equal(job.status, 'succeeded');
      assert.equal(job.attempts, 2);
      const before = await request(`${other.url}/v1/jobs/${id}/result`);
      paused.proc.kill('SIGCONT');
      // The resumed replica learns at its next renewal (or at its write) that the job moved on.
      const end = Date.now() + 10_000;
      let outcome;
      for (let i = 0; i < 500 && Date.now() < end && !outcome; ++i) {
        outcome = paused.logs.find((l) => l.job_id === id && ['job_abandoned', 'job_result_rejected'].includes(l.event));
        if (!outcome) await sleep(20);
      }
      assert.ok(outcome, 'the paused replica gave the job up or had its result rejected');
      const m = (await request(`${paused.url}/metrics`)).text();
      assert.ok(metric(m, 'nonobtuse_shared_jobs_total', '{event="lease_lost"}') + metric(m, 'nonobtuse_shared_jobs_total', '{event="stale_result"}') >= 1);
      const after = assertJob(await request(`${paused.url}/v1/jobs/${id}`));
      assert.equal(after.status, 'succeeded');
      assert.equal(after.attempts, 2);
      assert.equal(after.finished_at, job.finished_at, 'the stored result is the successor\'s');
      const res = await request(`${paused.url}/v1/jobs/${id}/result`);
      assert.ok(res.buf.equals(before.buf));
      assert.equal(paused.events('job_finished').filter((e) => e.job_id === id).length, 0);
    } finally {
      paused_cont(a, b);
      await Promise.all([a.stop(), b.stop()]);
    }
  });

  test('a job started --max-attempts times without finishing fails with attempts_exhausted', async () => {
    const r = await replica(redis.url, ['--max-attempts', '1']);
    const s = await replica(redis.url, ['--max-attempts', '1']);
    try {
      const id = assertJob(await submit(r, tetraGlb(), { headers: slow(3000) }), 202).id;
      const runner = await runnerOf([r, s], id);
      runner.proc.kill('SIGKILL');
      const job = await waitJob(runner === r ? s : r, id, { timeoutMs: 20_000 });
      assert.equal(job.status, 'failed');
      assert.equal(job.error.code, 'attempts_exhausted');
      assert.equal(job.attempts, 1);
    } finally {
      await Promise.all([r.stop(), s.stop()]);
    }
  });

  test('SIGTERM hands a running job back; another replica runs it to the end', async () => {
    // A grace shorter than the job: it is still running when the drain ends.
    const [a, b] = await Promise.all([replica(redis.url, ['--drain-grace-s', '0.3']), replica(redis.url, ['--drain-grace-s', '0.3'])]);
    try {
      const id = assertJob(await submit(a, tetraGlb(), { headers: slow(2000) }), 202).id;
      const runner = await runnerOf([a, b], id);
      const other = runner === a ? b : a;
      const { code } = await runner.stop();
      assert.equal(code, 0);
      assert.ok(runner.events('job_handed_back').some((e) => e.job_id === id), 'handed back on SIGTERM');
      const job = await waitJob(other, id, { timeoutMs: 20_000 });
      assert.equal(job.status, 'succeeded');
      assert.equal(job.attempts, 1, 'a hand-back is not a lost attempt');
      assert.equal(pendingInGroup(redis.port), 0);
    } finally {
      await Promise.all([a.stop(), b.stop()]);
    }
  });
});

function paused_cont(...replicas) {
  for (const r of replicas) if (r.proc.exitCode === null) r.proc.kill('SIGCONT');
}

describe('Redis down and back', () => {
  test('/readyz is 503 while Redis is down and 200 once it is back; queued jobs then run', async () => {
    const data = mkdtempSync(path.join(dir, 'aof-'));
    let own = await startRedis({ dataDir: data, aof: true });
    const a = await replica(own.url, [], { lease: CALM_LEASE_S });
    try {
      assert.equal((await request(`${a.url}/readyz`)).status, 200);
      // One worker: the first job runs, the others wait in the stream.
      const ids = [];
      for (let i = 0; i < 3; ++i) ids.push(assertJob(await submit(a, tetraGlb(), { headers: slow(300) }), 202).id);
      await own.stop();
      const t0 = Date.now();
      let down;
      for (let i = 0; i < 200 && Date.now() - t0 < 5000; ++i) {
        down = await request(`${a.url}/readyz`);
        if (down.status === 503) break;
        await sleep(25);
      }
      assertError(down, 503, 'not_ready');
      assertError(await request(`${a.url}/v1/jobs/${ids[0]}`), 503, 'queue_unavailable');
      assert.equal((await request(`${a.url}/healthz`)).status, 200, 'alive, only not ready');
      await sleep(500);
      own = await startRedis({ port: own.port, dataDir: data, aof: true });
      const t1 = Date.now();
      let up;
      for (let i = 0; i < 400 && Date.now() - t1 < 10_000; ++i) {
        up = await request(`${a.url}/readyz`);
        if (up.status === 200) break;
        await sleep(25);
      }
      assert.equal(up.status, 200, 'ready again once Redis is back');
      console.log(`# readyz back ${Date.now() - t1} ms after redis-server answered again`);
      for (const id of ids) {
        const job = await waitJob(a, id, { timeoutMs: 20_000 });
        assert.equal(job.status, 'succeeded', `${id}: ${JSON.stringify(job.error)}`);
      }
      assert.equal(a.proc.exitCode, null, 'the replica did not crash');
    } finally {
      await a.stop();
      await own.stop();
    }
  });
});

describe('blobs in a shared directory', () => {
  test('uploads and results above --max-blob-bytes live in --blob-dir, readable from any replica', async () => {
    const blobs = mkdtempSync(path.join(dir, 'blobs-'));
    const args = ['--blob-dir', blobs, '--max-blob-bytes', '100'];
    const [a, b] = await Promise.all([replica(redis.url, args, { lease: CALM_LEASE_S }), replica(redis.url, args, { lease: CALM_LEASE_S })]);
    try {
      const posted = await submit(a, tetraGlb(), { headers: slow(2000) });
      const { id } = posted.json;
      // Looked at before anything slow (the first schema validation) lets the job end.
      assert.ok(readdirSync(blobs).includes(`${id}.input`), 'the upload is a file');
      assert.equal(redisCli(redis.port, 'EXISTS', `nonobtuse:blob:${id}.input`), '0', 'and not in Redis');
      assertJob(posted, 202);
      const job = await waitJob(b, id);
      assert.equal(job.status, 'succeeded');
      const files = readdirSync(blobs);
      assert.ok(!files.includes(`${id}.input`), 'the upload went with the job\'s end');
      assert.ok(files.some((f) => f.startsWith(`${id}.result.`)), 'the result is a file');
      const res = await request(`${a.url}/v1/jobs/${id}/result`);
      assert.equal(res.status, 200);
      assert.equal(res.buf.length, job.output.bytes);
      assert.equal((await request(`${b.url}/v1/jobs/${id}`, { method: 'DELETE' })).status, 204);
      assert.ok(!readdirSync(blobs).some((f) => f.startsWith(id)), 'DELETE removes the files');
    } finally {
      await Promise.all([a.stop(), b.stop()]);
    }
  });
});

describe('owners across replicas', () => {
  test('a job of key A is a 404 for key B on every replica, and A\'s on every replica', async () => {
    const keyFile = path.join(dir, 'keys.txt');
    writeFileSync(keyFile, 'sk_team_a_5f1e2d3c4b5a6978 id=team-a\nsk_team_b_8a7b6c5d4e3f2a1b id=team-b\n');
    const keyA = { authorization: 'Bearer sk_team_a_5f1e2d3c4b5a6978' };
    const keyB = { authorization: 'Bearer sk_team_b_8a7b6c5d4e3f2a1b' };
    const args = ['--api-key-file', keyFile, '--max-jobs-per-client', '1'];
    const [a, b] = await Promise.all([replica(redis.url, args, { lease: CALM_LEASE_S }), replica(redis.url, args, { lease: CALM_LEASE_S })]);
    try {
      // Long enough to outlast the first schema validation (compiled on first use, ~1 s on a busy box).
      const id = assertJob(await submit(a, tetraGlb(), { headers: { ...keyA, ...slow(3000) } }), 202).id;
      // The quota counts per key across replicas, and so does the gauge of active jobs.
      assertError(await submit(b, tetraGlb(), { headers: keyA }), 429, 'quota_exceeded');
      const m = (await request(`${b.url}/metrics`)).text();
      assert.equal(metric(m, 'nonobtuse_key_jobs_active', '{key_id="team-a"}'), 1);
      const unknown = await request(`${b.url}/v1/jobs/0123456789abcdef0123456789abcdef`, { headers: keyB });
      for (const r of [a, b]) {
        const other = await request(`${r.url}/v1/jobs/${id}`, { headers: keyB });
        assertError(other, 404, 'job_not_found');
        assert.equal(other.json.error.message.replace(id, 'ID'), unknown.json.error.message.replace('0123456789abcdef0123456789abcdef', 'ID'));
        assertError(await request(`${r.url}/v1/jobs/${id}`, { method: 'DELETE', headers: keyB }), 404, 'job_not_found');
      }
      const job = await waitJob(b, id, { headers: keyA });
      assert.equal(job.status, 'succeeded');
      assertError(await request(`${b.url}/v1/jobs/${id}/result`, { headers: keyB }), 404, 'job_not_found');
      assert.equal((await request(`${b.url}/v1/jobs/${id}/result`, { headers: keyA })).status, 200);
      assert.equal(redisCli(redis.port, 'HGET', `nonobtuse:job:${id}`, 'owner'), 'team-a');
    } finally {
      await Promise.all([a.stop(), b.stop()]);
    }
  });
});

describe('soak', () => {
  test('3 replicas, random kill -9 and restarts for 20 s: every job ends once, with one result', async () => {
    const args = ['--max-attempts', '10', '--log-requests', 'false'];
    const all = [];
    const live = [];
    async function spawnReplica() {
      const r = await replica(redis.url, args);
      all.push(r);
      live.push(r);
    }
    await Promise.all([spawnReplica(), spawnReplica(), spawnReplica()]);
    const ids = [];
    let kills = 0;
    const t0 = Date.now();
    try {
      const posting = (async () => {
        for (let i = 0; i < 200 && Date.now() - t0 < 20_000; ++i) {
          const target = live[Math.floor(Math.random() * live.length)];
          try {
            const r = await submit(target, tetraGlb(), { headers: slow(100 + Math.floor(Math.random() * 500)), timeoutMs: 5000 });
            if (r.status === 202) ids.push(r.json.id);
          } catch {
            // The replica was killed under the request: the client retries elsewhere.
          }
          await sleep(50 + Math.random() * 100);
        }
      })();
      const chaos = (async () => {
        for (let i = 0; i < 10 && Date.now() - t0 < 18_000; ++i) {
          await sleep(1500 + Math.random() * 1500);
          if (live.length < 2) continue;
          const victim = live.splice(Math.floor(Math.random() * live.length), 1)[0];
          victim.proc.kill('SIGKILL');
          await victim.exited;
          kills++;
          await spawnReplica();
        }
      })();
      await Promise.all([posting, chaos]);
      assert.ok(ids.length >= 20, `${ids.length} jobs posted`);
      assert.ok(kills >= 3, `${kills} replicas killed`);
      const survivor = live[0];
      const end = Date.now() + 30_000;
      for (const id of ids) {
        const job = await waitJob(survivor, id, { timeoutMs: Math.max(1000, end - Date.now()) });
        assert.equal(job.status, 'succeeded', `${id}: ${JSON.stringify(job.error)}`);
        const res = await request(`${survivor.url}/v1/jobs/${id}/result`);
        assert.equal(res.status, 200);
        assert.equal(res.buf.length, job.output.bytes);
        // Finished (result stored) exactly once, whoever ran it and however often it was started.
        const finished = all.flatMap((r) => r.events('job_finished')).filter((e) => e.job_id === id);
        assert.equal(finished.length, 1, `${id} finished ${finished.length} times`);
      }
      // A job whose POST died with its replica (no id came back) still runs to its end.
      const drained = Date.now() + 10_000;
      for (let i = 0; i < 500 && Date.now() < drained; ++i) {
        if (Number(redisCli(redis.port, 'XLEN', 'nonobtuse:queue')) === 0) break;
        await sleep(20);
      }
      assert.equal(Number(redisCli(redis.port, 'XLEN', 'nonobtuse:queue')), 0, 'nothing queued');
      assert.equal(pendingInGroup(redis.port), 0, 'nothing pending');
      const restarted = ids.filter((id) => all.some((r) => r.events('job_reclaimed').some((e) => e.job_id === id))).length;
      console.log(`# soak: ${ids.length} jobs, ${kills} replicas killed, ${restarted} jobs taken over, all succeeded once in ${((Date.now() - t0) / 1000).toFixed(1)} s`);
    } finally {
      await Promise.all(live.map((r) => r.stop()));
    }
  });
});
