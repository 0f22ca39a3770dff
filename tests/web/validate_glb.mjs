// The Khronos glTF validator on each FILE: prints its counts per file, exits 1 on any error
// (warnings, infos and hints are printed, not fatal).
//   node validate_glb.mjs FILE.glb...
import fs from 'node:fs';
import path from 'node:path';
import { requirePackage } from './harness.mjs';

const files = process.argv.slice(2);
if (files.length === 0) {
  console.error('usage: node validate_glb.mjs FILE.glb...');
  process.exit(2);
}
const validator = requirePackage('gltf-validator');
let failed = 0;
for (const file of files) {
  const bytes = new Uint8Array(fs.readFileSync(file));
  const report = await validator.validateBytes(bytes, {
    uri: path.basename(file),
    maxIssues: 200,
    // A glb for viaface carries everything inside; a reference to another file is an error.
    externalResourceFunction: (uri) => Promise.reject(new Error(`external resource ${uri}`)),
  });
  const { numErrors, numWarnings, numInfos, numHints, messages } = report.issues;
  console.log(`${file}: ${numErrors} errors, ${numWarnings} warnings, ${numInfos} infos, ${numHints} hints ` +
              `(${report.validatorVersion})`);
  for (const m of messages) {
    const severity = ['error', 'warning', 'info', 'hint'][m.severity];
    console.log(`  ${severity} ${m.code} at ${m.pointer ?? m.offset ?? '?'}: ${m.message}`);
  }
  if (numErrors > 0) ++failed;
}
console.log(failed ? `${failed} of ${files.length} files have errors` : `${files.length} files valid`);
process.exit(failed ? 1 : 0);
