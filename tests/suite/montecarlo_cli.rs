//! `skyfleet montecarlo` and `skyfleet merge` end to end on the shipped studies: each study
//! flies a small sample count from the command line and writes its files with the values its
//! flight must give; two shards merged by `skyfleet merge` equal one run byte for byte (fan
//! included); Ctrl-C leaves a complete recording and no outcomes; `check` validates a study's
//! section; a study in a log reports progress; the climb study's throughput yardstick is its
//! nominal flight and `bench --scene` times it beside the plain loop.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use mcap::read::{MessageStream, Summary};
use skyfleet::model::airspeed::{self, SpeedSpec};
use skyfleet::model::environment;

use crate::common;
use common::{assert_every_reader_accepts, assert_typescript_reader_accepts, out_dir, skyfleet_ok};

const SAMPLES: usize = 24;

/// Flies `scenes/studies/{study}.toml` with [`SAMPLES`] samples into a fresh folder.
fn fly(study: &str, extra: &[&str]) -> PathBuf {
    let out = out_dir("mc-cli", &format!("{study}{}", extra.join("").replace('/', "of")));
    let scene = format!("scenes/studies/{study}.toml");
    let samples = SAMPLES.to_string();
    let mut args = vec!["montecarlo", scene.as_str(), "--samples", samples.as_str(), "--threads", "2", "--out", out.to_str().unwrap()];
    args.extend_from_slice(extra);
    let stdout = skyfleet_ok(&args);
    if extra.is_empty() {
        assert!(stdout.contains(&format!("{SAMPLES} samples ({SAMPLES} flown)")), "{stdout}");
    }
    out
}

/// outcomes.csv as columns by name (empty cells are NaN), checking one row per sample.
fn columns(folder: &Path) -> HashMap<String, Vec<f64>> {
    let mut reader = csv::Reader::from_path(folder.join("outcomes.csv")).expect("outcomes.csv written");
    let header = reader.headers().expect("header").clone();
    assert_eq!(header.iter().take(2).collect::<Vec<_>>(), ["sample", "status"]);
    let rows: Vec<csv::StringRecord> = reader.records().collect::<Result<_, _>>().expect("well-formed CSV");
    assert_eq!(rows.len(), SAMPLES, "one row per sample");
    let value = |cell: &str| if cell.is_empty() { f64::NAN } else { cell.parse().unwrap_or(f64::NAN) };
    header.iter().enumerate().map(|(k, name)| (name.to_string(), rows.iter().map(|row| value(&row[k])).collect())).collect()
}

/// Flies a study with no options, checks its files ([`check_files`]) and returns its outcomes.
fn fly_and_check_files(study: &str) -> HashMap<String, Vec<f64>> {
    let folder = fly(study, &[]);
    let outcomes = columns(&folder);
    check_files(&folder, &outcomes);
    outcomes
}

fn all_within(values: &[f64], low: f64, high: f64, what: &str) {
    assert!(values.iter().all(|v| (low..=high).contains(v)), "{what} outside [{low}, {high}]: {values:?}");
}

/// summary.json (against the table it summarises), plots and the watch recording.
fn check_files(folder: &Path, outcomes: &HashMap<String, Vec<f64>>) {
    let summary: serde_json::Value = serde_json::from_slice(&std::fs::read(folder.join("summary.json")).unwrap()).expect("summary.json parses");
    assert_eq!((summary["samples"].as_u64(), summary["rows"].as_u64()), (Some(SAMPLES as u64), Some(SAMPLES as u64)));
    let statistics = summary["outcomes"].as_array().expect("outcome statistics");
    assert!(statistics.len() >= 5, "{summary}");
    for entry in statistics {
        let name = entry["name"].as_str().unwrap();
        let values: Vec<f64> = outcomes[name].iter().copied().filter(|v| v.is_finite()).collect();
        assert_eq!(entry["count"].as_u64(), Some(values.len() as u64), "{name} count");
        if values.is_empty() {
            continue;
        }
        let mean = values.iter().sum::<f64>() / values.len() as f64;
        let (low, high) = values.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| (l.min(*v), h.max(*v)));
        let close = |key: &str, value: f64| {
            let stated = entry[key].as_f64().unwrap();
            assert!((stated - value).abs() <= 1e-9 * value.abs().max(1.0), "{name} {key}: summary {stated}, table {value}");
        };
        close("mean", mean);
        close("min", low);
        close("max", high);
    }
    let plots: Vec<String> = std::fs::read_dir(folder.join("plots")).unwrap().flatten().map(|e| e.file_name().to_string_lossy().into_owned()).collect();
    for extension in [".png", ".svg"] {
        for fan in ["fan_altitude", "fan_airspeed"] {
            assert!(plots.contains(&format!("{fan}{extension}")), "{fan}{extension}: {plots:?}");
        }
        let histograms = plots.iter().filter(|p| p.starts_with("hist_") && p.ends_with(extension)).count();
        assert!(histograms >= 5, "{histograms} histograms {extension}: {plots:?}");
    }
    let recording = std::fs::read(folder.join("watch.mcap")).expect("watch.mcap written");
    assert_every_reader_accepts(&recording);
    assert_typescript_reader_accepts(&[&folder.join("watch.mcap")]);
    let index = Summary::read(&recording).expect("summary reads").expect("a finished file has a summary");
    assert!(!index.channels.is_empty());
    let messages = MessageStream::new(&recording).expect("starts with magic").map(|m| m.expect("message reads")).count();
    assert!(messages > 100, "{messages} messages");
}

#[test]
fn climb_study_captures_both_altitudes_at_the_climb_rate_limit() {
    let outcomes = fly_and_check_files("climb_10km_mc");
    // 8 → 9 km and 8 → 10 km at no more than 8 m/s take at least 125 s and 250 s; the
    // vertical-speed slew and the capture add a few seconds.
    all_within(&outcomes["time_to_9000_m_s"], 125.0, 140.0, "time to 9000 m");
    all_within(&outcomes["time_to_altitude_target_s"], 250.0, 300.0, "time to 10 000 m");
    all_within(&outcomes["final_altitude_m"], 9995.0, 10_005.0, "final altitude (the ±5 m promise)");
    all_within(&outcomes["fuel_used_kg"], 1.0, 1000.0, "fuel used");
    // Distance ∫V dt over 300 s at 130 m/s CAS: between the true airspeeds of that CAS at
    // 8 km and at 10 km (±1 % for the speed hold's transients).
    let tas_at = |altitude_m: f64| {
        let atmosphere = environment::evaluate(altitude_m, &Default::default()).atmosphere;
        airspeed::true_airspeed_mps(SpeedSpec::Cas(130.0), &atmosphere)
    };
    all_within(&outcomes["distance_flown_m"], 0.99 * 300.0 * tas_at(8000.0), 1.01 * 300.0 * tas_at(10_000.0), "distance flown");
    let heavier_is_slower = {
        let (mass, time) = (&outcomes["aircraft.bizjet.mass_kg"], &outcomes["time_to_altitude_target_s"]);
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        let (mass_mean, time_mean) = (mean(mass), mean(time));
        mass.iter().zip(time).map(|(m, t)| (m - mass_mean) * (t - time_mean)).sum::<f64>() > 0.0
    };
    assert!(heavier_is_slower, "heavier samples capture later");
}

#[test]
fn glide_study_lands_every_sample_at_its_glide_ratio() {
    let outcomes = fly_and_check_files("glide_drag_mc");
    let contact = &outcomes["ground_contact_time_s"];
    all_within(contact, 300.0, 450.0, "ground contact time");
    // The straight glide from 3000 m covers (L/D)·3000 m; the path is the ground distance.
    for (north, flown) in outcomes["final_north_m"].iter().zip(&outcomes["distance_flown_m"]) {
        assert!((12.0 * 3000.0..22.0 * 3000.0).contains(north), "range {north} m");
        assert!(flown >= north && flown / north < 1.01, "path {flown} m against range {north} m");
    }
}

#[test]
fn turn_study_rolls_out_on_the_new_heading() {
    let outcomes = fly_and_check_files("turn_timing_mc");
    all_within(&outcomes["final_heading_deg"], 89.5, 90.5, "final heading (the ±0.5° promise)");
    all_within(&outcomes["max_bank_deg"], 29.5, 30.0 + 1e-9, "largest bank (the 30° limit)");
    // Held at 30° of bank the load factor reaches 1/cos 30° = 1.1547.
    all_within(&outcomes["max_load_factor"], 1.15, 1.4, "largest load factor");
    let roll_in = &outcomes["fleet[0].autopilot.schedule[0].at_s"];
    let reached = &outcomes["time_to_heading_target_s"];
    assert!(roll_in.iter().zip(reached).all(|(start, end)| end > start), "the heading is reached after the roll-in");
}

#[test]
fn two_shards_merged_from_the_command_line_equal_one_run() {
    // The climb study's fan holds 200 samples: with 24 samples in two shards, the merged fan
    // must gather both shards' samples in index order.
    let whole = fly("climb_10km_mc", &["--no-record", "--quiet"]);
    let first = fly("climb_10km_mc", &["--shard", "0/2", "--no-plots", "--no-record", "--quiet"]);
    let second = fly("climb_10km_mc", &["--shard", "1/2", "--no-plots", "--no-record", "--quiet"]);
    let merged = out_dir("mc-cli", "merged");
    skyfleet_ok(&["merge", first.to_str().unwrap(), second.to_str().unwrap(), "--out", merged.to_str().unwrap(), "--quiet"]);
    let files = ["outcomes.csv", "summary.json", "fan.json", "plots/fan_altitude.svg", "plots/fan_airspeed.png", "plots/hist_fuel_used_kg.svg"];
    for file in files {
        let (one, two) = (std::fs::read(whole.join(file)).unwrap(), std::fs::read(merged.join(file)).unwrap());
        assert!(one == two, "{file} of the merged shards differs from the single run");
    }
    let rows = |folder: &Path| std::fs::read_to_string(folder.join("outcomes.csv")).unwrap().lines().count() - 1;
    assert_eq!((rows(&first), rows(&second)), (SAMPLES / 2, SAMPLES / 2));
    let fan: serde_json::Value = serde_json::from_slice(&std::fs::read(merged.join("fan.json")).unwrap()).unwrap();
    let samples: Vec<u64> = fan["samples"].as_array().unwrap().iter().map(|s| s.as_u64().unwrap()).collect();
    assert_eq!(samples, (0..SAMPLES as u64).collect::<Vec<_>>(), "every sample, in order");
}

#[test]
fn the_throughput_yardstick_flies_the_climb_studys_nominal_flight() {
    // climb_10km_fleet.toml is the study's nominal flight as a 10 000-aircraft fleet:
    // everything from [simulation] to the autopilot is the study's, but the count.
    let section = |path: &str| {
        let text = std::fs::read_to_string(path).unwrap();
        let start = text.find("[simulation]").expect("a [simulation] table");
        let end = text.find("[monte_carlo]").unwrap_or(text.len());
        text[start..end].trim().replace("count = 10000", "count = 1")
    };
    assert_eq!(section("scenes/studies/climb_10km_fleet.toml"), section("scenes/studies/climb_10km_mc.toml"));
    // `bench --scene` times the engine on that fleet, autopilots included.
    let stdout = skyfleet_ok(&["bench", "--scene", "scenes/studies/climb_10km_fleet.toml", "--steps", "20", "--threads", "2", "--json"]);
    let report: serde_json::Value = serde_json::from_str(&stdout).expect("one JSON object");
    assert_eq!((report["aircraft"].as_u64(), report["steps"].as_u64(), report["threads"].as_u64()), (Some(10_000), Some(20), Some(2)));
    assert_eq!((report["integrator"].as_str(), report["dt_s"].as_f64()), (Some("rk4"), Some(0.01)));
    let rate = report["aircraft_steps_per_s"].as_f64().unwrap();
    assert!(rate > 0.0 && (rate * report["ns_per_aircraft_step"].as_f64().unwrap() * 1e-9 - 1.0).abs() < 1e-9, "{report}");
    // Beside it, the plain loop flying the same aircraft and plans (a ratio, never asserted
    // as a speed); `--no-baseline` leaves it out.
    let plain = report["plain_aircraft_steps_per_s"].as_f64().expect("a plain-loop rate");
    assert!(plain > 0.0 && (report["ecs_over_plain"].as_f64().unwrap() - rate / plain).abs() < 1e-12, "{report}");
    // Each is the median of rounds that alternate which of the two runs first (the first
    // timed run of a process measured up to a fifth slower), each round a fresh fleet.
    let rounds = |key: &str| -> Vec<f64> {
        report[key].as_array().unwrap_or_else(|| panic!("{key} in {report}")).iter().map(|v| v.as_f64().unwrap()).collect()
    };
    let median = |mut values: Vec<f64>| {
        values.sort_by(f64::total_cmp);
        values[values.len() / 2]
    };
    assert_eq!(report["rounds"].as_u64(), Some(3), "{report}");
    let (engine_rounds, plain_rounds) = (rounds("aircraft_steps_per_s_rounds"), rounds("plain_aircraft_steps_per_s_rounds"));
    assert_eq!((engine_rounds.len(), plain_rounds.len()), (3, 3), "{report}");
    assert_eq!((median(engine_rounds), median(plain_rounds)), (rate, plain), "{report}");
    let alone = skyfleet_ok(&["bench", "--scene", "scenes/studies/climb_10km_fleet.toml", "--steps", "2", "--no-baseline", "--json"]);
    assert!(serde_json::from_str::<serde_json::Value>(&alone).unwrap()["plain_aircraft_steps_per_s"].is_null(), "{alone}");
    // The scene brings its own aircraft and step: the open-loop bench's options conflict.
    let output = Command::new(env!("CARGO_BIN_EXE_skyfleet"))
        .args(["bench", "--scene", "scenes/studies/climb_10km_fleet.toml", "--aircraft-file", "scenes/aircraft/bizjet.toml"])
        .output()
        .unwrap();
    assert!(!output.status.success() && String::from_utf8_lossy(&output.stderr).contains("cannot be used with"));
}

#[test]
fn an_interrupted_study_finishes_its_recording_and_writes_no_outcomes() {
    use skyfleet::record::inspect::inspect_bytes;
    use std::time::{Duration, Instant};
    let out = out_dir("mc-cli", "interrupted");
    let mut child = Command::new(env!("CARGO_BIN_EXE_skyfleet"))
        .args(["montecarlo", "scenes/studies/climb_10km_mc.toml", "--samples", "2000", "--threads", "2", "--quiet", "--out"])
        .arg(&out)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("skyfleet runs");
    // Signal once the recording has flushed a second of flight (the study flies 300 s). It is
    // written in the study's temporary folder beside `out` (`.NAME.part-…`), renamed at the end.
    let hidden = format!(".{}.part-", out.file_name().unwrap().to_string_lossy());
    let part = || -> Option<PathBuf> {
        let folder = std::fs::read_dir(out.parent()?).ok()?.flatten().find(|e| e.file_name().to_string_lossy().starts_with(&hidden))?;
        Some(folder.path().join("watch.mcap.part"))
    };
    let deadline = Instant::now() + Duration::from_secs(60);
    while !part().and_then(|p| std::fs::read(p).ok()).and_then(|bytes| inspect_bytes(&bytes).ok()).is_some_and(|i| i.duration_s() >= 1.0) {
        assert!(child.try_wait().unwrap().is_none(), "the study ended before it was signalled");
        assert!(Instant::now() < deadline, "nothing flushed to {:?}", part());
        std::thread::sleep(Duration::from_millis(20));
    }
    // SAFETY: kill(2) on our own child's pid.
    assert_eq!(unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGINT) }, 0);
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(130), "{stderr}");
    assert!(stderr.contains("interrupted at t =") && stderr.contains("no outcomes written"), "{stderr}");
    let recording = std::fs::read(out.join("watch.mcap")).expect("the recording was finished and renamed");
    assert!(part().is_none() && !out.join("watch.mcap.part").exists(), "the temporary folder became the study's folder");
    let info = inspect_bytes(&recording).expect("reads");
    assert!(info.duration_s() >= 1.0 && info.duration_s() < 299.0, "{} s recorded", info.duration_s());
    assert!(Summary::read(&recording).unwrap().is_some(), "a complete file with its summary");
    assert_every_reader_accepts(&recording);
    assert_typescript_reader_accepts(&[&out.join("watch.mcap")]);
    assert!(MessageStream::new(&recording).unwrap().all(|m| m.is_ok()));
    assert!(!out.join("outcomes.csv").exists() && !out.join("summary.json").exists(), "no outcomes of an unfinished study");
}

#[test]
fn check_validates_the_monte_carlo_section_of_a_study() {
    let studies = ["climb_10km_mc", "glide_drag_mc", "turn_timing_mc"].map(|s| format!("scenes/studies/{s}.toml"));
    let mut args = vec!["check"];
    args.extend(studies.iter().map(String::as_str));
    let stdout = skyfleet_ok(&args);
    assert_eq!(stdout.lines().filter(|line| line.contains(": ok (") && line.contains("; study: ")).count(), 3, "{stdout}");
    assert!(stdout.contains("climb_10km_mc.toml: ok (1 groups, 1 aircraft, 30000 steps of 0.01 s; study: 10000 samples, 4 dispersions)"), "{stdout}");
    // A misspelt dispersion path is found by check, with its position, before any flying.
    let aircraft = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/aircraft/bizjet.toml");
    let text = std::fs::read_to_string("scenes/studies/climb_10km_mc.toml").unwrap();
    let bad = text.replace("../aircraft/bizjet.toml", aircraft).replace("\"aircraft.bizjet.mass_kg\"", "\"aircraft.bizjet.mass_kgg\"");
    let folder = out_dir("mc-cli", "check");
    std::fs::create_dir_all(&folder).unwrap();
    let path = folder.join("bad_study.toml");
    std::fs::write(&path, &bad).unwrap();
    let line = bad.lines().position(|l| l.contains("mass_kgg")).unwrap() + 1;
    let output = Command::new(env!("CARGO_BIN_EXE_skyfleet")).arg("check").arg(&path).output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    let expected = format!("{}:{line}:8: monte_carlo.dispersion[0].path: `aircraft.bizjet.mass_kgg`: no field `mass_kgg`", path.display());
    assert!(stderr.contains(&expected) && stderr.contains("mass_kg,"), "{stderr}");
}

#[test]
fn a_study_in_a_log_reports_progress_every_tenth_with_an_eta() {
    let run = |quiet: bool| {
        let out = out_dir("mc-cli", &format!("progress{quiet}"));
        let mut command = Command::new(env!("CARGO_BIN_EXE_skyfleet"));
        command.args(["montecarlo", "scenes/studies/turn_timing_mc.toml", "--samples", "24", "--no-plots", "--no-record", "--out"]).arg(&out);
        if quiet {
            command.arg("--quiet");
        }
        let output = command.output().unwrap();
        assert!(output.status.success());
        String::from_utf8_lossy(&output.stderr).lines().filter(|line| line.starts_with("progress:")).map(str::to_string).collect::<Vec<_>>()
    };
    // stderr is a pipe here, as in a batch job's log: one line per 10 % of the 12 000 steps.
    let lines = run(false);
    assert_eq!(lines.len(), 10, "{lines:?}");
    for (k, line) in lines.iter().enumerate() {
        let expected = format!("progress: {:>3}% ({}/12000 steps, × 24 samples, t = {}.00 s, ETA ", 10 * (k + 1), 1200 * (k + 1), 12 * (k + 1));
        assert!(line.starts_with(&expected) && line.ends_with(" s)"), "{line}");
    }
    assert!(run(true).is_empty(), "--quiet says nothing");
}

/// Every file of `folder` below it, sorted, as paths relative to it.
fn files_below(folder: &Path) -> Vec<PathBuf> {
    let mut files = Vec::new();
    for entry in std::fs::read_dir(folder).unwrap().flatten() {
        let path = entry.path();
        if path.is_dir() {
            files.extend(files_below(&path).into_iter().map(|p| Path::new(&entry.file_name()).join(p)));
        } else {
            files.push(PathBuf::from(entry.file_name()));
        }
    }
    files.sort();
    files
}

#[test]
fn shards_merged_from_the_command_line_equal_one_run_with_every_sampling_plan() {
    // The glide study has two requirements: the merged verdicts, intervals, sensitivity and
    // every plot (histograms, fans, convergence, requirements, scatters) must be the single run's.
    for plan in ["random", "sobol", "latin_hypercube"] {
        let whole = fly("glide_drag_mc", &["--sampling", plan, "--no-record", "--quiet"]);
        let first = fly("glide_drag_mc", &["--sampling", plan, "--shard", "0/2", "--no-plots", "--no-record", "--quiet"]);
        let second = fly("glide_drag_mc", &["--sampling", plan, "--shard", "1/2", "--no-plots", "--no-record", "--quiet"]);
        let merged = out_dir("mc-cli", &format!("merged-{plan}"));
        skyfleet_ok(&["merge", second.to_str().unwrap(), first.to_str().unwrap(), "--out", merged.to_str().unwrap(), "--quiet"]);
        let files = files_below(&whole);
        assert_eq!(files, files_below(&merged), "{plan}: the same files");
        for name in ["requirement_0.svg", "requirement_1.png", "convergence_final_north_m.svg", "scatter_ground_contact_time_s_vs_aircraft_transport_drag_zero_lift.png"] {
            assert!(files.contains(&Path::new("plots").join(name)), "{plan}: plots/{name} in {files:?}");
        }
        for file in &files {
            assert!(std::fs::read(whole.join(file)).unwrap() == std::fs::read(merged.join(file)).unwrap(), "{plan}: {} of the merged shards differs from the single run", file.display());
        }
        let summary: serde_json::Value = serde_json::from_slice(&std::fs::read(whole.join("summary.json")).unwrap()).unwrap();
        assert_eq!(summary["sampling"].as_str(), (plan != "random").then_some(plan), "{plan}");
        assert_eq!(summary["requirements"].as_array().map(Vec::len), Some(2));
        // Range and glide time follow the drag: C_D0 is the strongest input, ρ_s < −0.5.
        let ranking = &summary["sensitivity"][0];
        assert_eq!(ranking["outcome"].as_str(), Some("ground_contact_time_s"));
        assert_eq!(ranking["inputs"][0]["input"].as_str(), Some("aircraft.transport.drag.zero_lift"), "{ranking}");
        assert!(ranking["inputs"][0]["spearman"].as_f64().unwrap() < -0.5, "{ranking}");
    }
}

#[test]
fn a_requirement_not_shown_fails_the_run_with_exit_code_4_after_writing_its_files() {
    // 24 samples cannot show 99 % at 90 % confidence (a zero-failure demonstration needs 230).
    let out = out_dir("mc-cli", "fail-on-requirement");
    let args = ["montecarlo", "scenes/studies/glide_drag_mc.toml", "--samples", "24", "--sampling", "random", "--no-record", "--no-plots", "--out", out.to_str().unwrap()];
    let output = Command::new(env!("CARGO_BIN_EXE_skyfleet")).args(args).arg("--fail-on-requirement").output().unwrap();
    let (stdout, stderr) = (String::from_utf8_lossy(&output.stdout), String::from_utf8_lossy(&output.stderr));
    assert_eq!(output.status.code(), Some(4), "{stderr}");
    assert_eq!(stderr.lines().filter(|l| l.starts_with("error: ")).count(), 1, "{stderr}");
    let bound = 0.1f64.powf(1.0 / 24.0);
    assert!(stderr.contains(&format!("requirements not shown: `on the ground within 420 s` (lower bound {bound:.5} < 0.99)")), "{stderr}");
    let line = format!("FAIL  on the ground within 420 s: ground_contact_time_s ≤ 420 in 24 of 24 samples (p̂ = 1.0000); 90 % lower bound {bound:.5} < 0.99; a zero-failure demonstration needs 230 samples");
    assert!(stdout.contains(&line), "{stdout}");
    let summary: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("summary.json")).expect("written before failing")).unwrap();
    let verdict = &summary["requirements"][0];
    assert_eq!((verdict["met"].as_u64(), verdict["samples"].as_u64(), verdict["pass"].as_bool(), verdict["samples_needed"].as_u64()), (Some(24), Some(24), Some(false), Some(230)));
    assert!((verdict["lower_bound"].as_f64().unwrap() - 0.1f64.powf(1.0 / 24.0)).abs() < 1e-12, "{verdict}");
    // Without the option the same run succeeds; the verdict is only reported.
    let output = Command::new(env!("CARGO_BIN_EXE_skyfleet")).args(args).arg("--quiet").output().unwrap();
    assert_eq!(output.status.code(), Some(0));
    // A bad plan on the command line is an input error.
    let output = Command::new(env!("CARGO_BIN_EXE_skyfleet")).args(&args[..4]).args(["--sampling", "halton", "--out", out.to_str().unwrap()]).output().unwrap();
    assert_eq!(output.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&output.stderr).contains("--sampling `halton` is not a sampling plan (random, sobol, latin_hypercube)"));
}

/// The metadata record of a finished recording.
fn recording_metadata(bytes: &[u8]) -> std::collections::BTreeMap<String, String> {
    let summary = Summary::read(bytes).unwrap().expect("a finished recording");
    let index = summary.metadata_indexes.iter().find(|m| m.name == "skyfleet").expect("skyfleet metadata");
    mcap::read::metadata(bytes, index).unwrap().metadata
}

#[test]
fn a_watch_list_spanning_shards_merges_into_the_one_process_recording_byte_for_byte() {
    // Before: each shard recorded its watched samples under shard-local fleet ids with its own
    // fleet size as `aircraft`, and `merge` copied a recording only when one shard had it, so
    // the merged folder of this study had no watch.mcap at all.
    let dir = out_dir("mc-cli", "spanning-scene");
    let scene = dir.join("glide_watch_mc.toml");
    let transport = std::fs::canonicalize("scenes/aircraft/transport.toml").unwrap();
    let text = std::fs::read_to_string("scenes/studies/glide_drag_mc.toml").unwrap().replace("../aircraft/transport.toml", transport.to_str().unwrap()).replace("watch = [0, 1]", "watch = [7, 1, 4]");
    std::fs::write(&scene, text).unwrap();
    let fly_scene = |name: &str, extra: &[&str]| {
        let out = out_dir("mc-cli", name);
        let mut args = vec!["montecarlo", scene.to_str().unwrap(), "--samples", "9", "--threads", "2", "--no-plots", "--quiet", "--out", out.to_str().unwrap()];
        args.extend_from_slice(extra);
        skyfleet_ok(&args);
        out
    };
    let whole = fly_scene("spanning-whole", &[]);
    let shards: Vec<PathBuf> = (0..3).map(|k| fly_scene(&format!("spanning-{k}"), &["--shard", &format!("{k}/3")])).collect();
    let merged = out_dir("mc-cli", "spanning-merged");
    let mut args: Vec<&str> = vec!["merge"];
    args.extend(shards.iter().rev().map(|s| s.to_str().unwrap()));
    args.extend(["--out", merged.to_str().unwrap(), "--no-plots"]);
    let stdout = skyfleet_ok(&args);
    assert!(stdout.contains("watch.mcap: the watch list's recording, merged from 3 shards' recordings"), "{stdout}");

    let one = std::fs::read(whole.join("watch.mcap")).unwrap();
    let metadata = recording_metadata(&one);
    assert_eq!((metadata["aircraft"].as_str(), metadata["watch_list"].as_str()), ("9", "7,1,4"), "the study's size and sample ids");
    for shard in &shards {
        let part = std::fs::read(shard.join("watch.mcap")).unwrap();
        assert_eq!(recording_metadata(&part), metadata, "{}: every shard records the study's metadata", shard.display());
    }
    let messages = |bytes: &[u8]| -> Vec<(String, u32, u64, u64, Vec<u8>)> {
        MessageStream::new(bytes).unwrap().map(|m| m.unwrap()).map(|m| (m.channel.topic.clone(), m.sequence, m.log_time, m.publish_time, m.data.into_owned())).collect()
    };
    let merged_bytes = std::fs::read(merged.join("watch.mcap")).expect("the merged folder has the watch recording");
    let (expected, got) = (messages(&one), messages(&merged_bytes));
    assert!(expected.len() > 3 * 3 * 400, "{} messages", expected.len());
    assert_eq!(got.len(), expected.len());
    assert!(got == expected, "every message (topic, sequence, times, bytes) is the one-process run's");
    // The samples are named by sample index; each lands once (a ground_contact event each).
    for sample in [7, 1, 4] {
        assert!(expected.iter().any(|m| m.0 == format!("/aircraft/{sample:04}/state")), "sample {sample} has its topics");
    }
    let events: Vec<u32> = expected.iter().filter(|m| m.0 == "/events").map(|m| <skyfleet::record::schema::Event as prost::Message>::decode(m.4.as_slice()).unwrap().id).collect();
    assert_eq!(events.iter().filter(|&&id| id == 4).count(), 1, "{events:?}");
    assert!(events.iter().all(|id| [1, 4, 7].contains(id)), "only the watched samples' events: {events:?}");
    assert!(merged_bytes == one, "the merged watch.mcap is the one-process file byte for byte");
    for file in ["watch.foxglove-layout.json", "watch.rbl"] {
        assert!(std::fs::read(merged.join(file)).unwrap() == std::fs::read(whole.join(file)).unwrap(), "{file}");
    }
    assert_every_reader_accepts(&merged_bytes);
}
