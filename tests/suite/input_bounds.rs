//! Bounded input (issue #16, item 13): whatever kind of file is given as a scene, study or
//! aircraft file, reading it is bounded in size and time: `/dev/zero`, a named pipe nobody
//! writes to and a folder are refused without reading (before, `check /dev/zero` ate memory
//! and a pipe blocked the open for ever), and a file over 4 MiB is refused before it is read.
//! Every refusal is one line naming the file, exit code 2.
//!
//! `SKYFLEET_BIN=/path/to/skyfleet` runs these tests against another build.

use std::path::Path;
use std::process::{Command, Output};
use std::time::Duration;

use crate::common;
use common::out_dir;

/// Longest a refusal may take before the test kills the command and fails (a hang guard).
const HANG_GUARD: Duration = Duration::from_secs(10);

/// Runs `skyfleet check PATH`, killing it after [`HANG_GUARD`].
fn check_with_guard(path: &Path) -> Output {
    common::skyfleet_within(HANG_GUARD, &[Path::new("check"), path])
}

#[track_caller]
fn assert_refused(output: &Output, line: &str) {
    assert_eq!((output.status.code(), String::from_utf8_lossy(&output.stderr).as_ref()), (Some(2), format!("error: {line}\n").as_str()));
}

#[test]
fn dev_zero_as_a_scene_is_refused_without_reading_it() {
    let output = check_with_guard(Path::new("/dev/zero"));
    assert_refused(&output, "/dev/zero: cannot read the scene: not a regular file (a character device); give the path of a file");
}

#[test]
fn a_named_pipe_nobody_writes_to_is_refused_without_opening_it() {
    let pipe = out_dir("input-bounds", "fifo").join("scene.toml");
    let made = Command::new("mkfifo").arg(&pipe).status().expect("mkfifo runs");
    assert!(made.success());
    let output = check_with_guard(&pipe);
    assert_refused(&output, &format!("{}: cannot read the scene: not a regular file (a named pipe); give the path of a file", pipe.display()));
}

#[test]
fn a_folder_as_a_scene_is_refused() {
    let folder = out_dir("input-bounds", "folder");
    let output = check_with_guard(&folder);
    assert_refused(&output, &format!("{}: cannot read the scene: not a regular file (a folder); give the path of a file", folder.display()));
}

#[test]
fn a_scene_over_4_mib_is_refused_before_it_is_read() {
    let scene = out_dir("input-bounds", "large-scene").join("large.toml");
    let mut text = std::fs::read_to_string("scenes/quickstart.toml").unwrap();
    text.push_str(&format!("# {}\n", "x".repeat(4 << 20)));
    std::fs::write(&scene, &text).unwrap();
    let output = check_with_guard(&scene);
    let size = text.len();
    assert_refused(&output, &format!("{}: cannot read the scene: {size} bytes, over the 4194304-byte limit for this input (4 MiB)", scene.display()));
}

#[test]
fn an_aircraft_file_over_4_mib_is_refused_at_the_scene_key_naming_it() {
    let folder = out_dir("input-bounds", "large-aircraft");
    std::fs::create_dir_all(folder.join("aircraft")).unwrap();
    let mut transport = std::fs::read_to_string("scenes/aircraft/transport.toml").unwrap();
    transport.push_str(&format!("# {}\n", "x".repeat(4 << 20)));
    std::fs::write(folder.join("aircraft/transport.toml"), &transport).unwrap();
    std::fs::copy("scenes/aircraft/bizjet.toml", folder.join("aircraft/bizjet.toml")).unwrap();
    let scene = folder.join("quickstart.toml");
    std::fs::copy("scenes/quickstart.toml", &scene).unwrap();
    let output = check_with_guard(&scene);
    let aircraft = folder.join("aircraft/transport.toml");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    let expected = format!(
        ".file: cannot read aircraft file {}: {} bytes, over the 4194304-byte limit for this input (4 MiB)\n",
        aircraft.display(),
        transport.len()
    );
    assert!(stderr.starts_with(&format!("error: {}:", scene.display())) && stderr.ends_with(&expected), "{stderr}");
}
