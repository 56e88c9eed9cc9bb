#!/usr/bin/env bash
# Checks a skyfleet Rerun blueprint with the real Rerun 0.41 viewer, headless (see check.py):
# the file's structure, `rerun rrd verify`, and what the viewer shows with it (the blueprint's
# views, not the default map) plus a screenshot that must not be blank.
#
# Usage: tests/viewers/rerun/check.sh NAME.mcap NAME.rbl OUT.png [check.py options…]
#   e.g. --default-png DEFAULT.png (also a screenshot without the blueprint), --no-viewer.
# Python: $RERUN_PYTHON if set, else target/rerun-venv (setup.sh creates it with rerun-sdk 0.41
# and mcap from PyPI if missing). Headless rendering needs a Vulkan driver
# (Mesa lavapipe: apt-get install mesa-vulkan-drivers); WGPU_BACKEND defaults to vulkan.
# Exit status 0 when every check passes.
set -euo pipefail
if [ $# -lt 3 ]; then
    sed -n '2,12p' "$0" >&2
    exit 2
fi
HERE=$(cd "$(dirname "$0")" && pwd)
PY=${RERUN_PYTHON:-$("$HERE/setup.sh")}
RERUN=${RERUN:-$(dirname "$PY")/rerun}
export WGPU_BACKEND=${WGPU_BACKEND:-vulkan}
exec "$PY" "$HERE/check.py" --rerun "$RERUN" "$@"
