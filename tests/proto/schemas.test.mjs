// Every schema in proto/schemas compiles (strict mode) and every example in
// proto/examples validates against the schema its name starts with.
import assert from 'node:assert/strict';
import { readFileSync, readdirSync } from 'node:fs';
import path from 'node:path';
import { test } from 'node:test';
import { fileURLToPath } from 'node:url';
import { makeValidator } from '../tools/validate_json.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
const examples = path.resolve(here, '../../proto/examples');

test('schemas compile and examples validate', () => {
  const validate = makeValidator();
  const files = readdirSync(examples).filter((f) => f.endsWith('.json'));
  assert.ok(files.length > 0);
  for (const file of files) {
    const schema = file.replace(/\.(valid|invalid)\.\d+\.json$|\.json$/, '');
    const errors = validate(schema, JSON.parse(readFileSync(path.join(examples, file), 'utf8')));
    if (file.includes('.invalid.')) {
      assert.ok(errors.length > 0, `${file} should be rejected`);
    } else {
      assert.deepEqual(errors, [], file);
    }
  }
});
