// Bad uploads: every one is a 4xx in the error shape, never a 5xx or a crash,
// and the server keeps serving good requests afterwards.
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import net from 'node:net';
import { after, before, test } from 'node:test';
import { assertError, assertJob, mesh, request, startServer, submit, waitJob } from './helpers.mjs';
import { dracoBitstream, glbChunks, makeGlb, tetraGlb, tetraIndices, tetraPositions } from './meshes.mjs';

let server;
const maxUpload = 1_000_000;

before(async () => {
  server = await startServer({ args: ['--workers', '1', '--max-upload-bytes', String(maxUpload), '--max-triangles', '50000', '--read-timeout-s', '1'] });
});
after(async () => {
  assert.equal((await server.stop()).code, 0, server.stderr);
});

async function stillServing() {
  assert.equal((await request(`${server.url}/healthz`)).status, 200);
  const job = assertJob(await submit(server, tetraGlb()), 202);
  assert.equal((await waitJob(server, job.id)).status, 'succeeded');
}

// Rebuilds a GLB from a JSON document and a BIN chunk.
function glbFrom(json, bin) {
  const pad = (b, f) => Buffer.concat([b, Buffer.alloc((4 - (b.length % 4)) % 4, f)]);
  const j = pad(Buffer.from(JSON.stringify(json)), 0x20);
  const bb = pad(bin, 0);
  const header = Buffer.alloc(12);
  header.write('glTF', 0);
  header.writeUInt32LE(2, 4);
  header.writeUInt32LE(28 + j.length + bb.length, 8);
  const ch = (t, d) => { const h = Buffer.alloc(8); h.writeUInt32LE(d.length, 0); h.write(t, 4); return Buffer.concat([h, d]); };
  return Buffer.concat([header, ch('JSON', j), ch('BIN\0', bb)]);
}

test('each bad upload is a 4xx with the error shape and a stable code', async () => {
  const spot = mesh('spot.glb');
  const spotDraco = mesh('spot.draco.glb');
  const drc = dracoBitstream(spotDraco);
  const nanPositions = [...tetraPositions];
  nanPositions[4] = NaN;
  const { json: dracoJson, bin: dracoBin } = glbChunks(spotDraco);
  const garbageDraco = Buffer.from(dracoBin);
  {
    const v = dracoJson.bufferViews[dracoJson.meshes[0].primitives[0].extensions.KHR_draco_mesh_compression.bufferView];
    for (let i = 16; i < v.byteLength; i += 7) garbageDraco[(v.byteOffset ?? 0) + i] ^= 0x5a;
  }
  const hugeHeader = Buffer.from(tetraGlb());
  hugeHeader.writeUInt32LE(0xfffffff0, 8);
  const hugeChunk = Buffer.from(tetraGlb());
  hugeChunk.writeUInt32LE(0x7ffffff0, 12);

  const cases = [
    // [name, body, content type, status or [statuses], code (optional)]
    ['empty body', Buffer.alloc(0), 'model/gltf-binary', 400, 'bad_request'],
    ['wrong media type', Buffer.from('hello'), 'text/plain', 415, 'unsupported_media_type'],
    ['form-encoded body', Buffer.from('a=1'.repeat(5000)), 'application/x-www-form-urlencoded', 415, 'unsupported_media_type'],
    ['a PNG', Buffer.concat([Buffer.from([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]), Buffer.alloc(64)]), 'application/octet-stream', 415, 'unknown_format'],
    ['an OBJ (not an upload format)', Buffer.from('v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n'), 'application/octet-stream', 415, 'unknown_format'],
    ['random bytes', Buffer.from(Array.from({ length: 500 }, (_, i) => (i * 7919) % 251)), 'application/octet-stream', 415, 'unknown_format'],
    ['truncated GLB (half)', spot.subarray(0, spot.length >> 1), 'model/gltf-binary', 422, 'truncated'],
    ['truncated GLB (header only)', spot.subarray(0, 12), 'model/gltf-binary', 422],
    ['truncated Draco GLB', spotDraco.subarray(0, spotDraco.length - 2000), 'model/gltf-binary', 422],
    ['truncated raw Draco', drc.subarray(0, drc.length >> 1), 'application/x-draco', 422],
    ['Draco garbage (raw)', Buffer.concat([Buffer.from('DRACO'), Buffer.from(Array.from({ length: 400 }, (_, i) => (i * 31 + 7) & 255))]), 'application/x-draco', 422, 'draco_decode_failed'],
    ['Draco garbage in a GLB', glbFrom(dracoJson, garbageDraco), 'model/gltf-binary', 422],
    ['GLB declaring 4 GiB', hugeHeader, 'model/gltf-binary', [413, 422]],
    ['GLB chunk declaring 2 GiB', hugeChunk, 'model/gltf-binary', [413, 422]],
    ['buffer declaring 1 TiB', tetraGlb((d) => { d.buffers[0].byteLength = 2 ** 40; }), 'model/gltf-binary', [413, 422]],
    ['accessor declaring 10^9 indices', tetraGlb((d) => { d.accessors[1].count = 1e9; }), 'model/gltf-binary', [413, 422]],
    ['indices out of range', makeGlb({ positions: tetraPositions, indices: [0, 1, 9, 0, 3, 1] }), 'model/gltf-binary', 422, 'out_of_range'],
    ['not triangles (LINES)', makeGlb({ positions: tetraPositions, indices: tetraIndices, mode: 1 }), 'model/gltf-binary', 422],
    ['NaN position', makeGlb({ positions: nanPositions, indices: tetraIndices }), 'model/gltf-binary', 422, 'non_finite'],
    ['no triangles at all', makeGlb({ positions: tetraPositions, indices: [] }), 'model/gltf-binary', 422],
    ['glTF JSON that is not glTF', Buffer.from('{"hello": 1}'), 'model/gltf+json', 422],
    ['glTF JSON with a number overflowing a double (fuzzer find)', readFileSync(new URL('./fuzz_crashers/gltf-number-overflow', import.meta.url)), 'model/gltf+json', 422, 'malformed'],
    ['glTF JSON syntax error', Buffer.from('{"asset": {"version": "2.0"'), 'model/gltf+json', 422, 'malformed'],
    ['glTF naming a local file', Buffer.from(JSON.stringify({ asset: { version: '2.0' }, buffers: [{ byteLength: 48, uri: '/etc/passwd' }] })), 'model/gltf+json', 422],
    ['glTF naming a relative file', Buffer.from(JSON.stringify({ asset: { version: '2.0' }, buffers: [{ byteLength: 48, uri: '../../../../etc/hostname' }] })), 'model/gltf+json', 422],
    ['over the triangle limit (bunny, 69451 > 50000)', mesh('stanford-bunny.draco.glb'), 'model/gltf-binary', 413, 'too_large'],
    ['over the upload limit', Buffer.concat([spot, Buffer.alloc(maxUpload)]), 'model/gltf-binary', 413, 'payload_too_large'],
  ];
  for (const [name, body, type, status, code] of cases) {
    const r = await submit(server, body, { type });
    const statuses = Array.isArray(status) ? status : [status];
    assert.ok(statuses.includes(r.status), `${name}: got ${r.status} ${r.text().slice(0, 200)}`);
    assertError(r, r.status, code);
    assert.ok(r.json.error.message.length > 5, name);
  }
  const metrics = (await request(`${server.url}/metrics`)).text();
  assert.doesNotMatch(metrics, /nonobtuse_http_requests_total\{code="5\d\d"/);
  await stillServing();
});

test('a thousand mutated GLBs never get a 5xx', async () => {
  const base = tetraGlb();
  let seed = 12345;
  const rand = () => ((seed = (seed * 1103515245 + 12345) & 0x7fffffff) / 0x7fffffff);
  const counts = {};
  const t0 = Date.now();
  for (let i = 0; i < 1000 && Date.now() - t0 < 20_000; ++i) {
    const b = Buffer.from(base);
    const flips = 1 + Math.floor(rand() * 4);
    for (let k = 0; k < flips; ++k) b[Math.floor(rand() * b.length)] = Math.floor(rand() * 256);
    const cut = rand() < 0.2 ? Math.floor(rand() * b.length) : b.length;
    // method=none: this is about the decoders; how long the remeshers may take on
    // hostile geometry is bounded by the per-job time limit, tested in lifecycle.
    const r = await submit(server, b.subarray(0, cut), { type: 'application/octet-stream', query: 'method=none' });
    counts[r.status] = (counts[r.status] ?? 0) + 1;
    assert.ok(r.status === 202 || (r.status >= 400 && r.status < 500), `mutation ${i}: ${r.status} ${r.text().slice(0, 200)}`);
    if (r.status === 202) {
      const job = await waitJob(server, r.json.id);
      assert.ok(['succeeded', 'failed'].includes(job.status));
      if (job.status === 'failed') assert.notEqual(job.error.code, 'internal_error', JSON.stringify(job.error));
    } else {
      assertError(r, r.status);
    }
  }
  console.log(`mutated uploads by status: ${JSON.stringify(counts)}`);
  await stillServing();
});

// Raw HTTP over a socket, for what fetch will not send.
function raw(text, { waitMs = 3000 } = {}) {
  const { port, hostname } = new URL(server.url);
  return new Promise((resolve) => {
    const sock = net.connect(Number(port), hostname);
    let data = '';
    const timer = setTimeout(() => { sock.destroy(); resolve(data); }, waitMs);
    sock.on('data', (c) => {
      data += c;
      // Done once a whole answer is in: headers and Content-Length bytes of body.
      const end = data.indexOf('\r\n\r\n');
      const len = /content-length: *(\d+)/i.exec(data);
      if (end >= 0 && len && data.length >= end + 4 + Number(len[1])) {
        clearTimeout(timer);
        sock.destroy();
        resolve(data);
      }
    });
    sock.on('error', () => {});
    sock.on('close', () => { clearTimeout(timer); resolve(data); });
    sock.write(typeof text === 'string' ? Buffer.from(text, 'latin1') : text);
  });
}

test('lying Content-Length, garbage request lines and stalled clients do not hurt the server', async () => {
  const huge = await raw(`POST /v1/jobs HTTP/1.1\r\nHost: x\r\nContent-Type: model/gltf-binary\r\nContent-Length: 1000000000000\r\n\r\nglTF`);
  assert.match(huge, /^HTTP\/1\.1 413/);
  assert.match(huge, /"code":"payload_too_large"/);
  const short = await raw(`POST /v1/jobs HTTP/1.1\r\nHost: x\r\nContent-Type: model/gltf-binary\r\nContent-Length: 5000\r\n\r\nglTF`, { waitMs: 4000 });
  assert.match(short, /^HTTP\/1\.1 400/, 'a body that stops short is a 400 after the read timeout');
  const garbage = await raw('\x16\x03\x01\x02\x00\x01\x00\x01\xfc\x03\x03 not http\r\n\r\n');
  assert.match(garbage, /^HTTP\/1\.1 400/);
  assert.match(garbage, /"code":"bad_request"/);
  const badChunked = await raw(`POST /v1/jobs HTTP/1.1\r\nHost: x\r\nContent-Type: model/gltf-binary\r\nTransfer-Encoding: chunked\r\n\r\nzz\r\nabc\r\n0\r\n\r\n`);
  assert.match(badChunked, /^HTTP\/1\.1 400/);
  // A client that opens connections and sends half a request line.
  const { port, hostname } = new URL(server.url);
  const stalled = Array.from({ length: 8 }, () => { const s = net.connect(Number(port), hostname); s.on('error', () => {}); s.write('GET /heal'); return s; });
  await stillServing();
  for (const s of stalled) s.destroy();
  // A chunked upload of a valid mesh is accepted like a plain one.
  const glb = tetraGlb();
  const chunked = await raw(`POST /v1/jobs HTTP/1.1\r\nHost: x\r\nContent-Type: model/gltf-binary\r\nTransfer-Encoding: chunked\r\nConnection: close\r\n\r\n${glb.length.toString(16)}\r\n${glb.toString('latin1')}\r\n0\r\n\r\n`);
  assert.match(chunked, /^HTTP\/1\.1 202/);
});
