//! Running the `skyfleet` binary the tests were built with.

use std::ffi::OsStr;
use std::path::PathBuf;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// The binary under test: the one these tests were built with, or `SKYFLEET_BIN` (another
/// build, e.g. main's, to see a test fail before its fix).
pub fn skyfleet_binary() -> PathBuf {
    std::env::var_os("SKYFLEET_BIN").map_or_else(|| PathBuf::from(env!("CARGO_BIN_EXE_skyfleet")), PathBuf::from)
}

/// Runs `skyfleet ARGS` and returns what it did.
pub fn skyfleet<S: AsRef<OsStr>>(args: &[S]) -> Output {
    Command::new(skyfleet_binary()).args(args).output().expect("skyfleet runs")
}

/// Runs `skyfleet ARGS` like [`skyfleet`], but kills it and fails the test if it is still
/// running after `guard` (a hang guard for inputs that could block).
#[track_caller]
pub fn skyfleet_within<S: AsRef<OsStr>>(guard: Duration, args: &[S]) -> Output {
    let mut child = Command::new(skyfleet_binary()).args(args).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().expect("skyfleet runs");
    let started = Instant::now();
    while child.try_wait().expect("waits").is_none() {
        if started.elapsed() > guard {
            child.kill().expect("kills");
            let _ = child.wait();
            let shown: Vec<_> = args.iter().map(|arg| arg.as_ref().to_string_lossy()).collect();
            panic!("`skyfleet {}` still running after {guard:?}", shown.join(" "));
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().expect("output")
}

/// Runs `skyfleet ARGS`, which must succeed; returns its stdout.
pub fn skyfleet_ok<S: AsRef<OsStr>>(args: &[S]) -> String {
    let output = skyfleet(args);
    let shown: Vec<_> = args.iter().map(|arg| arg.as_ref().to_string_lossy()).collect();
    assert!(output.status.success(), "skyfleet {shown:?}: {}", String::from_utf8_lossy(&output.stderr));
    String::from_utf8_lossy(&output.stdout).into_owned()
}

/// A fresh, empty folder under the system's temporary folder, unique to this test process.
pub fn out_dir(prefix: &str, name: &str) -> PathBuf {
    let dir = test_temp(&format!("{prefix}-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// `skyfleet-test-PID-NAME` under the system's temporary folder (neither made nor removed).
/// Every test's scratch files live under such a name: this run's stay for a look after a
/// failure, and the first call removes those of earlier runs whose process has ended, so
/// that runs do not pile up (they had left some 130 folders each).
pub fn test_temp(name: &str) -> PathBuf {
    static REAPED: std::sync::Once = std::sync::Once::new();
    REAPED.call_once(remove_ended_runs);
    std::env::temp_dir().join(format!("{TEST_TEMP_PREFIX}{}-{name}", std::process::id()))
}

const TEST_TEMP_PREFIX: &str = "skyfleet-test-";

/// Removes `skyfleet-test-PID-…` of every PID that no longer runs (Linux: `/proc/PID`; on
/// other systems nothing is removed, as nothing there says which runs have ended).
pub fn remove_ended_runs() {
    if !std::path::Path::new("/proc/self").exists() {
        return;
    }
    let Ok(entries) = std::fs::read_dir(std::env::temp_dir()) else { return };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(pid) = name.to_str().and_then(|name| name.strip_prefix(TEST_TEMP_PREFIX)).and_then(|rest| rest.split('-').next()) else {
            continue;
        };
        if pid.parse::<u32>().is_ok() && !std::path::Path::new("/proc").join(pid).exists() {
            let _ = std::fs::remove_dir_all(entry.path());
        }
    }
}

/// A bad-input failure: exit 2 and one line on stderr that mentions every word.
#[track_caller]
pub fn assert_input_error(output: &Output, words: &[&str]) {
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "stderr: {stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "one line: {stderr}");
    for word in words {
        assert!(stderr.contains(word), "{word:?} not in: {stderr}");
    }
}
