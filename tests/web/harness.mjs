// What the web tests share: finding the npm packages (installed in the build tree by CMake from
// web/package-lock.json), and the skip rule: a missing prerequisite skips the test (exit 77,
// ctest's SKIP_RETURN_CODE) unless VIAFACE_REQUIRE_ASSETS is set, as in CI, where it fails.
import { createRequire } from 'node:module';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));

/** Exits: 77 (skipped) with the reason, or 1 when VIAFACE_REQUIRE_ASSETS asks for every test. */
export function skip(reason) {
  const required = process.env.VIAFACE_REQUIRE_ASSETS && process.env.VIAFACE_REQUIRE_ASSETS !== '0';
  if (required) {
    console.error(`FAILED: ${reason} (VIAFACE_REQUIRE_ASSETS is set, so this is not skipped)`);
    process.exit(1);
  }
  console.log(`SKIPPED: ${reason}`);
  process.exit(77);
}

/** The build tree's node_modules: VIAFACE_NODE_MODULES, else <repository>/build/web/node_modules. */
export function nodeModules() {
  return process.env.VIAFACE_NODE_MODULES || path.resolve(here, '../../build/web/node_modules');
}

/** require() of an npm package from the build tree, or a skip naming the fix. */
export function requirePackage(name) {
  const modules = nodeModules();
  if (!fs.existsSync(path.join(modules, name, 'package.json'))) {
    skip(`the npm package ${name} is not installed in ${modules}: run \`tools/setup.sh web\` ` +
         '(or `ninja -C build web_viewer`; needs Node.js and npm)');
  }
  return createRequire(path.join(modules, 'noop.js'))(name);
}
