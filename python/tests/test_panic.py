"""No panic crosses into Python: a panic inside a binding call (skyfleet._skyfleet._testing_panic,
the test-only trigger) raises skyfleet.SkyfleetError, not pyo3's PanicException (a
BaseException that `except Exception` misses), and the interpreter goes on working."""

import subprocess
import sys

import pytest

import skyfleet
from conftest import AIRCRAFT


@pytest.mark.parametrize("detached", [False, True])
def test_a_panic_is_a_skyfleet_error_and_the_module_keeps_working(detached):
    with pytest.raises(skyfleet.SkyfleetError) as error:
        skyfleet._skyfleet._testing_panic("boom in the engine", detached=detached)
    assert str(error.value) == "internal error: boom in the engine"
    assert type(error.value) is skyfleet.SkyfleetError and isinstance(error.value, Exception)
    assert type(error.value).__mro__[1] is Exception  # not pyo3_runtime.PanicException (BaseException)
    # The same module, after the panic: a trim still works.
    trimmed = skyfleet.trim(AIRCRAFT / "transport.toml", 5000.0, mach=0.6)
    assert 0.0 < trimmed["alpha_rad"] < 0.2


def test_the_interpreter_survives_a_panic_and_exits_cleanly():
    code = (
        "import skyfleet\n"
        "try:\n"
        "    skyfleet._skyfleet._testing_panic('from a child', detached=True)\n"
        "except Exception as e:\n"
        "    print(type(e).__name__, e)\n"
        "print('alive')\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout == "SkyfleetError internal error: from a child\nalive\n"
    # Rust's panic hook reports where it happened on stderr, as for any Rust program.
    assert "panicked at" in done.stderr and "from a child" in done.stderr
