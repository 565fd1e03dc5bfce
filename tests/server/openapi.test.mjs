// proto/openapi.yaml is well-formed: every $ref resolves (local components and
// the JSON Schemas of proto/schemas), every operation documents its answers, and
// the paths are exactly the routes the server serves.
import assert from 'node:assert/strict';
import { readFileSync, existsSync } from 'node:fs';
import path from 'node:path';
import { test } from 'node:test';
import YAML from '../tools/node_modules/yaml/dist/index.js';
import { root, validate } from './helpers.mjs';

const proto = path.join(root, 'proto');
const spec = YAML.parse(readFileSync(path.join(proto, 'openapi.yaml'), 'utf8'));

function* refs(node, where = '') {
  if (Array.isArray(node)) {
    for (let i = 0; i < node.length; ++i) yield* refs(node[i], `${where}/${i}`);
  } else if (node && typeof node === 'object') {
    for (const [k, v] of Object.entries(node)) {
      if (k === '$ref') yield [v, where];
      else yield* refs(v, `${where}/${k}`);
    }
  }
}

test('openapi.yaml is OpenAPI 3.1 and every $ref resolves', () => {
  assert.match(spec.openapi, /^3\.1\./);
  assert.ok(spec.info.title && spec.info.version);
  let count = 0;
  for (const [ref, where] of refs(spec)) {
    ++count;
    if (ref.startsWith('#/')) {
      let node = spec;
      for (const part of ref.slice(2).split('/')) node = node?.[part];
      assert.ok(node, `${where}: ${ref} does not resolve`);
    } else {
      const file = path.join(proto, ref);
      assert.ok(existsSync(file), `${where}: ${ref} is not a file of proto/`);
      const schema = JSON.parse(readFileSync(file, 'utf8'));
      assert.match(schema.$id, /^urn:nonobtuse:schema:/);
      // The schema compiles in the shared validator.
      validate(schema.$id.split(':').pop(), {});
    }
  }
  assert.ok(count > 40);
});

test('every operation has an id, a summary and documented answers; errors use the error schema', () => {
  const ids = new Set();
  for (const [p, item] of Object.entries(spec.paths)) {
    for (const [method, op] of Object.entries(item)) {
      if (method === 'parameters') continue;
      assert.ok(op.operationId && !ids.has(op.operationId), `${method} ${p} operationId`);
      ids.add(op.operationId);
      assert.ok(op.summary, `${method} ${p} summary`);
      assert.ok(Object.keys(op.responses).length > 0);
      for (const [status, res] of Object.entries(op.responses)) {
        assert.match(status, /^[1-5]\d\d$/);
        const r = res.$ref ? spec.components.responses[res.$ref.split('/').pop()] : res;
        assert.ok(r.description, `${method} ${p} ${status} description`);
        if (Number(status) >= 400) {
          assert.equal(r.content['application/json'].schema.$ref, './schemas/error.schema.json', `${method} ${p} ${status}`);
        }
      }
      if (Number(Object.keys(op.responses)[0]) < 300 && p.startsWith('/v1')) {
        assert.ok(op.responses['401'], `${method} ${p} documents 401`);
      }
    }
  }
});

test('the paths are the routes server/routes.cpp registers', () => {
  const routes = readFileSync(path.join(root, 'server/routes.cpp'), 'utf8');
  const served = new Set();
  for (const m of routes.matchAll(/http\.(Get|Post|Delete)\(\s*(?:R"\((.*?)\)"|"([^"]+)"|(kJobPath))/g)) {
    let p = m[2] ?? m[3] ?? '/v1/jobs/([^/]+)';
    p = p.replace('([^/]+)/result', '{id}/result').replace('([^/]+)/report', '{id}/report')
      .replace('/v1/jobs/([^/]+)', '/v1/jobs/{id}').replace('/v1/schemas/([^/]+)', '/v1/schemas/{name}');
    served.add(`${m[1].toLowerCase()} ${p}`);
  }
  const documented = new Set();
  for (const [p, item] of Object.entries(spec.paths)) {
    for (const method of Object.keys(item)) if (method !== 'parameters') documented.add(`${method} ${p}`);
  }
  assert.deepEqual([...served].sort(), [...documented].sort());
});
