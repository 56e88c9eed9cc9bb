"""Shared fixtures: the repository, the `skyfleet` command line the bindings are compared with."""

import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
AIRCRAFT = REPO / "scenes" / "aircraft"


def cli_binary() -> Path:
    """The CLI: $SKYFLEET_BIN (tests/suite/python.rs passes cargo's), else target/release/skyfleet."""
    path = Path(os.environ.get("SKYFLEET_BIN", REPO / "target" / "release" / "skyfleet"))
    if not path.is_file():
        pytest.fail(f"no skyfleet binary at {path}: build it (cargo build --release) or set SKYFLEET_BIN")
    return path


def run_cli(*args, check=True):
    """Runs the CLI in the repository; returns the completed process."""
    done = subprocess.run([str(cli_binary()), *map(str, args)], cwd=REPO, capture_output=True, text=True)
    if check and done.returncode != 0:
        pytest.fail(f"skyfleet {' '.join(map(str, args))} exited {done.returncode}: {done.stderr}")
    return done


def cli_error(*args) -> str:
    """The one-line message the CLI prints for a failing command (without 'error: ')."""
    done = run_cli(*args, check=False)
    assert done.returncode != 0, f"skyfleet {args} succeeded"
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), done.stderr
    return lines[0][len("error: "):]
