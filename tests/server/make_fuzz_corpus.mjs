// Writes the fuzzer's seed corpus into DIR: the shared meshes' GLB and Draco GLB
// files, a raw Draco stream cut from one, and small built meshes.
import { mkdirSync, readdirSync, readFileSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import { dracoBitstream, tetraGlb, tetraGltf } from './meshes.mjs';

const dir = process.argv[2];
const meshes = process.env.NONOBTUSE_SHARED_MESHES;
if (!dir || !meshes) {
  console.error('usage: NONOBTUSE_SHARED_MESHES=DIR node make_fuzz_corpus.mjs OUT_DIR');
  process.exit(2);
}
mkdirSync(dir, { recursive: true });
// The first byte of an input picks its media type in the fuzzer; keep the files as they are.
for (const f of readdirSync(meshes).filter((f) => f.endsWith('.glb'))) {
  const b = readFileSync(path.join(meshes, f));
  if (b.length <= 200_000) writeFileSync(path.join(dir, f), b);
}
writeFileSync(path.join(dir, 'spot.drc'), dracoBitstream(readFileSync(path.join(meshes, 'spot.draco.glb'))));
writeFileSync(path.join(dir, 'tetra.glb'), tetraGlb());
writeFileSync(path.join(dir, 'tetra.gltf'), tetraGltf());
writeFileSync(path.join(dir, 'options.json'), '{"method": "none", "draco": true, "draco_bits": 12}');
// Minimised crashers found earlier stay in the corpus as regression seeds.
const crashers = new URL('./fuzz_crashers/', import.meta.url);
for (const f of readdirSync(crashers).filter((f) => !f.endsWith('.md'))) {
  writeFileSync(path.join(dir, `crasher-${f}`), readFileSync(new URL(f, crashers)));
}
console.log(`seed corpus: ${readdirSync(dir).length} files in ${dir}`);
