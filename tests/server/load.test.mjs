// Bounded load: 8 clients x 25 uploads of a real shared mesh through a small
// queue (some uploads meet 503 queue_full and retry after Retry-After), then
// 64 clients for 20 s of synchronous requests on a tiny mesh.
import assert from 'node:assert/strict';
import { spawnSync } from 'node:child_process';
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { test } from 'node:test';
import { assertError, assertJob, mesh, percentile, request, sleep, startServer, submit, tools, validate, waitJob } from './helpers.mjs';
import { tetraGlb } from './meshes.mjs';

test('8 clients x 25 uploads of spot.draco.glb: every accepted job succeeds and validates', async (t) => {
  const server = await startServer({ args: ['--workers', '2', '--queue-size', '3', '--log-requests', 'false'] });
  const dir = mkdtempSync(path.join(os.tmpdir(), 'nonobtuse-load-'));
  t.after(() => rmSync(dir, { recursive: true, force: true }));
  const spot = mesh('spot.draco.glb');
  const counts = { accepted: 0, queue_full: 0, other: 0 };
  const files = [];
  const jobIds = new Set();
  const t0 = Date.now();
  async function client(c) {
    for (let i = 0; i < 25; ++i) {
      let accepted;
      for (let attempt = 0; attempt < 50 && !accepted; ++attempt) {
        // method=none: this measures the service (queue, workers, storage), and must
        // stay bounded under the sanitizers too; the default method is tested in api.
        const r = await submit(server, spot, { query: 'method=none' });
        if (r.status === 202) {
          accepted = assertJob(r, 202);
          counts.accepted++;
        } else if (r.status === 503) {
          assertError(r, 503, 'queue_full');
          counts.queue_full++;
          await sleep(Math.min(Number(r.headers.get('retry-after')), 2) * 1000 * (0.25 + Math.random() * 0.25));
        } else {
          counts.other++;
          assert.fail(`client ${c} upload ${i}: ${r.status} ${r.text().slice(0, 200)}`);
        }
      }
      assert.ok(accepted, `client ${c} upload ${i} was never accepted`);
      assert.ok(!jobIds.has(accepted.id), 'ids are unique');
      jobIds.add(accepted.id);
      const done = await waitJob(server, accepted.id, { timeoutMs: 60_000 });
      assert.equal(done.status, 'succeeded', JSON.stringify(done.error));
      assert.equal(done.report.output.faces, 5856);
      const res = await request(`${server.url}/v1/jobs/${accepted.id}/result`);
      assert.equal(res.status, 200);
      const f = path.join(dir, `${c}-${i}.glb`);
      writeFileSync(f, res.buf);
      files.push(f);
    }
  }
  await Promise.all(Array.from({ length: 8 }, (_, c) => client(c)));
  const seconds = (Date.now() - t0) / 1000;
  console.log(`load 8x25: ${counts.accepted} accepted, ${counts.queue_full} answered 503 queue_full (then retried), ${counts.other} other, ${seconds.toFixed(1)} s`);
  assert.equal(counts.accepted, 200);
  assert.equal(files.length, 200);
  const metrics = (await request(`${server.url}/metrics`)).text();
  assert.match(metrics, /^nonobtuse_jobs_finished_total\{status="succeeded"\} 200$/m);
  assert.doesNotMatch(metrics, /nonobtuse_http_requests_total\{code="5(?!03)\d\d"/);
  assert.equal((await server.stop()).code, 0);

  const v = spawnSync(process.execPath, [path.join(tools, 'validate_gltf.mjs'), ...files], { encoding: 'utf8', timeout: 120_000 });
  const results = v.stdout.trim().split('\n').filter(Boolean).map((l) => JSON.parse(l));
  assert.equal(results.length, 200);
  for (const r of results) assert.equal(r.errors, 0, `${r.file}: ${r.messages.join('; ')}`);
});

test('64 clients for 20 s on a tiny mesh (POST /v1/remesh): p50/p99 latency', async () => {
  const server = await startServer({ args: ['--workers', '2', '--queue-size', '64', '--http-threads', '96', '--log-requests', 'false'] });
  const body = tetraGlb();
  const latencies = [];
  const statuses = {};
  const end = Date.now() + 20_000;
  async function client() {
    for (let i = 0; i < 100_000 && Date.now() < end; ++i) {
      const t0 = performance.now();
      const r = await request(`${server.url}/v1/remesh`, { method: 'POST', headers: { 'content-type': 'model/gltf-binary', accept: 'application/json' }, body });
      const ms = performance.now() - t0;
      statuses[r.status] = (statuses[r.status] ?? 0) + 1;
      if (r.status === 200) {
        latencies.push(ms);
        if (i === 0) assert.deepEqual(validate('run_report', r.json), []);
      } else {
        assertError(r, 503, 'queue_full');
        await sleep(50);
      }
    }
  }
  await Promise.all(Array.from({ length: 64 }, client));
  latencies.sort((a, b) => a - b);
  const p50 = percentile(latencies, 50);
  const p99 = percentile(latencies, 99);
  console.log(`load 64 clients x 20 s: ${latencies.length} requests ok (${(latencies.length / 20).toFixed(0)}/s), statuses ${JSON.stringify(statuses)}, p50 ${p50.toFixed(1)} ms, p99 ${p99.toFixed(1)} ms, max ${latencies.at(-1).toFixed(1)} ms`);
  assert.ok(latencies.length > 100);
  for (const s of Object.keys(statuses)) assert.ok(s === '200' || s === '503', `status ${s}`);
  assert.equal((await request(`${server.url}/healthz`)).status, 200);
  assert.equal((await server.stop()).code, 0);
});
