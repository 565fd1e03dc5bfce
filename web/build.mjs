// Builds the page into OUT_DIR (argument): index.html, and under assets/ the
// bundled script and style and three's Draco decoder, each with a content hash
// in its path so the server can let browsers cache them for good.
// Usage: node build.mjs OUT_DIR
import { createHash } from 'node:crypto';
import { existsSync, mkdirSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const out = path.resolve(process.argv[2] ?? path.join(here, 'dist'));

for (const dep of ['esbuild', 'three']) {
  if (!existsSync(path.join(here, 'node_modules', dep, 'package.json'))) {
    console.error(`web/build.mjs: the npm package '${dep}' is missing from web/node_modules: run scripts/install-npm (make npm)`);
    process.exit(1);
  }
}
const esbuild = await import('esbuild');

const hash = (bytes) => createHash('sha256').update(bytes).digest('hex').slice(0, 12);

rmSync(out, { recursive: true, force: true });
mkdirSync(path.join(out, 'assets'), { recursive: true });

const result = await esbuild.build({
  entryPoints: [path.join(here, 'src/main.js'), path.join(here, 'src/style.css')],
  bundle: true,
  minify: true,
  format: 'esm',
  target: ['es2022'],
  entryNames: '[name]-[hash]',
  outdir: path.join(out, 'assets'),
  metafile: true,
  legalComments: 'eof',
  logLevel: 'warning',
});
const built = {};
for (const [file, meta] of Object.entries(result.metafile.outputs)) {
  if (meta.entryPoint) built[path.basename(meta.entryPoint)] = path.relative(out, file);
}

// The decoder is fetched at run time by DRACOLoader (and run in a worker), so
// it is copied rather than bundled; the wasm build only, every browser has it.
const dracoSrc = path.join(here, 'node_modules/three/examples/jsm/libs/draco');
const dracoFiles = ['draco_wasm_wrapper.js', 'draco_decoder.wasm'];
const dracoBytes = dracoFiles.map((f) => readFileSync(path.join(dracoSrc, f)));
const dracoDir = `assets/draco-${hash(Buffer.concat(dracoBytes))}`;
mkdirSync(path.join(out, dracoDir));
dracoFiles.forEach((f, i) => writeFileSync(path.join(out, dracoDir, f), dracoBytes[i]));

const html = readFileSync(path.join(here, 'index.html'), 'utf8')
  .replace('%SCRIPT%', `/${built['main.js']}`)
  .replace('%STYLE%', `/${built['style.css']}`)
  .replace('%DRACO%', `/${dracoDir}/`);
for (const marker of ['%SCRIPT%', '%STYLE%', '%DRACO%']) {
  if (html.includes(marker)) throw new Error(`index.html: ${marker} left unreplaced`);
}
writeFileSync(path.join(out, 'index.html'), html);
console.log(`web: built ${out} (${built['main.js']}, ${built['style.css']}, ${dracoDir})`);
