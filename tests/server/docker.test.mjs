// What can be checked of the Docker set-up without a Docker engine: the compose
// file parses and names the image, ports and known settings; the Dockerfile's
// package lists match packages.txt; the runtime list covers every shared
// library the built binary links; the image's health check command works; the
// scaled profile (Redis, replicas, nginx) is wired together.
import assert from 'node:assert/strict';
import { spawnSync } from 'node:child_process';
import { readFileSync, existsSync } from 'node:fs';
import path from 'node:path';
import { test } from 'node:test';
import YAML from '../tools/node_modules/yaml/dist/index.js';
import { root, serverBin, startServer } from './helpers.mjs';

const compose = YAML.parse(readFileSync(path.join(root, 'docker/docker-compose.yml'), 'utf8'));
const dockerfile = readFileSync(path.join(root, 'Dockerfile'), 'utf8');

// packages.txt: "PKG [cmd:NAME|runtime]" per line.
const packages = readFileSync(path.join(root, 'packages.txt'), 'utf8').split('\n')
  .map((l) => l.replace(/#.*/, '').trim()).filter(Boolean).map((l) => l.split(/\s+/));
const runtimeList = packages.filter(([, tag]) => tag === 'runtime').map(([p]) => p);
// Needed to test, fuzz or benchmark on a developer machine, not to build the server image
// (a new packages.txt line must be added here or to the Dockerfile: this test says which).
// nodejs and npm are not: the build bundles the web page with them.
const devOnly = new Set(['clang-format', 'clang', 'libclang-rt-14-dev', 'libgtest-dev', 'libgmock-dev',
  'libbenchmark-dev', 'libcgal-dev', 'chromium', 'chromium-driver',
  // The Redis tests start their own redis-server; the image only needs the client library.
  'redis-server']);
const buildList = packages.filter(([p, tag]) => tag !== 'runtime' && !devOnly.has(p)).map(([p]) => p);

// The Dockerfile's stages, each with its base image and apt-get install packages.
function stages() {
  const out = [];
  const joined = dockerfile.replace(/\\\n/g, ' ');
  for (const line of joined.split('\n')) {
    const from = /^FROM\s+(\S+)(?:\s+AS\s+(\S+))?/i.exec(line);
    if (from) out.push({ image: from[1], name: from[2], packages: [], lines: [] });
    else if (out.length) out.at(-1).lines.push(line);
    const install = /apt-get install ([^&]*)/.exec(line);
    if (install && out.length) out.at(-1).packages.push(...install[1].split(/\s+/).filter((w) => w && !w.startsWith('-')));
  }
  return out;
}

function knownVariables() {
  const help = spawnSync(serverBin, ['--help'], { encoding: 'utf8' });
  assert.equal(help.status, 0);
  return new Set([...help.stdout.matchAll(/env (NONOBTUSE_[A-Z0-9_]+)/g)].map((m) => m[1]));
}

test('docker-compose.yml names the image, the port and only known settings', () => {
  const service = compose.services.nonobtuse;
  assert.ok(service, 'a service named nonobtuse');
  assert.match(service.image, /^nonobtuse-server:\d+\.\d+\.\d+$/);
  const version = readFileSync(path.join(root, 'CMakeLists.txt'), 'utf8').match(/project\(nonobtuse VERSION (\S+)/)[1];
  assert.equal(service.image, `nonobtuse-server:${version}`);
  assert.ok(existsSync(path.resolve(root, 'docker', service.build.context, service.build.dockerfile)));
  const env = service.environment;
  assert.deepEqual(service.ports, [`${env.NONOBTUSE_PORT}:${env.NONOBTUSE_PORT}`]);
  assert.equal(env.NONOBTUSE_HOST, '0.0.0.0', 'reachable from outside the container');
  assert.match(dockerfile, new RegExp(`^EXPOSE ${env.NONOBTUSE_PORT}$`, 'm'));
  const known = knownVariables();
  for (const name of Object.keys(env)) assert.ok(known.has(name), `${name} is a setting of nonobtuse-server`);
  for (const limit of ['NONOBTUSE_MAX_UPLOAD_BYTES', 'NONOBTUSE_MAX_TRIANGLES', 'NONOBTUSE_JOB_TIME_LIMIT_S', 'NONOBTUSE_RESULT_TTL_S', 'NONOBTUSE_MAX_STORED_BYTES', 'NONOBTUSE_QUEUE_SIZE']) {
    assert.ok(limit in env, `${limit} is set in the compose file`);
  }
  assert.equal(service.volumes, undefined, 'volume-free');
  const grace = Number(env.NONOBTUSE_DRAIN_GRACE_S);
  assert.ok(parseInt(service.stop_grace_period, 10) > grace, 'docker waits longer than the drain');
});

test('the compose environment is accepted by the server as it is', async () => {
  const env = { ...compose.services.nonobtuse.environment, NONOBTUSE_HOST: '127.0.0.1', NONOBTUSE_PORT: '0' };
  const server = await startServer({ env, args: [] });
  try {
    const ready = await fetch(`${server.url}/readyz`).then((r) => r.json());
    assert.equal(ready.limits.max_upload_bytes, Number(env.NONOBTUSE_MAX_UPLOAD_BYTES));
    assert.equal(ready.queue.capacity, Number(env.NONOBTUSE_QUEUE_SIZE));
    // The image's HEALTHCHECK command, run against this server.
    const port = new URL(server.url).port;
    const probe = spawnSync(serverBin, ['--healthcheck'], { env: { ...process.env, NONOBTUSE_HOST: '127.0.0.1', NONOBTUSE_PORT: port }, encoding: 'utf8', timeout: 10_000 });
    assert.equal(probe.status, 0, probe.stderr);
  } finally {
    assert.equal((await server.stop()).code, 0);
  }
  const down = spawnSync(serverBin, ['--healthcheck', '--port', '1'], { encoding: 'utf8', timeout: 10_000 });
  assert.equal(down.status, 1, 'the probe fails when nothing answers');
});

test('the scaled profile: Redis with AOF, 3 replicas sharing it, nginx in front of them', async () => {
  const { redis, lb } = compose.services;
  const replica = compose.services['nonobtuse-replica'];
  for (const s of [redis, replica, lb]) assert.deepEqual(s.profiles, ['scaled']);
  assert.equal(compose.services.nonobtuse.profiles, undefined, 'the single service stays the default');
  assert.equal(replica.image, compose.services.nonobtuse.image);
  assert.equal(replica.deploy.replicas, 3);
  assert.equal(replica.ports, undefined, 'reached through the load balancer only');
  const env = replica.environment;
  const known = knownVariables();
  for (const name of Object.keys(env)) assert.ok(known.has(name), `${name} is a setting of nonobtuse-server`);
  assert.match(env.NONOBTUSE_QUEUE, /^redis:\/\/redis:6379(\/\d+)?$/);
  assert.ok(parseInt(replica.stop_grace_period, 10) > Number(env.NONOBTUSE_DRAIN_GRACE_S));
  assert.ok(redis.command.includes('--appendonly') && redis.command[redis.command.indexOf('--appendonly') + 1] === 'yes');
  const nginx = readFileSync(path.join(root, 'docker/nginx.conf'), 'utf8');
  assert.match(nginx, new RegExp(`server nonobtuse-replica:${env.NONOBTUSE_PORT}`));
  const [published] = lb.ports;
  assert.match(nginx, new RegExp(`listen ${published.split(':')[1]};`));
  for (const f of [redis.build.dockerfile, lb.build.dockerfile]) {
    const text = readFileSync(path.resolve(root, 'docker', redis.build.context, f), 'utf8');
    assert.match(text, /^FROM debian:bookworm-slim$/m, `${f}: Debian, like every dependency`);
  }
  // The replica's settings are accepted as they are; with Redis unreachable it is alive, not ready.
  const server = await startServer({ env: { ...env, NONOBTUSE_HOST: '127.0.0.1', NONOBTUSE_PORT: '0', NONOBTUSE_QUEUE: 'redis://127.0.0.1:1' } });
  try {
    assert.equal((await fetch(`${server.url}/healthz`)).status, 200);
    assert.equal((await fetch(`${server.url}/readyz`)).status, 503);
  } finally {
    assert.equal((await server.stop()).code, 0);
  }
});

test('Dockerfile: bookworm builder with packages.txt, slim runtime with its runtime list, non-root, health check', () => {
  const [build, runtime, ...rest] = stages();
  assert.equal(rest.length, 0, 'two stages');
  assert.equal(build.image, 'debian:bookworm');
  assert.equal(runtime.image, 'debian:bookworm-slim');
  assert.deepEqual([...build.packages].sort(), [...buildList].sort(), 'builder packages = packages.txt minus the dev-only tools');
  assert.deepEqual([...runtime.packages].sort(), [...runtimeList].sort(), 'runtime packages = the "runtime" lines of packages.txt');
  assert.ok(runtime.packages.every((p) => !p.endsWith('-dev')), 'no -dev package at runtime');
  const runtimeText = runtime.lines.join('\n');
  const user = /^USER\s+(\S+)/m.exec(runtimeText);
  assert.ok(user && !/^(root|0)(:|$)/.test(user[1]), 'runs as a non-root user');
  assert.match(runtimeText, /^HEALTHCHECK .*CMD \["nonobtuse-server", "--healthcheck"\]/m);
  assert.match(runtimeText, /^ENTRYPOINT \["nonobtuse-server"\]/m);
  assert.match(runtimeText, /COPY --from=build \S*nonobtuse-server/);
  assert.ok(existsSync(path.join(root, '.dockerignore')));
  assert.match(readFileSync(path.join(root, '.dockerignore'), 'utf8'), /^build$/m);
});

test('the runtime packages hold every shared library the built server links', (t) => {
  const ldd = spawnSync('ldd', [serverBin], { encoding: 'utf8' });
  const dpkg = spawnSync('dpkg', ['--version']);
  if (ldd.status !== 0 || dpkg.status !== 0) {
    t.skip('needs ldd and dpkg');
    return;
  }
  if (/libasan|libtsan/.test(ldd.stdout)) {
    t.skip('a sanitizer build links its runtime; the image is built without');
    return;
  }
  // In debian:bookworm-slim already: the C library and the compiler runtime.
  const base = new Set(['libc6', 'libgcc-s1']);
  const missing = [];
  for (const lib of ldd.stdout.matchAll(/=>\s+(\/\S+)/g)) {
    const file = lib[1];
    // Debian's merged /usr: dpkg may know the file under /usr/lib or /lib.
    const candidates = [file, file.replace(/^\/lib\//, '/usr/lib/'), file.replace(/^\/usr\/lib\//, '/lib/')];
    let owner;
    for (const c of candidates) {
      for (const f of [c, spawnSync('readlink', ['-f', c], { encoding: 'utf8' }).stdout.trim()]) {
        const r = spawnSync('dpkg', ['-S', f], { encoding: 'utf8' });
        if (r.status === 0) { owner = r.stdout.split(':')[0]; break; }
      }
      if (owner) break;
    }
    assert.ok(owner, `no Debian package owns ${file}`);
    if (!base.has(owner) && !runtimeList.includes(owner)) missing.push(`${owner} (${file})`);
  }
  assert.deepEqual(missing, [], 'runtime libraries missing from the Dockerfile / packages.txt runtime list');
});
