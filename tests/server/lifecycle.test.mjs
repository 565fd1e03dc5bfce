// Job lifecycle under the service's limits: per-job time limit, result TTL,
// the stored-bytes cap, the per-client quota, and SIGTERM drain.
import assert from 'node:assert/strict';
import { test } from 'node:test';
import { assertError, assertJob, mesh, request, sleep, startServer, submit, waitJob } from './helpers.mjs';
import { tetraGlb } from './meshes.mjs';

const slow = (ms) => ({ headers: { 'x-nonobtuse-test-delay-ms': String(ms) } });

test('a job running past --job-time-limit-s fails with time_limit_exceeded; sync answers 504', async () => {
  const server = await startServer({ args: ['--workers', '1', '--enable-test-hooks', '--job-time-limit-s', '0.5'] });
  try {
    const job = assertJob(await submit(server, tetraGlb(), slow(5000)), 202);
    assert.equal(job.options.time_budget_s, 0.45, 'the method budget sits below the hard limit');
    const t0 = Date.now();
    const done = await waitJob(server, job.id);
    assert.equal(done.status, 'failed');
    assert.equal(done.error.code, 'time_limit_exceeded');
    assert.ok(Date.now() - t0 < 2500);
    const sync = await request(`${server.url}/v1/remesh`, { method: 'POST', headers: { 'content-type': 'model/gltf-binary', ...slow(5000).headers }, body: tetraGlb() });
    assertError(sync, 504, 'time_limit_exceeded');
    assert.match(sync.json.error.job_id, /^[0-9a-f]{32}$/);
  } finally {
    assert.equal((await server.stop()).code, 0);
  }
});

test('finished jobs expire after --result-ttl-s', async () => {
  const server = await startServer({ args: ['--workers', '1', '--result-ttl-s', '1'] });
  try {
    const job = assertJob(await submit(server, tetraGlb()), 202);
    const done = await waitJob(server, job.id);
    assert.equal(done.status, 'succeeded');
    const ttl = Date.parse(done.expires_at) - Date.parse(done.finished_at);
    assert.ok(ttl >= 900 && ttl <= 1100, `expires_at - finished_at = ${ttl} ms`);
    assert.equal((await request(`${server.url}/v1/jobs/${job.id}/result`)).status, 200);
    let gone;
    for (let i = 0; i < 40 && !gone; ++i) {
      await sleep(100);
      const r = await request(`${server.url}/v1/jobs/${job.id}`);
      if (r.status === 404) gone = r;
    }
    assert.ok(gone, 'the job was forgotten within 4 s');
    assertError(gone, 404, 'job_not_found');
    assertError(await request(`${server.url}/v1/jobs/${job.id}/result`), 404, 'job_not_found');
    assert.ok(server.events('jobs_expired').length >= 1);
  } finally {
    assert.equal((await server.stop()).code, 0);
  }
});

test('--max-stored-bytes: old results are evicted (410), an upload that cannot fit is 503 storage_full', async () => {
  const spot = mesh('spot.draco.glb');  // ~24 KB result + report, ~0.4 MB charged while queued
  const server = await startServer({ args: ['--workers', '1', '--max-stored-bytes', '600000'] });
  try {
    const ids = [];
    for (let i = 0; i < 8; ++i) {
      const job = assertJob(await submit(server, spot), 202);
      assert.equal((await waitJob(server, job.id)).status, 'succeeded');
      ids.push(job.id);
    }
    const first = await request(`${server.url}/v1/jobs/${ids[0]}/result`);
    assertError(first, 410, 'result_gone');
    assertError(await request(`${server.url}/v1/jobs/${ids[0]}/report`), 410, 'result_gone');
    const job0 = assertJob(await request(`${server.url}/v1/jobs/${ids[0]}`));
    assert.equal(job0.status, 'succeeded');
    assert.equal(job0.output.bytes, null);
    assert.equal((await request(`${server.url}/v1/jobs/${ids.at(-1)}/result`)).status, 200, 'the newest result is kept');
    const metrics = (await request(`${server.url}/metrics`)).text();
    const stored = Number(/^nonobtuse_stored_bytes (\d+)/m.exec(metrics)[1]);
    assert.ok(stored <= 600000, `stored ${stored}`);
    const bunny = mesh('stanford-bunny.draco.glb');  // 69451 faces: more than the cap while queued
    assertError(await submit(server, bunny), 503, 'storage_full');
  } finally {
    assert.equal((await server.stop()).code, 0);
  }
});

test('--max-jobs-per-client: the quota is a 429 with Retry-After', async () => {
  const server = await startServer({ args: ['--workers', '1', '--enable-test-hooks', '--max-jobs-per-client', '2'] });
  try {
    const a = assertJob(await submit(server, tetraGlb(), slow(10_000)), 202);
    const b = assertJob(await submit(server, tetraGlb(), slow(10_000)), 202);
    assertError(await submit(server, tetraGlb()), 429, 'quota_exceeded');
    await request(`${server.url}/v1/jobs/${a.id}`, { method: 'DELETE' });
    const c = assertJob(await submit(server, tetraGlb()), 202);
    await request(`${server.url}/v1/jobs/${b.id}`, { method: 'DELETE' });
    assert.equal((await waitJob(server, c.id)).status, 'succeeded');
  } finally {
    assert.equal((await server.stop()).code, 0);
  }
});

test('SIGTERM drains: no new jobs, queued and running ones finish, exit 0', async () => {
  const server = await startServer({ args: ['--workers', '1', '--enable-test-hooks', '--drain-grace-s', '20'] });
  const jobs = [];
  for (let i = 0; i < 3; ++i) jobs.push(assertJob(await submit(server, tetraGlb(), slow(600)), 202));
  await waitJob(server, jobs[0].id, { until: (j) => j.status === 'running' });
  const t0 = Date.now();
  server.proc.kill('SIGTERM');
  let sawDraining = false;
  // While draining the server still answers: readiness fails, uploads are refused, jobs can be polled.
  for (let i = 0; i < 50; ++i) {
    let ready;
    try {
      ready = await request(`${server.url}/readyz`, { timeoutMs: 2000 });
    } catch {
      break;  // the drain finished and the server is gone
    }
    if (ready.status === 503) {
      assertError(ready, 503, 'not_ready');
      assert.equal((await request(`${server.url}/healthz`)).status, 200);
      assertError(await submit(server, tetraGlb()), 503, 'shutting_down');
      const polled = assertJob(await request(`${server.url}/v1/jobs/${jobs[2].id}`));
      assert.ok(['queued', 'running', 'succeeded'].includes(polled.status));
      sawDraining = true;
      break;
    }
    await sleep(20);
  }
  assert.ok(sawDraining, 'readyz turned 503 during the drain');
  const exit = await server.exited;
  assert.equal(exit.code, 0);
  const took = Date.now() - t0;
  assert.ok(took >= 1000 && took < 10_000, `drain took ${took} ms for 3 x 600 ms on one worker`);
  const finished = server.events('job_finished');
  for (const j of jobs) {
    const f = finished.find((e) => e.job_id === j.id);
    assert.ok(f, `job ${j.id} finished before exit`);
    assert.equal(f.status, 'succeeded');
  }
  assert.deepEqual(server.events('stopped').map((e) => e.drained), [true]);
});

test('SIGTERM past the grace period cancels what is left and still exits 0', async () => {
  const server = await startServer({ args: ['--workers', '1', '--enable-test-hooks', '--drain-grace-s', '0.3'] });
  const running = assertJob(await submit(server, tetraGlb(), slow(30_000)), 202);
  const queued = assertJob(await submit(server, tetraGlb()), 202);
  await waitJob(server, running.id, { until: (j) => j.status === 'running' });
  const t0 = Date.now();
  server.proc.kill('SIGTERM');
  const exit = await server.exited;
  assert.equal(exit.code, 0);
  assert.ok(Date.now() - t0 < 5000);
  const finished = server.events('job_finished');
  for (const j of [running, queued]) {
    const f = finished.find((e) => e.job_id === j.id);
    assert.ok(f, `job ${j.id} got a final state`);
    assert.equal(f.status, 'cancelled');
  }
  assert.deepEqual(server.events('stopped').map((e) => e.drained), [false]);
});
