//! A binary a user can carry (issue #17): the shipped aircraft built in and named
//! (`--aircraft transport`, `builtin = "transport"`, a fleet naming `transport`), `bench`
//! with its defaults from any folder, and `init DIR` writing examples that check, run and
//! fly a study from a folder outside the repository.

use crate::common;

use std::path::Path;
use std::process::{Command, Output};

use common::{assert_input_error, out_dir};

/// Runs `skyfleet ARGS` with `dir` as the current folder.
fn skyfleet_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_skyfleet")).current_dir(dir).args(args).output().expect("skyfleet runs")
}

#[track_caller]
fn stdout_ok(output: &Output) -> String {
    assert!(output.status.success(), "exit {:?}: {}", output.status.code(), String::from_utf8_lossy(&output.stderr));
    String::from_utf8_lossy(&output.stdout).into_owned()
}

fn json(output: &Output) -> serde_json::Value {
    serde_json::from_str(&stdout_ok(output)).expect("JSON")
}

#[test]
fn trim_and_linearize_take_a_built_in_aircraft_by_name_from_any_folder() {
    let dir = out_dir("carry", "by-name");
    let shipped = format!("{}/scenes/aircraft/transport.toml", env!("CARGO_MANIFEST_DIR"));
    let trim = |aircraft: &str| json(&skyfleet_in(&dir, &["trim", "--aircraft", aircraft, "--altitude", "5000", "--mach", "0.6", "--json"]));
    let by_name = trim("transport");
    let by_path = trim(&shipped);
    // The §6 trim, and bit for bit what the shipped file gives.
    assert!((by_name["alpha_rad"].as_f64().unwrap() - 0.0448622163).abs() < 1e-9, "{by_name}");
    assert_eq!(by_name["alpha_rad"], by_path["alpha_rad"]);
    assert_eq!(by_name["thrust_n"], by_path["thrust_n"]);
    assert_eq!(trim("builtin:transport")["alpha_rad"], by_path["alpha_rad"]);
    let bizjet = trim("bizjet");
    assert_ne!(bizjet["alpha_rad"], by_path["alpha_rad"]);
    let linear = json(&skyfleet_in(&dir, &["linearize", "--aircraft", "bizjet", "--altitude", "5000", "--mach", "0.6", "--json"]));
    assert!(linear.is_object(), "{linear}");
}

#[test]
fn a_file_of_that_name_wins_over_the_built_in() {
    let dir = out_dir("carry", "file-wins");
    let bizjet = std::fs::read_to_string(format!("{}/scenes/aircraft/bizjet.toml", env!("CARGO_MANIFEST_DIR"))).unwrap();
    std::fs::write(dir.join("transport"), bizjet).unwrap();
    let local = json(&skyfleet_in(&dir, &["trim", "--aircraft", "transport", "--altitude", "5000", "--mach", "0.6", "--json"]));
    let builtin = json(&skyfleet_in(&dir, &["trim", "--aircraft", "builtin:bizjet", "--altitude", "5000", "--mach", "0.6", "--json"]));
    assert_eq!(local["alpha_rad"], builtin["alpha_rad"]);
}

#[test]
fn an_aircraft_that_is_neither_a_file_nor_built_in_lists_the_built_in_names() {
    let dir = out_dir("carry", "unknown");
    let output = skyfleet_in(&dir, &["trim", "--aircraft", "jumbo", "--altitude", "5000", "--mach", "0.6"]);
    assert_input_error(&output, &[]);
    assert_eq!(
        String::from_utf8_lossy(&output.stderr).trim_end(),
        "error: jumbo: cannot read aircraft file: no such file, nor a built-in aircraft (built-in: transport, bizjet)"
    );
}

#[test]
fn an_invalid_aircraft_file_on_the_command_line_is_located() {
    let dir = out_dir("carry", "located");
    let text = std::fs::read_to_string(format!("{}/scenes/aircraft/transport.toml", env!("CARGO_MANIFEST_DIR"))).unwrap();
    std::fs::write(dir.join("heavy.toml"), text.replace("mass_kg = 40000.0", "mass_kg = -40000.0")).unwrap();
    let output = skyfleet_in(&dir, &["trim", "--aircraft", "heavy.toml", "--altitude", "5000", "--mach", "0.6"]);
    assert_input_error(&output, &[]);
    assert_eq!(
        String::from_utf8_lossy(&output.stderr).trim_end(),
        "error: heavy.toml:14:11: mass_kg = -40000 is outside the allowed range (0, 1000000] kg"
    );
}

#[test]
fn a_scene_flies_built_in_aircraft_without_any_aircraft_file() {
    let dir = out_dir("carry", "scene");
    let scene = "[simulation]\ndt_s = 0.01\nduration_s = 2.0\n\n\
        [aircraft.heavy]\nbuiltin = \"transport\"\noverrides = { mass_kg = 45000.0 }\n\n\
        [[fleet]]\naircraft = \"heavy\"\ncount = 2\ninitial = { altitude_m = 5000.0, mach = 0.6 }\n\n\
        [[fleet]]\naircraft = \"bizjet\"\ncount = 1\ninitial = { altitude_m = 6000.0, cas_mps = 150.0 }\n";
    std::fs::write(dir.join("mixed.toml"), scene).unwrap();
    let run = stdout_ok(&skyfleet_in(&dir, &["run", "mixed.toml", "--no-record", "--report", "report.json"]));
    assert!(run.contains("3 aircraft") || run.contains("aircraft"), "{run}");
    let report: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).unwrap()).unwrap();
    assert!(report.is_object());
}

#[test]
fn bench_runs_with_its_default_aircraft_outside_the_repository() {
    let dir = out_dir("carry", "bench");
    let bench = json(&skyfleet_in(&dir, &["bench", "--aircraft", "16", "--steps", "20", "--threads", "1", "--no-baseline", "--json"]));
    assert_eq!(bench["aircraft"].as_u64(), Some(16), "{bench}");
    let bizjet = skyfleet_in(&dir, &["bench", "--aircraft", "16", "--steps", "20", "--threads", "1", "--no-baseline", "--aircraft-file", "bizjet"]);
    stdout_ok(&bizjet);
}

/// `bench --record` times recorded runs against unrecorded ones (fleet 10 Hz, the first 16
/// aircraft at 50 Hz) and says what the recording cost: the file it left, its samples and
/// bytes per sample, and the writer thread's CPU (the simulation runs on the pool's workers).
#[test]
fn bench_record_reports_its_file_and_what_the_writer_cost() {
    let dir = out_dir("carry", "bench-record");
    let args = ["bench", "--aircraft", "64", "--steps", "200", "--threads", "2", "--no-baseline", "--json", "--record", "b.mcap"];
    let text = stdout_ok(&skyfleet_in(&dir, &args));
    let reports: Vec<serde_json::Value> = text.lines().map(|line| serde_json::from_str(line).expect("a JSON line")).collect();
    let recording = reports.last().expect("the recording's report");
    // 10 warm-up and 200 timed ticks: fleet samples at ticks 0, 10, …, 200, watch at 0, 2, …, 208.
    assert_eq!(recording["aircraft_samples"].as_u64(), Some(21 * 64 + 105 * 16), "{recording}");
    let bytes = std::fs::metadata(dir.join("b.mcap")).expect("the recording is left").len();
    assert_eq!(recording["bytes"].as_u64(), Some(bytes), "{recording}");
    let per_sample = recording["bytes_per_aircraft_sample"].as_f64().unwrap();
    assert!((20.0..400.0).contains(&per_sample), "{recording}");
    let writer_cpu_s = recording["writer_thread_cpu_s"].as_f64().unwrap();
    let recorded_s = recording["recorded_s"].as_f64().unwrap();
    assert!(writer_cpu_s > 0.0 && writer_cpu_s < recorded_s, "{recording}");
}

#[test]
fn init_writes_examples_that_check_run_and_fly_a_study_outside_the_repository() {
    let dir = out_dir("carry", "init");
    let init = stdout_ok(&skyfleet_in(&dir, &["init", "demo"]));
    assert!(init.starts_with("wrote 7 files to demo:"), "{init}");
    let mut scenes: Vec<String> = std::fs::read_dir(dir.join("demo"))
        .unwrap()
        .flatten()
        .map(|entry| entry.file_name().to_string_lossy().into_owned())
        .filter(|name| name.ends_with(".toml"))
        .map(|name| format!("demo/{name}"))
        .collect();
    scenes.sort();
    assert_eq!(scenes, ["demo/glide.toml", "demo/level_turn.toml", "demo/phugoid.toml", "demo/quickstart.toml", "demo/turn_timing_mc.toml"]);
    let mut check = vec!["check"];
    check.extend(scenes.iter().map(String::as_str));
    stdout_ok(&skyfleet_in(&dir, &check));
    stdout_ok(&skyfleet_in(&dir, &["run", "demo/quickstart.toml", "--duration", "1", "--out", "quick.mcap"]));
    assert!(dir.join("quick.mcap").metadata().unwrap().len() > 1000);
    assert!(dir.join("quick.foxglove-layout.json").is_file());
    let study = skyfleet_in(&dir, &["montecarlo", "demo/turn_timing_mc.toml", "--samples", "2", "--no-plots", "--quiet", "--out", "turn"]);
    stdout_ok(&study);
    let outcomes = std::fs::read_to_string(dir.join("turn/outcomes.csv")).unwrap();
    assert_eq!(outcomes.lines().count(), 3, "{outcomes}");
}

#[test]
fn init_refuses_a_non_empty_folder_and_force_never_overwrites() {
    let dir = out_dir("carry", "init-force");
    std::fs::create_dir_all(dir.join("demo")).unwrap();
    std::fs::write(dir.join("demo/phugoid.toml"), "mine").unwrap();
    let refused = skyfleet_in(&dir, &["init", "demo"]);
    assert_input_error(&refused, &["demo: the folder is not empty; use --force"]);
    assert_eq!(std::fs::read_dir(dir.join("demo")).unwrap().count(), 1);
    let forced = stdout_ok(&skyfleet_in(&dir, &["init", "demo", "--force"]));
    assert!(forced.starts_with("wrote 6 files to demo:") && forced.contains("phugoid.toml (exists: kept, not overwritten)"), "{forced}");
    assert_eq!(std::fs::read_to_string(dir.join("demo/phugoid.toml")).unwrap(), "mine");
    assert!(dir.join("demo/aircraft/transport.toml").is_file());
}

#[test]
fn the_study_table_fits_120_columns_and_shows_a_constant_outcome_as_constant() {
    let dir = out_dir("carry", "table");
    let shipped = std::fs::read_to_string(format!("{}/scenes/studies/turn_timing_mc.toml", env!("CARGO_MANIFEST_DIR"))).unwrap();
    // The turn study, 50 s long: the Mach 0.6 it starts on is held, so the time to reach that
    // airspeed target is 0 s in every sample, while the north position varies with the roll-in.
    let study = shipped
        .replace("duration_s = 120.0", "duration_s = 50.0")
        .replace("\"../aircraft/transport.toml\"", &format!("\"{}/scenes/aircraft/transport.toml\"", env!("CARGO_MANIFEST_DIR")))
        .replace("outcomes = [\n", "outcomes = [\n    \"time_to_airspeed_target_s\",\n");
    std::fs::write(dir.join("turn.toml"), study).unwrap();
    let table = stdout_ok(&skyfleet_in(&dir, &["montecarlo", "turn.toml", "--samples", "4", "--no-plots", "--no-record", "--out", "turn"]));
    let widest = table.lines().map(|line| line.chars().count()).max().unwrap_or(0);
    assert!(widest <= 120, "{widest} columns:\n{table}");
    // A name longer than the 24-column name field has a line of its own, its values below.
    let lines: Vec<&str> = table.lines().collect();
    let at = lines.iter().position(|line| *line == "time_to_airspeed_target_s").unwrap_or_else(|| panic!("{table}"));
    let words: Vec<&str> = lines[at + 1].split_whitespace().collect();
    assert_eq!(words, ["4", "constant", "0.0"], "{table}");
    let north = table.lines().find(|line| line.starts_with("final_north_m")).unwrap_or_else(|| panic!("{table}"));
    assert_eq!(north.split_whitespace().count(), 9, "name, count, mean, std, min, p5, p50, p95, max: {north}");
}

#[test]
fn trim_text_prints_plain_numbers_with_degrees_and_linearize_prints_the_modes_first() {
    let dir = out_dir("carry", "text");
    let trim = stdout_ok(&skyfleet_in(&dir, &["trim", "--aircraft", "transport", "--altitude", "5000", "--mach", "0.6"]));
    let line = |name: &str| trim.lines().find(|l| l.split_whitespace().next() == Some(name)).unwrap_or_else(|| panic!("{trim}")).to_string();
    // The §6 trim: α = 0.0448622163 rad = 2.57041565°, δ_T = −0.00704650395 rad = −0.403734937°.
    assert_eq!(line("alpha_rad").split_whitespace().collect::<Vec<_>>(), ["alpha_rad", "0.0448622163", "(2.570416", "deg)"]);
    assert_eq!(line("tail_rad").split_whitespace().collect::<Vec<_>>(), ["tail_rad", "-0.00704650395", "(-0.4037349", "deg)"]);
    assert_eq!(line("thrust_n").split_whitespace().collect::<Vec<_>>(), ["thrust_n", "31824.3155"]);
    assert!(!trim.contains("e-") || line("residual_norm").contains("e-"), "only the residual in e-notation: {trim}");
    let linear = stdout_ok(&skyfleet_in(&dir, &["linearize", "--aircraft", "transport", "--altitude", "5000", "--mach", "0.6"]));
    assert!(linear.starts_with("system       mode"), "{linear}");
    assert!(linear.contains("phugoid                   -0.002269 ± 0.091810j   0.091838   0.024708  68.436499"), "{linear}");
    assert!(!linear.contains("A_lon"), "matrices only with --matrices: {linear}");
    let with = stdout_ok(&skyfleet_in(&dir, &["linearize", "--aircraft", "transport", "--altitude", "5000", "--mach", "0.6", "--matrices"]));
    assert!(with.starts_with("system       mode") && with.contains("\nA_lon "), "{with}");
}
