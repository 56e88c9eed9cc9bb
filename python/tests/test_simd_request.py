"""A SKYFLEET_SIMD the engine does not know is refused when the module loads, with the CLI's
one-line message, rather than flying the default instruction set unnoticed; a known one loads."""

import os
import subprocess
import sys


def _import_with(value):
    env = dict(os.environ, SKYFLEET_SIMD=value)
    code = "import skyfleet\nprint(skyfleet.atmosphere([0.0])['T_K'][0])\n"
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, env=env)


def test_an_unknown_simd_request_fails_the_import_with_the_allowed_values():
    done = _import_with("avx-512")
    assert done.returncode != 0
    assert "SkyfleetError" in done.stderr
    assert "SKYFLEET_SIMD='avx-512' is not an instruction set: use baseline, avx2 or avx512" in done.stderr


def test_a_known_simd_request_loads_and_computes():
    done = _import_with("baseline")
    assert done.returncode == 0, done.stderr
    assert float(done.stdout) == 288.15
