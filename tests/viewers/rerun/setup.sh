#!/usr/bin/env bash
# Creates the Python venv of the Rerun viewer check: rerun-sdk 0.41 (the viewer and CLI, with
# pyarrow) and mcap from PyPI, in $1, else $SKYFLEET_RERUN_VENV, else <repo>/target/rerun-venv.
# Idempotent and quick when the venv already has Rerun 0.41. Prints the venv's python.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/../../.." && pwd)"
venv="${1:-${SKYFLEET_RERUN_VENV:-$repo/target/rerun-venv}}"
mkdir -p "$(dirname "$venv")"
exec 9>"$venv.lock" && flock 9 # one installer at a time (parallel test runs)
if ! "$venv/bin/rerun" --version 2>/dev/null | grep -q "rerun-cli 0\.41\."; then
    python3 -m venv "$venv" >&2
    "$venv/bin/pip" install --quiet --disable-pip-version-check "rerun-sdk==0.41.*" mcap >&2
fi
"$venv/bin/rerun" analytics disable >/dev/null 2>&1 || true
echo "$venv/bin/python"
