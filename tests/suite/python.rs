//! The Python bindings (python/, docs/python.md): builds and installs the module into a venv
//! (python/setup.sh: maturin, pytest, numpy and pandas from PyPI, then `pip install .`, only
//! when a source changed) and runs python/tests with pytest, which compare every result with
//! this build's `skyfleet` binary: trim to the last bit, fleet states with `run --trace`, a
//! study's outcomes with `outcomes.csv`, error messages with the CLI's stderr line.

use std::process::Command;

#[test]
fn the_python_module_gives_the_cli_results() {
    let setup = Command::new("bash").arg("python/setup.sh").output().expect("bash runs");
    assert!(
        setup.status.success(),
        "python/setup.sh failed (Python 3 with venv and PyPI are needed: `bash .ci/run`):\n{}",
        String::from_utf8_lossy(&setup.stderr)
    );
    let python = String::from_utf8_lossy(&setup.stdout).trim().to_string();
    let output = Command::new(&python)
        .args(["-m", "pytest", "-q", "-p", "no:cacheprovider", "python/tests"])
        .env("SKYFLEET_BIN", env!("CARGO_BIN_EXE_skyfleet"))
        .output()
        .expect("the venv's python runs");
    let printed = format!("{}{}", String::from_utf8_lossy(&output.stdout), String::from_utf8_lossy(&output.stderr));
    assert!(output.status.success(), "pytest python/tests failed:\n{printed}");
    assert!(printed.contains(" passed"), "pytest ran no test:\n{printed}");
    println!("{printed}");
}
