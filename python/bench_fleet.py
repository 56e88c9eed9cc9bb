"""Throughput of stepping scenes/fleet_100k.toml from Python, to compare back to back with
`skyfleet bench --scene scenes/fleet_100k.toml --threads 2` (not a timed test).

    target/python-venv/bin/python python/bench_fleet.py [--threads 2] [--steps 50] [--repeats 3]
"""

import argparse
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
# Run as a script, python/ would come first on the path and shadow the installed module
# with its source folder python/skyfleet/ (which has no compiled part).
sys.path = [entry for entry in sys.path if Path(entry or ".").resolve() != HERE]

import skyfleet  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scene", default=str(REPO / "scenes" / "fleet_100k.toml"))
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--steps", type=int, default=50)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    started = time.perf_counter()
    fleet = skyfleet.Fleet.from_scene(args.scene, threads=args.threads)
    build_s = time.perf_counter() - started
    fleet.step(5)  # warm the pool and the caches
    rates = []
    for _ in range(args.repeats):
        started = time.perf_counter()
        fleet.step(args.steps)
        wall_s = time.perf_counter() - started
        rates.append(fleet.aircraft_count * args.steps / wall_s)
    print(
        f"python Fleet.step({args.steps}): {fleet.aircraft_count} aircraft, {args.threads} threads, "
        f"built in {build_s:.2f} s; best {max(rates) / 1e6:.2f} M aircraft-steps/s "
        f"(runs: {', '.join(f'{r / 1e6:.2f}' for r in rates)})"
    )


if __name__ == "__main__":
    main()
