// Shared helpers of the HTTP service tests: start nonobtuse-server on a free
// loopback port, talk to it with fetch, validate bodies against proto/'s schemas.
import assert from 'node:assert/strict';
import { spawn } from 'node:child_process';
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { makeValidator } from '../tools/validate_json.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
export const root = path.resolve(here, '../..');
export const serverBin = process.env.NONOBTUSE_SERVER_BIN ?? path.join(root, 'build/bin/nonobtuse-server');
export const meshes = process.env.NONOBTUSE_SHARED_MESHES ?? path.resolve(root, '../shared/meshes');
export const tools = path.join(root, 'tests/tools');

export const validate = makeValidator();

export function mesh(name) {
  return readFileSync(path.join(meshes, name));
}

// Starts the server with --port 0 (the kernel picks a free port, which the
// "listening" log line reports). Resolves to {url, proc, logs, events(), exited, stop()}.
export async function startServer({ args = [], env = {}, timeoutMs = 10_000 } = {}) {
  const proc = spawn(serverBin, ['--host', '127.0.0.1', '--port', '0', ...args], {
    env: { ...process.env, ...env },
    stdio: ['ignore', 'pipe', 'pipe'],
  });
  const logs = [];
  let stderr = '';
  let buffered = '';
  const exited = new Promise((resolve) => proc.on('exit', (code, signal) => resolve({ code, signal })));
  const url = await new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error(`server did not start in ${timeoutMs} ms: ${stderr}`)), timeoutMs);
    proc.stdout.on('data', (chunk) => {
      buffered += chunk;
      let nl;
      while ((nl = buffered.indexOf('\n')) >= 0) {
        const line = buffered.slice(0, nl);
        buffered = buffered.slice(nl + 1);
        let entry;
        try {
          entry = JSON.parse(line);
        } catch {
          entry = { unparsed: line };
        }
        logs.push(entry);
        if (entry.event === 'listening') {
          clearTimeout(timer);
          resolve(entry.url);
        }
      }
    });
    proc.stderr.on('data', (chunk) => (stderr += chunk));
    exited.then(({ code }) => {
      clearTimeout(timer);
      reject(new Error(`server exited with ${code} before listening: ${stderr}`));
    });
  });
  const server = {
    url,
    proc,
    logs,
    get stderr() {
      return stderr;
    },
    exited,
    events: (name) => logs.filter((l) => l.event === name),
    async stop() {
      if (proc.exitCode === null && proc.signalCode === null) proc.kill('SIGTERM');
      const timeout = setTimeout(() => proc.kill('SIGKILL'), 20_000);
      const r = await exited;
      clearTimeout(timeout);
      return r;
    },
  };
  return server;
}

// fetch with a bounded time; returns {status, headers, body (parsed JSON or Buffer), text}.
export async function request(url, { method = 'GET', headers = {}, body, timeoutMs = 60_000 } = {}) {
  const res = await fetch(url, { method, headers, body, signal: AbortSignal.timeout(timeoutMs) });
  const buf = Buffer.from(await res.arrayBuffer());
  const type = res.headers.get('content-type') ?? '';
  let json;
  if (type.startsWith('application/json') || type.startsWith('application/schema+json')) json = JSON.parse(buf.toString('utf8'));
  return { status: res.status, headers: res.headers, json, buf, text: () => buf.toString('utf8') };
}

// Asserts an error answer: the status, the error shape of proto/schemas/error.schema.json, the code.
export function assertError(r, status, code) {
  assert.equal(r.status, status, `expected ${status} ${code ?? ''}, got ${r.status}: ${r.buf.toString('utf8').slice(0, 300)}`);
  assert.ok(r.json, `error body is JSON (content-type ${r.headers.get('content-type')})`);
  assert.deepEqual(validate('error', r.json), [], JSON.stringify(r.json));
  if (code) assert.equal(r.json.error.code, code, r.json.error.message);
  if (status === 503 || status === 429) {
    const retry = Number(r.headers.get('retry-after'));
    assert.ok(Number.isInteger(retry) && retry >= 1, `Retry-After on ${status}: ${r.headers.get('retry-after')}`);
    assert.equal(r.json.error.retry_after_s, retry);
  }
}

export function assertJob(r, status = 200) {
  assert.equal(r.status, status, r.buf.toString('utf8').slice(0, 300));
  assert.deepEqual(validate('job', r.json), [], JSON.stringify(r.json).slice(0, 500));
  return r.json;
}

export async function submit(server, bytes, { query = '', headers = {}, type = 'model/gltf-binary' } = {}) {
  return request(`${server.url}/v1/jobs${query ? `?${query}` : ''}`, {
    method: 'POST',
    headers: { 'content-type': type, ...headers },
    body: bytes,
  });
}

// Polls a job until it is finished (or `timeoutMs` passes); returns the last Job document.
export async function waitJob(server, id, { timeoutMs = 30_000, headers = {}, until } = {}) {
  const done = until ?? ((j) => ['succeeded', 'failed', 'cancelled'].includes(j.status));
  const end = Date.now() + timeoutMs;
  for (let i = 0; i < 10_000 && Date.now() < end; ++i) {
    const r = await request(`${server.url}/v1/jobs/${id}`, { headers });
    const job = assertJob(r);
    if (done(job)) return job;
    await sleep(20);
  }
  throw new Error(`job ${id} not done within ${timeoutMs} ms`);
}

export function sleep(ms) {
  return new Promise((resolve) => setTimeout(resolve, ms));
}

export function percentile(sorted, p) {
  if (sorted.length === 0) return NaN;
  return sorted[Math.min(sorted.length - 1, Math.floor((p / 100) * sorted.length))];
}
