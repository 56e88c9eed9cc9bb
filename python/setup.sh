#!/usr/bin/env bash
# Creates the venv of the Python tests and installs the skyfleet module into it: maturin,
# pytest, numpy and pandas from PyPI, then `pip install .` of this repository, in $1, else
# $SKYFLEET_PYTHON_VENV, else <repo>/target/python-venv. Idempotent: the module is rebuilt
# only when a source it is built from changed (a hash of them is kept in the venv).
# Prints the venv's python.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="${1:-${SKYFLEET_PYTHON_VENV:-$repo/target/python-venv}}"
mkdir -p "$(dirname "$venv")"
exec 9>"$venv.lock" && flock 9 # one installer at a time (parallel test runs)
if ! "$venv/bin/python" -c "import maturin, pytest, numpy, pandas" >/dev/null 2>&1; then
    python3 -m venv "$venv" >&2
    "$venv/bin/pip" install --quiet --disable-pip-version-check "maturin>=1.9,<2" pytest numpy pandas >&2
fi
cd "$repo"
sources="$(find Cargo.toml Cargo.lock pyproject.toml src systems python/Cargo.toml python/src python/skyfleet -type f -not -name '*.pyc' | LC_ALL=C sort | xargs sha256sum | sha256sum | cut -d' ' -f1)"
if [ "$(cat "$venv/skyfleet-sources.sha256" 2>/dev/null)" != "$sources" ] || ! "$venv/bin/python" -c "import skyfleet" >/dev/null 2>&1; then
    echo "python/setup.sh: building and installing the skyfleet module into $venv" >&2
    PATH="$venv/bin:$PATH" "$venv/bin/pip" install --quiet --disable-pip-version-check --no-build-isolation --force-reinstall --no-deps . >&2
    echo "$sources" >"$venv/skyfleet-sources.sha256"
fi
echo "$venv/bin/python"
