// Every endpoint of proto/openapi.yaml and its status codes, against a real
// server on loopback; every JSON body is validated against proto/'s schemas.
import assert from 'node:assert/strict';
import { spawnSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import http from 'node:http';
import os from 'node:os';
import path from 'node:path';
import { after, before, describe, test } from 'node:test';
import {
  assertError, assertJob, mesh, request, root, sleep, startServer, submit, tools, validate, waitJob,
} from './helpers.mjs';
import { dracoBitstream, glbChunks, tetraGlb, tetraGltf } from './meshes.mjs';

const spotDraco = mesh('spot.draco.glb');
let server;
let dir;

// Runs glTF-Validator on buffers; returns the per-file results.
function validateGltf(buffers) {
  const files = buffers.map((b, i) => {
    const f = path.join(dir, `v${i}.${b[0] === 0x7b ? 'gltf' : 'glb'}`);
    writeFileSync(f, b);
    return f;
  });
  const r = spawnSync(process.execPath, [path.join(tools, 'validate_gltf.mjs'), ...files], { encoding: 'utf8', timeout: 120_000 });
  return r.stdout.trim().split('\n').filter(Boolean).map((l) => JSON.parse(l));
}

function embeddedReport(glb) {
  return glbChunks(glb).json.asset.extras.nonobtuse_report;
}

// The copy embedded in the GLB is made before the final write, so core leaves out
// the write and total timings (core/pipeline/remesh_job.cpp); all else must validate.
function embeddedReportErrors(report) {
  return validate('run_report', report).filter((e) => !/^\/timings_ms must have required property '(write|total)'$/.test(e));
}

before(async () => {
  dir = mkdtempSync(path.join(os.tmpdir(), 'nonobtuse-server-'));
  server = await startServer({
    args: ['--workers', '1', '--queue-size', '2', '--enable-test-hooks', '--sync-max-triangles', '1000',
      '--webhook-allow-hosts', '127.0.0.1', '--cors-origins', 'http://app.example', '--webhook-attempts', '2'],
  });
});
after(async () => {
  const r = await server.stop();
  assert.equal(r.code, 0, server.stderr);
  rmSync(dir, { recursive: true, force: true });
});

describe('operations', () => {
  test('GET /healthz and /readyz answer the health document', async () => {
    for (const p of ['/healthz', '/readyz']) {
      const r = await request(server.url + p);
      assert.equal(r.status, 200);
      assert.deepEqual(validate('health', r.json), []);
      assert.ok(r.json.methods.includes('none'));
      assert.equal(r.json.workers, 1);
    }
  });

  test('GET /v1/openapi.yaml is the contract of this tree, schemas are served beside it', async () => {
    const r = await request(`${server.url}/v1/openapi.yaml`);
    assert.equal(r.status, 200);
    assert.match(r.headers.get('content-type'), /yaml/);
    assert.equal(r.text(), readFileSync(path.join(root, 'proto/openapi.yaml'), 'utf8'));
    for (const name of ['job', 'error', 'run_report', 'job_options', 'health']) {
      const s = await request(`${server.url}/v1/schemas/${name}.schema.json`);
      assert.equal(s.status, 200, name);
      assert.deepEqual(s.json, JSON.parse(readFileSync(path.join(root, `proto/schemas/${name}.schema.json`), 'utf8')));
    }
    assertError(await request(`${server.url}/v1/schemas/nope.schema.json`), 404, 'not_found');
  });

  test('unknown endpoints are 404, known ones with another method 405, in the error shape', async () => {
    assertError(await request(`${server.url}/nope`), 404, 'not_found');
    assertError(await request(`${server.url}/v1/jobs`), 405, 'method_not_allowed');
    const put = await request(`${server.url}/v1/jobs`, { method: 'PUT', body: 'x' });
    assertError(put, 405, 'method_not_allowed');
    assert.match(put.headers.get('allow'), /POST/);
    assertError(await request(`${server.url}/v1/remesh`, { method: 'DELETE' }), 405, 'method_not_allowed');
  });

  test('a request id is echoed or made, and named in errors', async () => {
    const r = await request(`${server.url}/v1/jobs/0123`, { headers: { 'x-request-id': 'trace-42' } });
    assertError(r, 404, 'job_not_found');
    assert.equal(r.headers.get('x-request-id'), 'trace-42');
    assert.equal(r.json.error.request_id, 'trace-42');
    const s = await request(`${server.url}/healthz`);
    assert.match(s.headers.get('x-request-id'), /^[0-9a-f]{16}$/);
  });

  test('CORS: allowed origins get the headers and a preflight answer, others do not', async () => {
    const pre = await request(`${server.url}/v1/jobs`, {
      method: 'OPTIONS',
      headers: { origin: 'http://app.example', 'access-control-request-method': 'POST', 'access-control-request-headers': 'content-type' },
    });
    assert.equal(pre.status, 204);
    assert.equal(pre.headers.get('access-control-allow-origin'), 'http://app.example');
    assert.match(pre.headers.get('access-control-allow-methods'), /POST/);
    assert.match(pre.headers.get('access-control-allow-headers'), /Idempotency-Key/i);
    const get = await request(`${server.url}/healthz`, { headers: { origin: 'http://app.example' } });
    assert.equal(get.headers.get('access-control-allow-origin'), 'http://app.example');
    const other = await request(`${server.url}/healthz`, { headers: { origin: 'http://evil.example' } });
    assert.equal(other.headers.get('access-control-allow-origin'), null);
  });
});

describe('jobs', () => {
  test('POST /v1/jobs -> 202, poll to succeeded; report and result match, the GLB validates', async () => {
    const r = await submit(server, spotDraco);
    const job = assertJob(r, 202);
    assert.equal(r.headers.get('location'), `/v1/jobs/${job.id}`);
    assert.match(job.id, /^[0-9a-f]{32}$/);
    assert.ok(['queued', 'running', 'succeeded'].includes(job.status));
    assert.deepEqual(job.input, { format: 'glb', bytes: spotDraco.length, faces: 5856, units: 1 });
    const done = await waitJob(server, job.id);
    assert.equal(done.status, 'succeeded');
    assert.equal(done.progress, 1);
    assert.equal(done.stage, 'done');
    assert.ok(done.finished_at >= done.started_at && done.started_at >= done.created_at);
    assert.ok(done.expires_at > done.finished_at);
    assert.deepEqual(validate('run_report', done.report), []);
    // The default method is local: the input's face count within 10 %, every angle in bound.
    assert.equal(done.report.method, 'local');
    assert.equal(done.report.bound_met, true);
    assert.equal(done.report.output.obtuse_triangles, 0);
    assert.ok(Math.abs(done.report.output.faces - 5856) <= 586, `${done.report.output.faces} faces`);

    const rep = await request(`${server.url}${done.links.report}`);
    assert.equal(rep.status, 200);
    assert.deepEqual(validate('run_report', rep.json), []);
    assert.deepEqual(rep.json, done.report);

    const res = await request(`${server.url}${done.links.result}`);
    assert.equal(res.status, 200);
    assert.equal(res.headers.get('content-type'), 'model/gltf-binary');
    assert.equal(done.output.bytes, res.buf.length);
    const embedded = embeddedReport(res.buf);
    assert.deepEqual(embeddedReportErrors(embedded), []);
    assert.equal(embedded.output.faces, rep.json.output.faces);

    const gltf = await request(`${server.url}${done.links.result}?format=gltf`);
    assert.equal(gltf.status, 200);
    assert.equal(gltf.headers.get('content-type'), 'model/gltf+json');
    assert.equal(gltf.headers.get('x-nonobtuse-transcoded'), 'true');
    const draco = await request(`${server.url}${done.links.result}?draco=true&draco_bits=14`);
    assert.equal(draco.status, 200);
    assert.ok(glbChunks(draco.buf).json.extensionsUsed.includes('KHR_draco_mesh_compression'));
    assertError(await request(`${server.url}${done.links.result}?format=obj`), 400, 'bad_request');
    assertError(await request(`${server.url}${done.links.result}?colour=red`), 400, 'bad_request');

    for (const v of validateGltf([res.buf, gltf.buf, draco.buf])) assert.equal(v.errors, 0, v.messages.join('; '));
  });

  test('a transcoded result keeps the textured asset\'s UVs and normals', async () => {
    const duck = mesh('../assets/Duck.glb');
    // isotropic: the quickest method that writes new vertices, so the values are carried, not copied.
    const done = await waitJob(server, assertJob(await submit(server, duck, { query: 'method=isotropic&measure_distance=false' }), 202).id);
    assert.equal(done.status, 'succeeded');
    const attributesOf = (buf) => glbChunks(buf).json.meshes[0].primitives[0].attributes;
    const stored = await request(`${server.url}${done.links.result}`);
    assert.ok('TEXCOORD_0' in attributesOf(stored.buf) && 'NORMAL' in attributesOf(stored.buf));
    for (const query of ['draco=true&draco_bits=14', 'draco=false&format=glb&draco_bits=12']) {
      const other = await request(`${server.url}${done.links.result}?${query}`);
      assert.equal(other.status, 200, query);
      const attributes = attributesOf(other.buf);
      assert.ok('TEXCOORD_0' in attributes && 'NORMAL' in attributes, `${query}: ${Object.keys(attributes)}`);
    }
    const gltf = await request(`${server.url}${done.links.result}?format=gltf`);
    assert.equal(gltf.headers.get('x-nonobtuse-transcoded'), 'true');
    assert.ok('TEXCOORD_0' in JSON.parse(gltf.buf.toString('utf8')).meshes[0].primitives[0].attributes);
  });

  test('the server report equals the CLI report of the same input, timings aside', async () => {
    const job = assertJob(await submit(server, spotDraco), 202);
    const done = await waitJob(server, job.id);
    const input = path.join(dir, 'spot.draco.glb');
    writeFileSync(input, spotDraco);
    const cli = path.join(root, 'build/bin/nonobtuse');
    const out = path.join(dir, 'cli.glb');
    const rep = path.join(dir, 'cli.json');
    const r = spawnSync(process.env.NONOBTUSE_BIN ?? cli, ['remesh', input, '-o', out, '--report', rep, '-q',
      '--time-budget', String(done.options.time_budget_s)], { encoding: 'utf8' });
    assert.equal(r.status, 0, r.stderr);
    const strip = ({ timings_ms: _t, units: _u, ...rest }) => rest;
    assert.deepEqual(strip(done.report), strip(JSON.parse(readFileSync(rep, 'utf8'))));
    // The file too: the server's GLB is the CLI's plus the embedded report (which has timings,
    // so it is compared apart), with the same geometry byte for byte.
    const res = await request(`${server.url}${done.links.result}`);
    assert.equal(res.status, 200);
    const served = glbChunks(res.buf);
    const written = glbChunks(readFileSync(out));
    assert.ok(served.json.asset.extras.nonobtuse_report);
    delete served.json.asset.extras.nonobtuse_report;
    if (Object.keys(served.json.asset.extras).length === 0) delete served.json.asset.extras;
    assert.deepEqual(served.json, written.json);
    assert.ok(Buffer.compare(served.bin, written.bin) === 0, 'the BIN chunks differ');
  });

  test('method guaranteed: 0 obtuse, also in a Draco re-encoding of the result at fewer bits', async () => {
    const job = assertJob(await submit(server, spotDraco, { query: 'method=guaranteed&measure_distance=false' }), 202);
    const done = await waitJob(server, job.id, { timeoutMs: 60_000 });
    assert.equal(done.status, 'succeeded', JSON.stringify(done.error));
    assert.equal(done.report.method, 'guaranteed');
    assert.equal(done.report.bound_met, true);
    assert.equal(done.report.output.obtuse_triangles, 0);
    // Re-encoded at 12 bits, the server refines the quantisation rather than
    // hand out a file whose angles left the bound.
    const draco = await request(`${server.url}${done.links.result}?draco=true&draco_bits=12`);
    assert.equal(draco.status, 200);
    const file = path.join(dir, 'guaranteed12.glb');
    writeFileSync(file, draco.buf);
    const r = spawnSync(process.env.NONOBTUSE_BIN ?? path.join(root, 'build/bin/nonobtuse'), ['report', file], { encoding: 'utf8' });
    assert.equal(r.status, 0, r.stderr);
    const q = JSON.parse(r.stdout);
    assert.equal(q.obtuse_triangles, 0);
    assert.equal(q.triangles_below_min_angle, 0);
  });

  test('formats: .gltf, raw .drc, octet-stream and untyped bodies are sniffed', async () => {
    const drc = dracoBitstream(spotDraco);
    const cases = [
      [tetraGltf(), 'model/gltf+json', 'gltf'],
      [drc, 'application/x-draco', 'drc'],
      [drc, 'application/octet-stream', 'drc'],
      [tetraGlb(), 'application/octet-stream', 'glb'],
    ];
    for (const [body, type, format] of cases) {
      const job = assertJob(await submit(server, body, { type }), 202);
      assert.equal(job.input.format, format, type);
      assert.equal((await waitJob(server, job.id)).status, 'succeeded', type);
    }
    // No Content-Type at all (a Blob without a type sends none).
    const raw = await fetch(`${server.url}/v1/jobs`, { method: 'POST', body: new Blob([tetraGlb()]) });
    assert.equal(raw.status, 202);
  });

  test('options as query parameters and as a multipart options part', async () => {
    const q = assertJob(await submit(server, tetraGlb(), { query: 'draco=true&draco_bits=12&min_angle_deg=20&measure_distance=false' }), 202);
    // A tiny job may already be done when the 202 is written: its output's
    // size shows once (and only once) it has succeeded.
    const { bytes, ...output } = q.output;
    assert.deepEqual(output, { format: 'glb', draco: true, draco_bits: 12 });
    if (q.status === 'succeeded') assert.ok(bytes > 0, `succeeded with ${bytes} bytes`);
    else assert.equal(bytes, null, `${q.status} with ${bytes} bytes`);
    assert.equal(q.options.min_angle_deg, 20);
    const qd = await waitJob(server, q.id);
    assert.equal(qd.report.error, null);
    assert.equal(qd.report.encoding.position_bits, 12);

    const form = new FormData();
    form.append('mesh', new Blob([spotDraco], { type: 'model/gltf-binary' }), 'spot.glb');
    form.append('options', JSON.stringify({ format: 'gltf', max_angle_deg: 100, method: 'none' }));
    const m = assertJob(await request(`${server.url}/v1/jobs`, { method: 'POST', body: form }), 202);
    assert.equal(m.output.format, 'gltf');
    assert.equal(m.options.max_angle_deg, 100);
    await waitJob(server, m.id);
    const res = await request(`${server.url}/v1/jobs/${m.id}/result`);
    assert.equal(res.headers.get('content-type'), 'model/gltf+json');
    assert.equal(res.headers.get('x-nonobtuse-transcoded'), null);
    assert.equal(validateGltf([res.buf])[0].errors, 0);

    const noMesh = new FormData();
    noMesh.append('options', '{}');
    assertError(await request(`${server.url}/v1/jobs`, { method: 'POST', body: noMesh }), 400, 'bad_request');
    const both = new FormData();
    both.append('mesh', new Blob([tetraGlb()]), 't.glb');
    assertError(await request(`${server.url}/v1/jobs?draco=true`, { method: 'POST', body: both }), 400, 'invalid_options');
    const badJson = new FormData();
    badJson.append('mesh', new Blob([tetraGlb()]), 't.glb');
    badJson.append('options', '{"draco": "yes"}');
    assertError(await request(`${server.url}/v1/jobs`, { method: 'POST', body: badJson }), 400, 'invalid_options');
  });

  test('bad options are 400 invalid_options naming the option', async () => {
    const cases = [
      ['colour=red', /colour/],
      ['min_angle_deg=70', /min_angle_deg: must be in \[0, 60\] degrees/],
      ['method=guaranteed&max_angle_deg=85', /max_angle_deg: must be in \[90, 180\] degrees for method guaranteed/],
      ['method=guaranteed&min_angle_deg=40', /min_angle_deg: must be in \[0, 35\] degrees for method guaranteed/],
      ['min_angle_deg=60&max_angle_deg=60', /min_angle_deg: must be below max_angle_deg/],
      ['min_angle_deg=abc', /min_angle_deg/],
      ['max_angle_deg=NaN', /max_angle_deg/],
      ['method=magic', /unknown method 'magic' \(known: none/],
      ['target_faces=10&target_edge_length=0.1', /not both/],
      ['target_faces=0', /target_faces/],
      ['draco_bits=31', /draco_bits/],
      ['format=obj', /format/],
      ['keep_size=maybe', /keep_size/],
      ['target_faces=-1', /target_faces/],
      ['seed=1', /unknown option 'seed'/],  // no method is randomised: removed from the contract
      ['draco=true&draco=false', /twice/],
    ];
    for (const [query, pattern] of cases) {
      const r = await submit(server, tetraGlb(), { query });
      assertError(r, 400, 'invalid_options');
      assert.match(r.json.error.message, pattern, query);
    }
    assertError(await submit(server, tetraGlb(), { query: 'callback_url=ftp://127.0.0.1/x' }), 400, 'invalid_callback_url');
    assertError(await submit(server, tetraGlb(), { query: `callback_url=${encodeURIComponent('http://127.0.0.1@evil.example/')}` }), 400, 'invalid_callback_url');
    assertError(await submit(server, tetraGlb(), { query: `callback_url=${encodeURIComponent('http://169.254.169.254/latest')}` }), 400, 'webhook_not_allowed');
  });

  test('unknown and malformed job ids are 404 job_not_found', async () => {
    for (const id of ['0'.repeat(32), 'abc', 'A'.repeat(32), `${'0'.repeat(32)}%00`]) {
      for (const p of ['', '/result', '/report']) assertError(await request(`${server.url}/v1/jobs/${id}${p}`), 404, 'job_not_found');
      assertError(await request(`${server.url}/v1/jobs/${id}`, { method: 'DELETE' }), 404, 'job_not_found');
    }
  });

  test('DELETE: a running job stops at its next check, a queued one at once, a finished one is deleted', async () => {
    const running = assertJob(await submit(server, tetraGlb(), { headers: { 'x-nonobtuse-test-delay-ms': '20000' } }), 202);
    const queued = assertJob(await submit(server, tetraGlb()), 202);
    await waitJob(server, running.id, { until: (j) => j.status === 'running' && j.stage === 'test_delay' });
    assert.equal((await request(`${server.url}/v1/jobs/${queued.id}`)).json.status, 'queued');
    // A queued or running job has no result or report yet.
    const notReady = await request(`${server.url}/v1/jobs/${running.id}/result`);
    assertError(notReady, 409, 'not_ready');
    assert.ok(Number(notReady.headers.get('retry-after')) >= 1);
    assertError(await request(`${server.url}/v1/jobs/${queued.id}/report`), 409, 'not_ready');

    const q = assertJob(await request(`${server.url}/v1/jobs/${queued.id}`, { method: 'DELETE' }));
    assert.equal(q.status, 'cancelled');
    assert.equal(q.error.code, 'cancelled');
    const t0 = Date.now();
    const c = assertJob(await request(`${server.url}/v1/jobs/${running.id}`, { method: 'DELETE' }));
    assert.equal(c.status, 'cancelled');
    assert.equal(c.cancel_requested, true);
    assert.ok(Date.now() - t0 < 2000, 'the slow stage noticed the cancellation quickly');
    assertError(await request(`${server.url}/v1/jobs/${running.id}/result`), 409, 'job_cancelled');
    assertError(await request(`${server.url}/v1/jobs/${running.id}/report`), 409, 'job_cancelled');

    const del = await request(`${server.url}/v1/jobs/${running.id}`, { method: 'DELETE' });
    assert.equal(del.status, 204);
    assertError(await request(`${server.url}/v1/jobs/${running.id}`), 404, 'job_not_found');
  });

  test('a job whose worker throws is failed with internal_error and its id; the server goes on', async () => {
    const job = assertJob(await submit(server, tetraGlb(), { headers: { 'x-nonobtuse-test-fail': '1' } }), 202);
    const done = await waitJob(server, job.id);
    assert.equal(done.status, 'failed');
    assert.equal(done.error.code, 'internal_error');
    assert.equal(done.error.job_id, job.id);
    assert.doesNotMatch(done.error.message, /injected/, 'internals stay in the log');
    assert.ok(server.logs.some((l) => l.event === 'job_error' && l.job_id === job.id && /injected/.test(l.what)));
    assertError(await request(`${server.url}/v1/jobs/${job.id}/result`), 409, 'job_failed');
    const ok = assertJob(await submit(server, tetraGlb()), 202);
    assert.equal((await waitJob(server, ok.id)).status, 'succeeded');
  });

  test('a full queue is 503 queue_full with Retry-After; nothing accepted is lost', async () => {
    const slow = { headers: { 'x-nonobtuse-test-delay-ms': '20000' } };
    const running = assertJob(await submit(server, tetraGlb(), slow), 202);
    await waitJob(server, running.id, { until: (j) => j.status === 'running' });
    const waiting = [assertJob(await submit(server, tetraGlb(), slow), 202), assertJob(await submit(server, tetraGlb(), slow), 202)];
    const full = await submit(server, tetraGlb());
    assertError(full, 503, 'queue_full');
    const sync = await request(`${server.url}/v1/remesh`, { method: 'POST', headers: { 'content-type': 'model/gltf-binary' }, body: tetraGlb() });
    assertError(sync, 503, 'queue_full');
    const metrics = (await request(`${server.url}/metrics`)).text();
    assert.match(metrics, /nonobtuse_queue_depth 2\b/);
    assert.match(metrics, /nonobtuse_rejects_total\{reason="queue_full"\} [1-9]/);
    for (const j of [running, ...waiting]) {
      assert.equal(assertJob(await request(`${server.url}/v1/jobs/${j.id}`, { method: 'DELETE' })).status, 'cancelled');
    }
    const after = assertJob(await submit(server, tetraGlb()), 202);
    assert.equal((await waitJob(server, after.id)).status, 'succeeded');
  });

  test('Idempotency-Key: same key and body give the same job; another body is 409', async () => {
    const key = { 'idempotency-key': `k-${Date.now()}` };
    const a = assertJob(await submit(server, tetraGlb(), { headers: key }), 202);
    const b = await submit(server, tetraGlb(), { headers: key });
    assert.equal(assertJob(b, 202).id, a.id);
    assert.equal(b.headers.get('idempotent-replayed'), 'true');
    await waitJob(server, a.id);
    const c = await submit(server, tetraGlb(), { headers: key });
    assert.equal(assertJob(c, 202).id, a.id, 'also once finished');
    const form = new FormData();
    form.append('mesh', new Blob([tetraGlb()], { type: 'model/gltf-binary' }), 'x.glb');
    const m1 = await request(`${server.url}/v1/jobs`, { method: 'POST', headers: { 'idempotency-key': 'multi' }, body: form });
    const form2 = new FormData();
    form2.append('mesh', new Blob([tetraGlb()], { type: 'model/gltf-binary' }), 'x.glb');
    const m2 = await request(`${server.url}/v1/jobs`, { method: 'POST', headers: { 'idempotency-key': 'multi' }, body: form2 });
    assert.equal(assertJob(m2, 202).id, assertJob(m1, 202).id, 'multipart boundaries do not matter');

    const other = await submit(server, tetraGlb(), { headers: key, query: 'draco=true' });
    assertError(other, 409, 'idempotency_conflict');
    assert.equal(other.json.error.job_id, a.id);
    const fresh = assertJob(await submit(server, tetraGlb(), { headers: { 'idempotency-key': `${key['idempotency-key']}-2` } }), 202);
    assert.notEqual(fresh.id, a.id);
    await waitJob(server, fresh.id);
  });

  test('webhook: the final job is POSTed to an allowed callback URL', async () => {
    const received = [];
    let fail = 1;  // the first attempt answers 500: the sender retries
    const hook = http.createServer((req, res) => {
      let body = '';
      req.on('data', (c) => (body += c));
      req.on('end', () => {
        received.push({ headers: req.headers, url: req.url, body: JSON.parse(body) });
        res.statusCode = fail-- > 0 ? 500 : 204;
        res.end();
      });
    });
    await new Promise((r) => hook.listen(0, '127.0.0.1', r));
    try {
      const url = `http://127.0.0.1:${hook.address().port}/done?x=1`;
      const job = assertJob(await submit(server, tetraGlb(), { query: `callback_url=${encodeURIComponent(url)}` }), 202);
      assert.equal(job.callback.state, 'pending');
      const done = await waitJob(server, job.id, { until: (j) => j.callback.state !== 'pending', timeoutMs: 15_000 });
      assert.equal(done.callback.state, 'delivered');
      assert.equal(done.callback.attempts, 2);
      assert.equal(received.length, 2);
      const last = received[1];
      assert.equal(last.url, '/done?x=1');
      assert.equal(last.headers['x-nonobtuse-event'], 'job.finished');
      assert.equal(last.headers['x-nonobtuse-job-id'], job.id);
      assert.deepEqual(validate('job', last.body), []);
      assert.equal(last.body.status, 'succeeded');
    } finally {
      hook.close();
    }
  });
});

describe('sync', () => {
  test('POST /v1/remesh answers the GLB with the report in its extras, or the report as JSON', async () => {
    const r = await request(`${server.url}/v1/remesh`, { method: 'POST', headers: { 'content-type': 'model/gltf-binary' }, body: tetraGlb() });
    assert.equal(r.status, 200);
    assert.equal(r.headers.get('content-type'), 'model/gltf-binary');
    const id = r.headers.get('x-nonobtuse-job-id');
    assert.match(id, /^[0-9a-f]{32}$/);
    assert.deepEqual(embeddedReportErrors(embeddedReport(r.buf)), []);
    assert.equal(validateGltf([r.buf])[0].errors, 0);
    assertError(await request(`${server.url}/v1/jobs/${id}`), 404, 'job_not_found');

    const j = await request(`${server.url}/v1/remesh?draco=true`, {
      method: 'POST', headers: { 'content-type': 'model/gltf-binary', accept: 'application/json' }, body: tetraGlb(),
    });
    assert.equal(j.status, 200);
    assert.deepEqual(validate('run_report', j.json), []);
    assert.equal(j.json.encoding.draco, true);

    const g = await request(`${server.url}/v1/remesh?format=gltf`, { method: 'POST', headers: { 'content-type': 'model/gltf-binary' }, body: tetraGlb() });
    assert.equal(g.headers.get('content-type'), 'model/gltf+json');
  });

  test('POST /v1/remesh: too big for sync is 413, bad input 422, failures name the job', async () => {
    const big = await request(`${server.url}/v1/remesh`, { method: 'POST', headers: { 'content-type': 'model/gltf-binary' }, body: spotDraco });
    assertError(big, 413, 'too_large_for_sync');
    assert.match(big.json.error.message, /POST \/v1\/jobs/);
    const bad = await request(`${server.url}/v1/remesh`, { method: 'POST', headers: { 'content-type': 'model/gltf-binary' }, body: tetraGlb().subarray(0, 60) });
    assert.equal(bad.status, 422);
    assertError(bad, 422);
    const fail = await request(`${server.url}/v1/remesh`, { method: 'POST', headers: { 'content-type': 'model/gltf-binary', 'x-nonobtuse-test-fail': '1' }, body: tetraGlb() });
    assertError(fail, 500, 'internal_error');
    assert.match(fail.json.error.job_id, /^[0-9a-f]{32}$/);
    const hook = await request(`${server.url}/v1/remesh?callback_url=${encodeURIComponent('http://127.0.0.1:9/x')}`, { method: 'POST', headers: { 'content-type': 'model/gltf-binary' }, body: tetraGlb() });
    assertError(hook, 400, 'invalid_options');
  });
});

describe('metrics', () => {
  test('GET /metrics is Prometheus text with the documented families', async () => {
    const r = await request(`${server.url}/metrics`);
    assert.equal(r.status, 200);
    assert.match(r.headers.get('content-type'), /^text\/plain/);
    const text = r.text();
    for (const family of ['nonobtuse_jobs', 'nonobtuse_jobs_finished_total', 'nonobtuse_queue_depth', 'nonobtuse_queue_capacity',
      'nonobtuse_workers', 'nonobtuse_workers_busy', 'nonobtuse_job_duration_seconds', 'nonobtuse_job_queue_wait_seconds',
      'nonobtuse_faces_processed_total', 'nonobtuse_rejects_total', 'nonobtuse_stored_bytes', 'nonobtuse_http_requests_total',
      'nonobtuse_http_request_duration_seconds', 'nonobtuse_webhooks_total', 'nonobtuse_draining']) {
      assert.match(text, new RegExp(`^# TYPE ${family} (counter|gauge|histogram)$`, 'm'), family);
    }
    assert.match(text, /^nonobtuse_jobs\{state="succeeded"\} [1-9]/m);
    assert.match(text, /^nonobtuse_jobs_finished_total\{status="succeeded"\} [1-9]/m);
    assert.match(text, /^nonobtuse_job_duration_seconds_count [1-9]/m);
    assert.match(text, /^nonobtuse_faces_processed_total [1-9]/m);
    // Every sample line is "name{labels} number".
    for (const line of text.split('\n').filter((l) => l && !l.startsWith('#'))) {
      assert.match(line, /^[a-z_]+(\{[^}]*\})? (-?[0-9.e+-]+|\+Inf|NaN)$/, line);
    }
  });

  test('request log: one JSON line per request', () => {
    const lines = server.events('request');
    assert.ok(lines.length > 20);
    for (const l of lines.slice(0, 50)) {
      for (const k of ['ts', 'method', 'path', 'status', 'bytes_in', 'bytes_out', 'remote']) assert.ok(k in l, `${k} in ${JSON.stringify(l)}`);
    }
    assert.ok(lines.some((l) => l.status === 202 && /^[0-9a-f]{32}$/.test(l.job_id)));
  });
});
