// Copies the browser-side npm packages the client imports into web_client/vendor/, which sssd
// serves as plain static files. Run by npm's "prepare" (after `npm ci` / `npm install`), so the
// lock file decides exactly which bytes are served and nothing from node_modules is committed.
// No bundler: the files are ES modules the page imports as they are.
import { copyFileSync, mkdirSync, existsSync, readFileSync, writeFileSync } from "node:fs";
import { dirname, join } from "node:path";
import { fileURLToPath } from "node:url";

const root = join(dirname(fileURLToPath(import.meta.url)), "..");
const vendor = join(root, "vendor");

// [package, file inside the package, name under vendor/]
const files = [
  ["lil-gui", "dist/lil-gui.esm.js", "lil-gui.esm.js"],
  ["lil-gui", "LICENSE.md", "lil-gui.LICENSE.md"],
];

mkdirSync(vendor, { recursive: true });
const versions = {};
for (const [pkg, from, to] of files) {
  const src = join(root, "node_modules", pkg, from);
  if (!existsSync(src)) {
    console.error(`vendor.mjs: ${src} is missing; run 'npm ci' in web_client/`);
    process.exit(1);
  }
  copyFileSync(src, join(vendor, to));
  versions[pkg] = JSON.parse(readFileSync(join(root, "node_modules", pkg, "package.json"))).version;
}
// Records what was copied, so a stale vendor/ is easy to spot.
writeFileSync(join(vendor, "VERSIONS.json"), JSON.stringify(versions, null, 2) + "\n");
console.log(`vendor.mjs: copied ${files.length} files into ${vendor}`);
