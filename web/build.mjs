// Bundles the viewer (src/viewer.js and the parts of three.js it uses) into one minified classic
// script, which render/web_viewer.h inlines in each page that `--also web` writes.
//   node web/build.mjs --modules BUILD/web/node_modules --out BUILD/web/viewer.bundle.js
// The npm packages live in the build tree (CMake runs `npm ci` there from web/package-lock.json),
// so they are found through --modules rather than beside this file.
import { createRequire } from 'node:module';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { parseArgs } from 'node:util';

const { values } = parseArgs({
  options: { modules: { type: 'string' }, out: { type: 'string' } },
});
if (!values.modules || !values.out) {
  console.error('usage: node build.mjs --modules NODE_MODULES --out BUNDLE.js');
  process.exit(2);
}
const modules = path.resolve(values.modules);
const esbuild = createRequire(path.join(modules, 'noop.js'))('esbuild');
const here = path.dirname(fileURLToPath(import.meta.url));

const result = await esbuild.build({
  entryPoints: [path.join(here, 'src', 'viewer.js')],
  outfile: path.resolve(values.out),
  nodePaths: [modules],
  bundle: true,
  minify: true,
  format: 'iife',         // a classic script: no module loading at run time, works from file://
  platform: 'browser',
  target: ['es2020'],
  legalComments: 'eof',   // three.js's MIT notice stays in the bundle
  metafile: true,
  logLevel: 'warning',
});
const [output] = Object.values(result.metafile.outputs);
console.log(`viewer bundle: ${values.out} (${output.bytes} bytes)`);
