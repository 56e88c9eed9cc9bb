//! `skyfleet run`, `inspect` and `recover` keep users' files safe (issue #16, items 1, 2, 8
//! and 11): an output never replaces an input or another output, an unrecovered `.part` of a
//! killed run is never replaced silently, outputs are checked before flying, a file that is
//! not MCAP is an input error, and `--duration` obeys the scene's rules.

use std::path::{Path, PathBuf};
use std::process::Output;
use crate::common;
use common::{assert_input_error, skyfleet};

/// A folder holding a copy of the quickstart scene and its aircraft files.
fn scene_copy(name: &str) -> PathBuf {
    let dir = common::test_temp(&format!("outputs-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("aircraft")).unwrap();
    std::fs::copy("scenes/quickstart.toml", dir.join("quickstart.toml")).unwrap();
    for aircraft in ["transport", "bizjet"] {
        std::fs::copy(format!("scenes/aircraft/{aircraft}.toml"), dir.join(format!("aircraft/{aircraft}.toml"))).unwrap();
    }
    dir
}

/// `skyfleet run` on the copied scene (0.1 s unless `extra` names a `--duration`).
fn run(dir: &Path, extra: &[&str]) -> Output {
    let scene = dir.join("quickstart.toml");
    let mut args: Vec<&std::ffi::OsStr> = vec!["run".as_ref(), scene.as_os_str(), "--quiet".as_ref()];
    if !extra.contains(&"--duration") {
        args.extend(["--duration", "0.1"].map(std::ffi::OsStr::new));
    }
    args.extend(extra.iter().map(std::ffi::OsStr::new));
    skyfleet(&args)
}

fn path_arg(path: &Path) -> &str {
    path.to_str().unwrap()
}

#[test]
fn outputs_never_replace_the_runs_inputs_or_each_other() {
    let dir = scene_copy("inputs");
    let scene = dir.join("quickstart.toml");
    let aircraft = dir.join("aircraft/transport.toml");
    let scene_before = std::fs::read(&scene).unwrap();
    let aircraft_before = std::fs::read(&aircraft).unwrap();
    let trace = dir.join("trace.csv");
    let cases: [(&str, Vec<&str>); 5] = [
        ("--out", vec!["--out", path_arg(&scene)]),
        ("--report", vec!["--no-record", "--report", path_arg(&aircraft)]),
        ("--trace", vec!["--no-record", "--trace", path_arg(&scene)]),
        ("--trace", vec!["--out", path_arg(&trace), "--trace", path_arg(&trace)]),
        ("--report", vec!["--no-record", "--trace", path_arg(&trace), "--report", path_arg(&trace)]),
    ];
    for (flag, args) in &cases {
        let output = run(&dir, args);
        assert_input_error(&output, &[flag]);
        assert_eq!(std::fs::read(&scene).unwrap(), scene_before, "{args:?} changed the scene");
        assert_eq!(std::fs::read(&aircraft).unwrap(), aircraft_before, "{args:?} changed the aircraft file");
        assert!(!trace.exists(), "{args:?} wrote {}", trace.display());
    }
    // The same input reached by another spelling of its path is still the input.
    let dotted = dir.join("aircraft/../quickstart.toml");
    assert_input_error(&run(&dir, &["--out", path_arg(&dotted)]), &["--out", "input"]);
    assert_eq!(std::fs::read(&scene).unwrap(), scene_before);
}

#[test]
fn an_unrecovered_part_file_is_not_replaced_without_force() {
    let dir = scene_copy("part");
    let out = dir.join("run.mcap");
    let part = dir.join("run.mcap.part");
    std::fs::write(&part, b"what a killed run left").unwrap();
    assert_input_error(&run(&dir, &["--out", path_arg(&out)]), &["run.mcap.part", "skyfleet recover", "--force"]);
    assert_eq!(std::fs::read(&part).unwrap(), b"what a killed run left");
    assert!(!out.exists());
    let forced = run(&dir, &["--out", path_arg(&out), "--force"]);
    assert!(forced.status.success(), "{}", String::from_utf8_lossy(&forced.stderr));
    assert!(out.exists() && !part.exists());
}

#[test]
fn an_output_that_is_a_folder_fails_before_flying() {
    let dir = scene_copy("folder");
    let folder = dir.join("a-folder");
    std::fs::create_dir_all(&folder).unwrap();
    for flag in ["--out", "--report", "--trace"] {
        let mut args = vec![flag, path_arg(&folder)];
        if flag != "--out" {
            args.insert(0, "--no-record");
        }
        // 10 000 simulated seconds would take minutes: the error must come first.
        args.extend(["--duration", "10000"]);
        let started = std::time::Instant::now();
        let output = run(&dir, &args);
        assert_input_error(&output, &[flag, "folder"]);
        assert!(started.elapsed().as_secs() < 30, "{flag}: failed only after flying");
    }
}

#[test]
fn duration_overrides_obey_the_scenes_rules() {
    let dir = scene_copy("duration");
    for duration in ["1e300", "2e7", "1e-9", "0", "-1", "nan"] {
        let output = run(&dir, &["--no-record", "--duration", duration]);
        assert_input_error(&output, &["--duration"]);
    }
}

#[test]
fn inspect_and_recover_refuse_a_file_that_is_not_mcap() {
    let dir = scene_copy("not-mcap");
    let scene = dir.join("quickstart.toml");
    let inspected = skyfleet(&["inspect".as_ref(), scene.as_os_str()]);
    assert_input_error(&inspected, &["quickstart.toml", "not an MCAP file"]);
    let target = dir.join("recovered.mcap");
    let recovered = skyfleet(&["recover".as_ref(), scene.as_os_str(), "--output".as_ref(), target.as_os_str()]);
    assert_input_error(&recovered, &["quickstart.toml", "not an MCAP file"]);
    assert!(!target.exists() && !dir.join("recovered.mcap.part").exists(), "recover wrote a file from nothing");
}

/// The suite's scratch folders of a test run that has ended are removed by the next run
/// (they had piled up, some 130 folders per run); a running process's stay.
#[test]
fn scratch_folders_of_ended_runs_are_removed_and_running_ones_kept() {
    let mut child = std::process::Command::new("true").spawn().expect("true runs");
    let ended_pid = child.id();
    child.wait().expect("true ends");
    let temp = std::env::temp_dir();
    let ended = temp.join(format!("skyfleet-test-{ended_pid}-probe"));
    let running = temp.join(format!("skyfleet-test-{}-probe", std::process::id()));
    let other = temp.join(format!("skyfleet-tested-{ended_pid}-probe"));
    for dir in [&ended, &running, &other] {
        std::fs::create_dir_all(dir.join("inner")).unwrap();
        std::fs::write(dir.join("inner/file"), b"x").unwrap();
    }
    common::remove_ended_runs();
    let (ended_left, running_left, other_left) = (ended.exists(), running.exists(), other.exists());
    let _ = std::fs::remove_dir_all(&running);
    let _ = std::fs::remove_dir_all(&other);
    if std::path::Path::new("/proc/self").exists() {
        assert!(!ended_left, "{} of an ended process is removed", ended.display());
    }
    assert!(running_left, "this process's folder stays");
    assert!(other_left, "a folder not named skyfleet-test-PID- is not touched");
}

/// The library's own unit tests name their scratch paths like the suite's, so that the
/// suite's first [`common::test_temp`] removes those of ended runs too (they had piled up:
/// a dozen `skyfleet-shard-dir-PID-…`, `skyfleet-fan-PID` and `skyfleet-output-PID`
/// folders per `cargo test`).
#[test]
fn the_unit_tests_scratch_paths_carry_the_name_the_reaper_removes() {
    fn sources(dir: &std::path::Path, found: &mut Vec<std::path::PathBuf>) {
        for entry in std::fs::read_dir(dir).unwrap().flatten() {
            let path = entry.path();
            if path.is_dir() {
                sources(&path, found);
            } else if path.extension().is_some_and(|ext| ext == "rs") {
                found.push(path);
            }
        }
    }
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    for dir in ["src", "systems", "python/src"] {
        if root.join(dir).exists() {
            sources(&root.join(dir), &mut files);
        }
    }
    let mut scratch = Vec::new();
    for file in &files {
        for (index, line) in std::fs::read_to_string(file).unwrap().lines().enumerate() {
            if let Some((_, name)) = line.split_once("temp_dir().join(format!(\"") {
                scratch.push((format!("{}:{}", file.strip_prefix(root).unwrap().display(), index + 1), name.to_string()));
            }
        }
    }
    assert!(scratch.len() >= 4, "the unit tests' scratch paths were not found: {scratch:?}");
    for (place, name) in &scratch {
        assert!(name.starts_with("skyfleet-test-{}-"), "{place}: `{name}` is not named skyfleet-test-PID-…");
    }
}
