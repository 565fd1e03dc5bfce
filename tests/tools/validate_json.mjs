// Validates JSON files against a schema of proto/schemas.
// usage: node validate_json.mjs SCHEMA_NAME FILE...   (SCHEMA_NAME e.g. run_report)
// Prints the errors of each invalid file; exit 1 when any is invalid, 2 on usage.
import { readFileSync, readdirSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import Ajv2020 from 'ajv/dist/2020.js';

const here = path.dirname(fileURLToPath(import.meta.url));
const schemaDir = path.resolve(here, '../../proto/schemas');

export function makeValidator() {
  const ajv = new Ajv2020({ allErrors: true, strict: true, strictRequired: false, allowUnionTypes: true });
  for (const file of readdirSync(schemaDir).filter((f) => f.endsWith('.schema.json'))) {
    ajv.addSchema(JSON.parse(readFileSync(path.join(schemaDir, file), 'utf8')));
  }
  return (name, value) => {
    const validate = ajv.getSchema(`urn:nonobtuse:schema:${name}`);
    if (!validate) throw new Error(`no schema ${name}`);
    return validate(value) ? [] : validate.errors.map((e) => `${e.instancePath} ${e.message}`);
  };
}

if (process.argv[1] === fileURLToPath(import.meta.url)) {
  const [name, ...files] = process.argv.slice(2);
  if (!name || files.length === 0) {
    console.error('usage: node validate_json.mjs SCHEMA_NAME FILE...');
    process.exit(2);
  }
  const check = makeValidator();
  let bad = false;
  for (const file of files) {
    const errors = check(name, JSON.parse(readFileSync(file, 'utf8')));
    if (errors.length) {
      bad = true;
      console.log(`${file}: ${errors.slice(0, 10).join('; ')}`);
    }
  }
  process.exit(bad ? 1 : 0);
}
