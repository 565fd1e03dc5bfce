// Shared helpers of the CLI end-to-end tests: run the binary, paths, validators.
import { spawnSync } from 'node:child_process';
import { mkdtempSync, rmSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
export const bin = process.env.NONOBTUSE_BIN ?? path.resolve(here, '../../build/bin/nonobtuse');
export const meshes = process.env.NONOBTUSE_SHARED_MESHES ?? path.resolve(here, '../../../shared/meshes');
export const models = ['stanford-bunny', 'spot', 'fandisk', 'rocker-arm', 'homer', 'cheburashka'];
export const tools = path.resolve(here, '../tools');

export function run(...args) {
  const r = spawnSync(bin, args, { encoding: 'utf8', maxBuffer: 64 << 20, timeout: 120_000 });
  if (r.error) throw r.error;
  return { code: r.status, stdout: r.stdout, stderr: r.stderr };
}

export function mesh(name) {
  return path.join(meshes, name);
}

export function tempDir(t) {
  const dir = mkdtempSync(path.join(os.tmpdir(), 'nonobtuse-cli-'));
  t.after(() => rmSync(dir, { recursive: true, force: true }));
  return dir;
}

// glTF-Validator on several files in one node process; returns {file: errors}.
export function validateGltf(files) {
  const r = spawnSync(process.execPath, [path.join(tools, 'validate_gltf.mjs'), ...files], {
    encoding: 'utf8',
    timeout: 120_000,
  });
  const out = {};
  for (const line of r.stdout.trim().split('\n').filter(Boolean)) {
    const j = JSON.parse(line);
    out[j.file] = j;
  }
  return out;
}
