// Locates the npm dependencies installed by setup.sh (outside the source tree).
import fs from "node:fs";
import path from "node:path";
import { createRequire } from "node:module";
import { fileURLToPath } from "node:url";

export const here = path.dirname(fileURLToPath(import.meta.url));
export const depsDir = path.resolve(
  process.env.SKYFLEET_VIEWER_DEPS || path.join(here, "../../../target/viewers/foxglove-deps"),
);
if (!fs.existsSync(path.join(depsDir, "node_modules"))) {
  console.log(JSON.stringify({ ok: false, error: `no node_modules in ${depsDir}: run tests/viewers/foxglove/setup.sh` }));
  process.exit(2);
}
/** require() resolving from the deps folder. */
export const requireDep = createRequire(path.join(depsDir, "package.json"));
export const depPath = (p) => path.join(depsDir, "node_modules", p);
