#!/usr/bin/env bash
# Checks that a skyfleet recording opens in Rerun 0.41 with meaning (not part of .ci/run):
# records the quickstart scene, converts it with `rerun mcap convert`, verifies the .rrd with
# `rerun rrd verify`, and checks that the watch-list topics arrive as GeoPoints (map) and
# Transform3D (3D), the fleet as InstancePoses3D, and skyfleet.AircraftState as a struct column.
#
# Usage: .ci/check-recording.sh [FILE.mcap]   (default: records scenes/quickstart.toml)
# Needs python3 and PyPI (rerun-sdk is installed into target/rerun-venv unless RERUN is set).
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$HOME/.cargo/bin:$PATH"
OUT=target/check-recording
mkdir -p "$OUT"

RERUN=${RERUN:-}
if [ -z "$RERUN" ]; then
    VENV=target/rerun-venv
    if ! "$VENV/bin/rerun" --version 2>/dev/null | grep -q "rerun-cli 0\.41\."; then
        python3 -m venv "$VENV"
        "$VENV/bin/pip" install --quiet "rerun-sdk==0.41.*" mcap mcap-protobuf-support
    fi
    RERUN="$VENV/bin/rerun"
fi
"$RERUN" analytics disable >/dev/null 2>&1 || true
"$RERUN" --version

FILE=${1:-}
if [ -z "$FILE" ]; then
    cargo build --release --locked --quiet
    FILE="$OUT/quickstart.mcap"
    ./target/release/skyfleet run scenes/quickstart.toml --out "$FILE" --quiet
fi
./target/release/skyfleet inspect "$FILE" | head -3

RRD="$OUT/$(basename "$FILE" .mcap).rrd"
echo "== rerun mcap convert $FILE -o $RRD"
"$RERUN" mcap convert "$FILE" -o "$RRD" 2>&1 | grep -v "^    /" | tail -3
echo "== rerun rrd verify $RRD"
"$RERUN" rrd verify "$RRD"

echo "== what the topics became"
PRINTED="$OUT/rrd-print.txt"
"$RERUN" rrd print "$RRD" > "$PRINTED" 2>/dev/null
status=0
expect() { # entity-pattern column: the entity must carry that column
    if grep -E -- "- $1 - data columns: \[.*$2" "$PRINTED" >/dev/null; then
        echo "ok   $1 → $2"
    else
        echo "FAIL $1 has no $2" >&2
        status=1
    fi
}
expect "/aircraft/[0-9]+/fix" "GeoPoints:positions"
expect "/aircraft/[0-9]+/fix" "GeoPoints:colors"
expect "/aircraft/[0-9]+/transform" "Transform3D:translation"
expect "/aircraft/[0-9]+/state" "skyfleet.AircraftState:message"
expect "/fleet/poses" "InstancePoses3D:translations"
expect "/fleet/state" "skyfleet.FleetState:message"
exit $status
