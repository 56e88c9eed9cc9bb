#!/usr/bin/env bash
# Installs the npm dependencies of the Foxglove viewer check (package.json + package-lock.json
# in this folder) into DEPS_DIR = $1, else $SKYFLEET_VIEWER_DEPS, else <repo>/target/viewers/foxglove-deps.
# Idempotent: does nothing when DEPS_DIR already holds an install of this exact lock file.
# Chromium itself is a Debian package (see README.md), not installed here.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/../../.." && pwd)"
deps="${1:-${SKYFLEET_VIEWER_DEPS:-$repo/target/viewers/foxglove-deps}}"
mkdir -p "$deps"
deps="$(cd "$deps" && pwd)"
exec 9>"$deps/.setup.lock" && flock 9 # one installer at a time (parallel test runs)
stamp="$deps/.installed-lock.sha256"
want="$(cat "$here/package.json" "$here/package-lock.json" | sha256sum | cut -d' ' -f1)"
if [[ -f "$stamp" && "$(cat "$stamp")" == "$want" && -d "$deps/node_modules/@foxglove/studio-base/assets" ]]; then
  echo "foxglove viewer deps up to date in $deps"
  exit 0
fi
command -v npm >/dev/null || { echo "setup.sh: npm not found (apt-get install -y nodejs npm)" >&2; exit 1; }
cp "$here/package.json" "$here/package-lock.json" "$deps/"
rm -f "$stamp"
(cd "$deps" && npm ci --no-audit --no-fund --ignore-scripts --loglevel=error)
echo "$want" > "$stamp"
echo "foxglove viewer deps installed in $deps ($(du -sh "$deps" | cut -f1))"
