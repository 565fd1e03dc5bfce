// The page's files as the server serves them (no browser): media types, cache
// headers, ETag revalidation, and that no path outside the embedded table can
// be reached.
import assert from 'node:assert/strict';
import { after, before, test } from 'node:test';
import { assertError, request, startServer } from '../server/helpers.mjs';

let server;
before(async () => {
  server = await startServer();
});
after(async () => {
  assert.equal((await server.stop()).code, 0);
});

async function page() {
  const r = await request(`${server.url}/`);
  assert.equal(r.status, 200);
  return r;
}

// The asset URLs that index.html references (script, style, Draco decoder path).
function assetsOf(html) {
  const urls = [...html.matchAll(/(?:src|href|content)="(\/assets\/[^"]+)"/g)].map((m) => m[1]);
  const draco = urls.find((u) => u.endsWith('/'));
  return {
    script: urls.find((u) => u.endsWith('.js')),
    style: urls.find((u) => u.endsWith('.css')),
    wasm: `${draco}draco_decoder.wasm`,
    wrapper: `${draco}draco_wasm_wrapper.js`,
  };
}

test('GET / is the page: HTML, revalidated, with a content security policy', async () => {
  const r = await page();
  assert.equal(r.headers.get('content-type'), 'text/html; charset=utf-8');
  assert.equal(r.headers.get('cache-control'), 'no-cache');
  assert.equal(r.headers.get('x-content-type-options'), 'nosniff');
  assert.match(r.headers.get('content-security-policy'), /default-src 'self'/);
  assert.match(r.text(), /<title>nonobtuse/);
  const etag = r.headers.get('etag');
  assert.match(etag, /^"[0-9a-f]{32}"$/);
  const again = await request(`${server.url}/`, { headers: { 'If-None-Match': etag } });
  assert.equal(again.status, 304);
  assert.equal(again.buf.length, 0);
});

test('the assets index.html names are served with their media types and cached for good', async () => {
  const assets = assetsOf((await page()).text());
  const expected = {
    script: 'text/javascript; charset=utf-8',
    style: 'text/css; charset=utf-8',
    wasm: 'application/wasm',
    wrapper: 'text/javascript; charset=utf-8',
  };
  for (const [kind, url] of Object.entries(assets)) {
    const r = await request(`${server.url}${url}`);
    assert.equal(r.status, 200, `${kind} ${url}`);
    assert.equal(r.headers.get('content-type'), expected[kind], url);
    assert.equal(r.headers.get('cache-control'), 'public, max-age=31536000, immutable', url);
    assert.ok(r.buf.length > 1000, `${url} has content`);
  }
  const wasm = await request(`${server.url}${assets.wasm}`);
  assert.deepEqual([...wasm.buf.subarray(0, 4)], [0x00, 0x61, 0x73, 0x6d], 'a WebAssembly module');
});

test('no path leaves the embedded files: traversal and unknown names are the API 404', async () => {
  const { script } = assetsOf((await page()).text());
  for (const p of ['/assets/../index.html', '/assets/%2e%2e/%2e%2e/etc/passwd', '/assets/..%2f..%2fCMakeLists.txt',
    '/assets/nope.js', '/index.html', '/web/build.mjs', `${script}/..`, '/assets/', '/assets/draco']) {
    // fetch would normalise the dots away; send the raw path.
    const r = await rawGet(p);
    assert.equal(r.status, 404, p);
    assert.match(r.body, /"code":"not_found"/, p);
  }
});

test('other methods on the page are a 405 with Allow: GET', async () => {
  const r = await request(`${server.url}/`, { method: 'POST', body: 'x' });
  assertError(r, 405, 'method_not_allowed');
  assert.equal(r.headers.get('allow'), 'GET');
});

// A GET with the path exactly as given (no URL normalisation), over a plain socket.
async function rawGet(path) {
  const { connect } = await import('node:net');
  const { hostname, port } = new URL(server.url);
  return new Promise((resolve, reject) => {
    const socket = connect(Number(port), hostname);
    let data = '';
    socket.setTimeout(10_000, () => socket.destroy(new Error(`GET ${path} timed out`)));
    socket.on('connect', () => socket.write(`GET ${path} HTTP/1.1\r\nHost: ${hostname}\r\nConnection: close\r\n\r\n`));
    socket.on('data', (d) => (data += d));
    socket.on('error', reject);
    socket.on('end', () => {
      const [head, ...rest] = data.split('\r\n\r\n');
      resolve({ status: Number(head.split(' ')[1]), body: rest.join('\r\n\r\n') });
    });
  });
}
