//! Studies that lose nothing (issue #16, item 5): a study never writes into another study's
//! folder without `--force`, never leaves an earlier result beside a new recording when it is
//! interrupted, fails with one line when no sample can fly, rejects a nonsense outcome
//! tolerance in `check` at its line, and `merge` refuses tables with non-finite cells.
//!
//! `SKYFLEET_BIN=/path/to/skyfleet` runs these tests against another build.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::common;
use common::{assert_input_error, out_dir, skyfleet, skyfleet_binary, skyfleet_ok};

const TURN: &str = "scenes/studies/turn_timing_mc.toml";

/// `montecarlo TURN --samples 4 --seed SEED --out OUT` with `extra`, quiet.
fn turn_study(out: &Path, seed: u64, extra: &[&str]) -> std::process::Output {
    let seed = seed.to_string();
    let mut args = vec!["montecarlo", TURN, "--samples", "4", "--seed", &seed, "--quiet", "--no-plots", "--out", out.to_str().unwrap()];
    args.extend_from_slice(extra);
    skyfleet(&args)
}

/// The study's results as bytes: outcomes.csv and summary.json.
fn results(out: &Path) -> (Vec<u8>, Vec<u8>) {
    (std::fs::read(out.join("outcomes.csv")).unwrap(), std::fs::read(out.join("summary.json")).unwrap())
}

fn seed_of(out: &Path) -> u64 {
    let summary: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    summary["seed"].as_u64().unwrap()
}

/// The names in `folder`, sorted.
fn names(folder: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(folder).unwrap().flatten().map(|e| e.file_name().to_string_lossy().into_owned()).collect();
    names.sort();
    names
}

#[test]
fn a_folder_of_another_study_is_refused_unless_forced_and_other_files_always() {
    let parent = out_dir("study-faults", "other-study");
    let out = parent.join("study");
    assert!(turn_study(&out, 1, &["--no-record"]).status.success());
    let first = results(&out);
    let refused = turn_study(&out, 2, &["--no-record"]);
    assert_input_error(&refused, &[&format!("--out {} holds the results of the study {TURN} (4 samples, seed 1, study ", out.display()), "not of the study", "seed 2", "--force"]);
    assert_eq!(results(&out), first, "the earlier result is untouched");
    // The same study again replaces its own result; another one with --force replaces it.
    assert!(turn_study(&out, 1, &["--no-record"]).status.success());
    assert_eq!(results(&out), first);
    assert!(turn_study(&out, 2, &["--no-record", "--force"]).status.success());
    assert_eq!(seed_of(&out), 2);
    assert_eq!(names(&parent), ["study"], "no temporary or earlier folder is left beside it");
    // Files no study writes are never replaced, even with --force.
    let mine = parent.join("mine");
    std::fs::create_dir_all(&mine).unwrap();
    std::fs::write(mine.join("notes.txt"), "mine").unwrap();
    let refused = turn_study(&mine, 1, &["--no-record", "--force"]);
    assert_input_error(&refused, &[&format!("--out {} holds files no study writes (notes.txt, …): choose a new or empty folder", mine.display())]);
    assert_eq!(names(&mine), ["notes.txt"]);
}

/// The first `watch.mcap.part` below `folder` (in the study's temporary folder).
fn part_below(folder: &Path) -> Option<PathBuf> {
    std::fs::read_dir(folder).ok()?.flatten().map(|e| e.path()).find_map(|p| match p.is_dir() {
        true => part_below(&p),
        false => (p.file_name()? == "watch.mcap.part").then_some(p),
    })
}

#[test]
fn an_interrupted_study_leaves_the_earlier_result_whole_and_alone() {
    use std::time::{Duration, Instant};
    let parent = out_dir("study-faults", "interrupted");
    let out = parent.join("study");
    assert!(turn_study(&out, 1, &[]).status.success());
    let (earlier, recording) = (results(&out), std::fs::read(out.join("watch.mcap")).unwrap());
    let mut child = Command::new(skyfleet_binary())
        .args(["montecarlo", TURN, "--samples", "2000", "--seed", "2", "--force", "--quiet", "--no-plots", "--threads", "2", "--out"])
        .arg(&out)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(60);
    while !part_below(&parent).is_some_and(|p| p.metadata().is_ok_and(|m| m.len() > 0)) {
        assert!(child.try_wait().unwrap().is_none(), "the study ended before it was signalled");
        assert!(Instant::now() < deadline, "no recording started under {}", parent.display());
        std::thread::sleep(Duration::from_millis(20));
    }
    // SAFETY: kill(2) on our own child's pid.
    assert_eq!(unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGINT) }, 0);
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(130), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(stderr.contains("no outcomes written") && stderr.contains(&format!("{} keeps its earlier results", out.display())), "{stderr}");
    assert_eq!((results(&out), std::fs::read(out.join("watch.mcap")).unwrap()), (earlier, recording), "seed 1's outcomes beside seed 1's recording");
    assert_eq!(seed_of(&out), 1);
    // The interrupted study's own recording is complete, in the folder the message names.
    let kept = stderr.split_whitespace().find(|w| w.ends_with("watch.mcap")).expect("the message names the recording");
    assert!(std::fs::read(kept).unwrap().starts_with(b"\x89MCAP0\r\n"), "{kept}");
}

/// The turn study with its heading-target dispersion replaced by altitudes of 19–19.5 km,
/// where the transport cannot trim at Mach 0.6.
fn untrimmable_study(folder: &Path) -> PathBuf {
    let aircraft = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/aircraft/");
    let text = std::fs::read_to_string(TURN).unwrap().replace("../aircraft/", aircraft).replace(
        "path = \"fleet[0].autopilot.schedule[1].at_s\"\ndistribution = \"uniform\"\nmin = 35.0\nmax = 45.0",
        "path = \"fleet[0].initial.altitude_m\"\ndistribution = \"uniform\"\nmin = 19000.0\nmax = 19500.0",
    );
    assert!(text.contains("19000.0"));
    let path = folder.join("untrimmable.toml");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn a_study_that_flies_no_sample_fails_with_one_line_and_writes_nothing() {
    let folder = out_dir("study-faults", "untrimmable");
    let scene = untrimmable_study(&folder);
    let out = folder.join("out");
    let output = skyfleet(&["montecarlo", scene.to_str().unwrap(), "--samples", "4", "--no-plots", "--out", out.to_str().unwrap()]);
    assert_input_error(&output, &[&format!("{}: none of the 4 samples could be flown (sample 0, trim_failed: cannot trim: no equilibrium: alpha = 0.399552 rad needed, beyond the model's validity", scene.display()), "no outcomes written"]);
    assert_eq!(names(&folder), ["untrimmable.toml"], "no folder, no temporary folder");
}

#[test]
fn check_rejects_a_tolerance_that_is_not_positive_and_finite_at_its_line() {
    let folder = out_dir("study-faults", "tolerance");
    let aircraft = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/aircraft/");
    let text = std::fs::read_to_string(TURN).unwrap().replace("../aircraft/", aircraft);
    let line = text.lines().position(|l| l == "tolerance = 0.5").expect("the turn study's tolerance") + 1;
    for (value, shown) in [("-1e308", "-1e308"), ("0.0", "0.0"), ("nan", "NaN"), ("inf", "inf"), ("-0.5", "-0.5")] {
        let path = folder.join("tolerance.toml");
        std::fs::write(&path, text.replace("tolerance = 0.5", &format!("tolerance = {value}"))).unwrap();
        let output = skyfleet(&["check", path.to_str().unwrap()]);
        let expected = format!("{}:{line}:13: monte_carlo.outcome[1].tolerance: tolerance = {shown} must be a positive finite number", path.display());
        assert_input_error(&output, &[&expected]);
    }
}

/// The turn study flown as shards 0/2 and 1/2 into `folder`/shard0 and shard1.
fn two_shards(folder: &Path) -> Vec<PathBuf> {
    let shards: Vec<PathBuf> = (0..2).map(|k| folder.join(format!("shard{k}"))).collect();
    for (k, shard) in shards.iter().enumerate() {
        let output = turn_study(shard, 1, &["--no-record", "--shard", &format!("{k}/2")]);
        assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    }
    shards
}

#[test]
fn merge_refuses_a_table_with_non_finite_cells_naming_file_line_and_column() {
    let folder = out_dir("study-faults", "merge");
    let shards = two_shards(&folder);
    let table = shards[1].join("outcomes.csv");
    let text = std::fs::read_to_string(&table).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let column = header.iter().position(|h| *h == "final_east_m").unwrap();
    for bad in ["inf", "NaN", "-inf", "1e999"] {
        let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
        let mut cells: Vec<&str> = lines[2].split(',').collect();
        cells[column] = bad;
        lines[2] = cells.join(",");
        std::fs::write(&table, lines.join("\n") + "\n").unwrap();
        let merged = folder.join("merged");
        let output = skyfleet(&["merge", shards[0].to_str().unwrap(), shards[1].to_str().unwrap(), "--out", merged.to_str().unwrap(), "--quiet"]);
        assert_input_error(&output, &[&format!("{}: line 3: column `final_east_m`: '{bad}' is not a finite number", table.display())]);
        assert!(!merged.exists(), "nothing merged");
    }
    std::fs::write(&table, &text).unwrap();
    skyfleet_ok(&["merge", shards[0].to_str().unwrap(), shards[1].to_str().unwrap(), "--out", folder.join("merged").to_str().unwrap(), "--quiet"]);
}

/// `merge` reads a shard's files bounded (issue #16, item 13): a named pipe in place of
/// `outcomes.csv` or `summary.json` is refused in one line without opening it (before, the
/// open blocked for ever), and nothing is merged.
#[test]
fn merge_refuses_a_named_pipe_in_a_shard_without_blocking() {
    let folder = out_dir("study-faults", "merge-fifo");
    let shards = two_shards(&folder);
    for name in ["outcomes.csv", "summary.json"] {
        let file = shards[1].join(name);
        let saved = std::fs::read(&file).unwrap();
        std::fs::remove_file(&file).unwrap();
        assert!(std::process::Command::new("mkfifo").arg(&file).status().expect("mkfifo runs").success());
        let merged = folder.join("merged");
        let args = ["merge", shards[0].to_str().unwrap(), shards[1].to_str().unwrap(), "--out", merged.to_str().unwrap(), "--quiet"];
        let output = common::skyfleet_within(std::time::Duration::from_secs(10), &args);
        assert_input_error(&output, &[&format!("{}: not a regular file (a named pipe)", file.display())]);
        assert!(!merged.exists(), "nothing merged");
        std::fs::remove_file(&file).unwrap();
        std::fs::write(&file, saved).unwrap();
    }
}

#[test]
fn check_reports_every_bad_file_on_its_own_line_and_fails_if_any_is_bad() {
    let folder = out_dir("study-faults", "check-many");
    let (syntax, unknown) = (folder.join("syntax.toml"), folder.join("unknown.toml"));
    std::fs::write(&syntax, "[simulation\n").unwrap();
    std::fs::write(&unknown, "colour = 1\n").unwrap();
    let output = skyfleet(&["check", syntax.to_str().unwrap(), "scenes/quickstart.toml", unknown.to_str().unwrap()]);
    let (stdout, stderr) = (String::from_utf8_lossy(&output.stdout), String::from_utf8_lossy(&output.stderr));
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    assert!(stdout.starts_with("scenes/quickstart.toml: ok ("), "{stdout}");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 3, "{stderr}");
    assert!(lines[0].starts_with(&format!("error: {}:1:", syntax.display())), "{stderr}");
    assert!(lines[1].starts_with(&format!("error: {}:1:1:", unknown.display())), "{stderr}");
    assert_eq!(lines[2], "error: 2 of 3 files are bad");
}
