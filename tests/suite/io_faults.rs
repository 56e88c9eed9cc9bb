//! Outputs on a full disk (issue #16, item 10): every failure names the path and the OS
//! error in one line with exit code 1 (not 2, the input-error code), small outputs are
//! written whole or not at all, and a recording that fails mid-way stays recoverable.
//! The disk is a 1 MiB tmpfs (the tests are skipped, saying why, where it cannot be mounted).
//!
//! `SKYFLEET_BIN=/path/to/skyfleet` runs these tests against another build.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::common;
use common::{out_dir, skyfleet, skyfleet_ok};

/// A small tmpfs, unmounted when dropped.
struct Tmpfs(PathBuf);

impl Tmpfs {
    /// Mounts `size` (e.g. "1m") at a fresh folder; `None` (with the reason printed) when
    /// this machine does not let the test mount one.
    fn mount(name: &str, size: &str) -> Option<Tmpfs> {
        let folder = out_dir("io-faults", name);
        let output = Command::new("mount").args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"]).arg(&folder).output();
        match output {
            Ok(output) if output.status.success() => Some(Tmpfs(folder)),
            Ok(output) => {
                eprintln!("skipped: cannot mount a tmpfs at {}: {}", folder.display(), String::from_utf8_lossy(&output.stderr).trim());
                None
            }
            Err(error) => {
                eprintln!("skipped: cannot run mount: {error}");
                None
            }
        }
    }

    /// Fills the disk with one file, leaving `free` bytes.
    fn fill(&self, free: u64) {
        let mut filler = Vec::new();
        let path = self.0.join("filler");
        while std::fs::write(&path, &filler).is_ok() {
            filler.resize(filler.len() + 4096, 0);
        }
        filler.truncate(filler.len().saturating_sub(4096 + free as usize));
        std::fs::write(&path, &filler).unwrap();
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

/// Exit 1 and one line on stderr naming `path` and "No space left on device".
#[track_caller]
fn assert_disk_full(output: &std::process::Output, path: &Path) -> String {
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "one line: {stderr}");
    assert!(stderr.contains(&format!("cannot write {}: No space left on device", path.display())), "{stderr}");
    stderr
}

/// The names in `folder` other than the filler, sorted.
fn names(folder: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(folder).unwrap().flatten().map(|e| e.file_name().to_string_lossy().into_owned()).filter(|n| n != "filler").collect();
    names.sort();
    names
}

#[test]
fn a_recording_that_fills_the_disk_stays_recoverable() {
    let Some(disk) = Tmpfs::mount("recording", "1m") else { return };
    let recording = disk.0.join("quickstart.mcap");
    // An earlier run's viewer files: the new blueprint is written while the recording
    // finishes, but may replace them only once the recording is complete.
    let earlier = ["quickstart.foxglove-layout.json", "quickstart.rbl"];
    for name in earlier {
        std::fs::write(disk.0.join(name), format!("earlier run's {name}")).unwrap();
    }
    let output = skyfleet(&["run", "scenes/quickstart.toml", "--quiet", "--out", recording.to_str().unwrap()]);
    let part = disk.0.join("quickstart.mcap.part");
    let stderr = assert_disk_full(&output, &part);
    assert!(stderr.contains(&format!("`skyfleet recover {}` rescues it", part.display())), "{stderr}");
    assert_eq!(names(&disk.0), [earlier[0], "quickstart.mcap.part", earlier[1]], "the .part is kept, nothing is renamed, no temporary file is left");
    for name in earlier {
        assert_eq!(std::fs::read_to_string(disk.0.join(name)).unwrap(), format!("earlier run's {name}"));
    }
    let rescued = out_dir("io-faults", "rescued").join("quickstart.mcap");
    let stdout = skyfleet_ok(&["recover", part.to_str().unwrap(), "--output", rescued.to_str().unwrap()]);
    assert!(stdout.contains("input ended early"), "{stdout}");
    let bytes = std::fs::read(&rescued).unwrap();
    let summary = mcap::read::Summary::read(&bytes).unwrap().expect("a complete file");
    assert!(summary.stats.unwrap().message_count > 100, "the flight up to the disk's end");
}

#[test]
fn small_outputs_on_a_full_disk_are_whole_or_absent() {
    let Some(disk) = Tmpfs::mount("small", "1m") else { return };
    disk.fill(2048);
    for flag in ["--report", "--trace"] {
        let path = disk.0.join(format!("{}.out", &flag[2..]));
        let output = skyfleet(&["run", "scenes/quickstart.toml", "--quiet", "--no-record", "--duration", "1", flag, path.to_str().unwrap()]);
        assert_disk_full(&output, &path);
        assert_eq!(names(&disk.0), Vec::<String>::new(), "{flag}: no truncated file, no temporary file");
    }
    // merge: the outcome table of two shards cannot be written.
    let folder = out_dir("io-faults", "shards");
    let shards: Vec<PathBuf> = (0..2).map(|k| folder.join(format!("shard{k}"))).collect();
    for (k, shard) in shards.iter().enumerate() {
        let shard_flag = format!("{k}/2");
        let args = ["montecarlo", "scenes/studies/turn_timing_mc.toml", "--samples", "40", "--quiet", "--no-plots", "--no-record", "--shard", &shard_flag, "--out", shard.to_str().unwrap()];
        skyfleet_ok(&args);
    }
    let merged = disk.0.join("merged");
    let output = skyfleet(&["merge", shards[0].to_str().unwrap(), shards[1].to_str().unwrap(), "--no-plots", "--quiet", "--out", merged.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(stderr.trim_end().lines().count() == 1 && stderr.contains("No space left on device") && stderr.contains(&merged.display().to_string()), "{stderr}");
    for name in names(&merged) {
        let bytes = std::fs::read(merged.join(&name)).unwrap();
        let whole = std::fs::read(shards[0].join(&name)).map(|b| b.len()).unwrap_or(0);
        assert!(!name.starts_with('.') && (name != "outcomes.csv" || bytes.len() > whole), "{name}: {} bytes, a truncated or temporary file", bytes.len());
    }
}

/// Runs `skyfleet ARGS` with its address space limited to `bytes` (prlimit --as).
fn skyfleet_limited(bytes: u64, args: &[&str]) -> std::process::Output {
    Command::new("prlimit").arg(format!("--as={bytes}")).arg(common::skyfleet_binary()).args(args).output().expect("prlimit runs")
}

#[test]
fn inspect_and_recover_stream_a_recording_larger_than_their_memory() {
    const LIMIT: u64 = 64 << 20;
    let folder = out_dir("io-faults", "large");
    let recording = folder.join("large.mcap");
    // Poses at every snapshot (10 Hz) make the file larger than the limit.
    skyfleet_ok(&["record-demo", "--aircraft", "4000", "--seconds", "30", "--pose-rate", "10", "--out", recording.to_str().unwrap()]);
    let size = std::fs::metadata(&recording).unwrap().len();
    assert!(size > LIMIT, "{size} bytes: the recording must exceed the limit");
    let inspected = skyfleet_limited(LIMIT, &["inspect", "--json", recording.to_str().unwrap()]);
    assert!(inspected.status.success(), "{}", String::from_utf8_lossy(&inspected.stderr));
    let json: serde_json::Value = serde_json::from_slice(&inspected.stdout).unwrap();
    let summary = mcap::read::Summary::read(&std::fs::read(&recording).unwrap()).unwrap().unwrap();
    assert_eq!(json["messages"].as_u64(), Some(summary.stats.as_ref().unwrap().message_count));
    assert_eq!(json["chunks"].as_u64(), Some(summary.chunk_indexes.len() as u64));
    assert_eq!(json["complete"].as_bool(), Some(true));
    // A killed run's .part: the first 80 % of the file, recovered under the same limit.
    let part = folder.join("cut.mcap.part");
    let mut input = std::fs::File::open(&recording).unwrap();
    std::io::copy(&mut std::io::Read::take(&mut input, size * 4 / 5), &mut std::fs::File::create(&part).unwrap()).unwrap();
    let recovered = skyfleet_limited(LIMIT, &["recover", part.to_str().unwrap()]);
    assert!(recovered.status.success(), "{}", String::from_utf8_lossy(&recovered.stderr));
    let rescued = mcap::read::Summary::read(&std::fs::read(folder.join("cut.mcap")).unwrap()).unwrap().expect("a complete file");
    let messages = rescued.stats.unwrap().message_count;
    assert!(messages > summary.stats.unwrap().message_count / 2, "{messages} messages rescued");
}

#[test]
fn a_fleet_beyond_the_memory_limit_fails_with_one_line_before_allocating() {
    const LIMIT: u64 = 1 << 30;
    let output = skyfleet_limited(LIMIT, &["bench", "--aircraft", "100000000", "--steps", "1"]);
    common::assert_input_error(&output, &["--aircraft: 100000000 aircraft need about 95.37 GiB (1024 bytes each) but", "GiB is available", "fly at most"]);
    let folder = out_dir("io-faults", "huge-fleet");
    let scene = folder.join("huge.toml");
    let text = std::fs::read_to_string("scenes/fleet_100k.toml").unwrap().replace("aircraft/", concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/aircraft/"));
    let count = text.lines().find(|l| l.starts_with("count = ")).expect("a count").to_string();
    std::fs::write(&scene, text.replacen(&count, "count = 10000000", 1)).unwrap();
    let output = skyfleet_limited(LIMIT, &["run", scene.to_str().unwrap(), "--no-record", "--quiet"]);
    common::assert_input_error(&output, &[&format!("{}: 10000000 aircraft need about 9.54 GiB", scene.display())]);
}

#[test]
fn a_study_beyond_the_memory_limit_fails_with_one_line_before_allocating() {
    // Before: 10^7 samples under a 1 GiB limit aborted (SIGABRT, exit 134) with a backtrace.
    const LIMIT: u64 = 1 << 30;
    let out = out_dir("io-faults", "huge-study").join("result");
    let output = skyfleet_limited(LIMIT, &["montecarlo", "scenes/studies/glide_drag_mc.toml", "--samples", "10000000", "--out", out.to_str().unwrap(), "--quiet", "--no-plots"]);
    common::assert_input_error(&output, &["scenes/studies/glide_drag_mc.toml: 10000000 aircraft need about 9.54 GiB (1024 bytes each) but", "fly at most"]);
    assert!(!out.exists(), "nothing written");
}
