//! End-to-end: the `skyfleet` binary on every shipped scene, asserting physical outcomes.

use std::path::Path;
use std::process::Command;

use skyfleet::model::airspeed::{self, SpeedSpec};
use skyfleet::model::environment::{self, G0_MPS2};
use skyfleet::model::State;
use skyfleet::trim::newton::{NewtonSettings, NewtonStop, solve};
use skyfleet::trim::TrimRequest;
use crate::common;
use common::{out_dir, transport};

const SCENES: [&str; 8] = ["quickstart", "doublet", "phugoid", "level_turn", "climb_10km", "glide", "aileron_roll", "fleet_100k"];

/// Runs a scene; returns (report JSON, trace rows as (t, column name → value)).
fn run_scene(name: &str, extra: &[&str]) -> (serde_json::Value, Vec<Vec<(String, f64)>>) {
    let dir = out_dir("e2e", name);
    let report = dir.join("report.json");
    let trace = dir.join("trace.csv");
    let output = Command::new(env!("CARGO_BIN_EXE_skyfleet"))
        .args(["run", &format!("scenes/{name}.toml"), "--quiet", "--no-record"])
        .arg("--report")
        .arg(&report)
        .arg("--trace")
        .arg(&trace)
        .args(extra)
        .output()
        .expect("binary runs");
    assert!(output.status.success(), "{name}: {}", String::from_utf8_lossy(&output.stderr));
    let report: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&report).expect("report")).expect("json");
    (report, read_trace(&trace))
}

fn read_trace(path: &Path) -> Vec<Vec<(String, f64)>> {
    let text = std::fs::read_to_string(path).expect("trace");
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().expect("header").split(',').map(str::to_string).collect();
    lines
        .map(|line| header.iter().zip(line.split(',')).filter_map(|(name, cell)| cell.parse().ok().map(|v| (name.clone(), v))).collect())
        .collect()
}

fn column(rows: &[Vec<(String, f64)>], name: &str) -> Vec<(f64, f64)> {
    let value = |row: &Vec<(String, f64)>, key: &str| row.iter().find(|(n, _)| n == key).map(|(_, v)| *v).expect("column");
    rows.iter().map(|row| (value(row, "t_s"), value(row, name))).collect()
}

fn final_state(report: &serde_json::Value, key: &str) -> f64 {
    report["final"][0]["state"][key].as_f64().expect("final state value")
}

/// Times at which `series` − `level` changes sign (linear interpolation), after `from_s`.
fn crossings(series: &[(f64, f64)], level: f64, from_s: f64) -> Vec<f64> {
    series
        .windows(2)
        .filter(|w| w[0].0 >= from_s && (w[0].1 - level) * (w[1].1 - level) < 0.0)
        .map(|w| w[0].0 + (w[1].0 - w[0].0) * (level - w[0].1) / (w[1].1 - w[0].1))
        .collect()
}

/// Mean period from successive zero crossings (two per period).
fn mean_period(times: &[f64]) -> f64 {
    2.0 * (times[times.len() - 1] - times[0]) / (times.len() - 1) as f64
}

#[test]
fn every_shipped_scene_checks() {
    let paths: Vec<String> = SCENES.iter().map(|name| format!("scenes/{name}.toml")).collect();
    let output = Command::new(env!("CARGO_BIN_EXE_skyfleet")).arg("check").args(&paths).output().expect("runs");
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert_eq!(stdout.lines().filter(|l| l.contains(": ok (")).count(), SCENES.len(), "{stdout}");
    for scene in std::fs::read_dir("scenes").unwrap().flatten() {
        let name = scene.file_name().to_string_lossy().into_owned();
        if name.ends_with(".toml") {
            assert!(SCENES.contains(&name.trim_end_matches(".toml")), "{name} is shipped but not tested here");
        }
    }
}

#[test]
fn doublet_rings_at_the_short_period_frequency() {
    let (_, trace) = run_scene("doublet", &[]);
    let q = column(&trace, "pitch_rate_radps");
    // After the doublet (ends at 4 s) q oscillates about 0 with ω_d = 1.046339 rad/s (§7).
    // ζ = 0.545 leaves two zero crossings before the slow modes' q (~1e-3 rad/s) takes
    // over; they are half a damped period apart. The phugoid's small q shifts the second
    // one, hence 6 %.
    let times = crossings(&q, 0.0, 4.5);
    assert!(times.len() >= 2, "too few crossings: {times:?}");
    let half_period = times[1] - times[0];
    let expected = std::f64::consts::PI / 1.046339;
    assert!((half_period / expected - 1.0).abs() < 0.06, "half period {half_period} vs {expected}");
    // ζ = 0.545: by 14 s the motion has died to a small fraction of its peak.
    let peak = q.iter().map(|(_, v)| v.abs()).fold(0.0, f64::max);
    let late = q.iter().filter(|(t, _)| *t > 14.0).map(|(_, v)| v.abs()).fold(0.0, f64::max);
    assert!(late < 0.01 * peak, "late {late} peak {peak}");
}

#[test]
fn phugoid_period_matches_the_linear_model() {
    let (_, trace) = run_scene("phugoid", &[]);
    let speed = column(&trace, "airspeed_mps");
    let trim_speed = speed[0].1;
    let times = crossings(&speed, trim_speed, 20.0);
    assert!(times.len() >= 6, "{times:?}");
    let period = mean_period(&times[..6]);
    // §7: phugoid −0.002269 ± 0.091810j → T = 68.4365 s.
    assert!((period / 68.4365 - 1.0).abs() < 0.02, "phugoid period {period}");
}

#[test]
fn level_turn_heading_rate_is_g_tan_phi_over_v() {
    let (report, _) = run_scene("level_turn", &[]);
    let v = final_state(&report, "airspeed_mps");
    let expected_rate = G0_MPS2 * 30f64.to_radians().tan() / v;
    let observed_rate = final_state(&report, "heading_rad") / 120.0;
    assert!((observed_rate / expected_rate - 1.0).abs() < 1e-7, "{observed_rate} vs {expected_rate}");
    assert!((final_state(&report, "altitude_m") - 5000.0).abs() < 1e-5);
}

#[test]
fn climb_reaches_10_km_and_turns_onto_090_within_the_autopilot_promise() {
    let (report, trace) = run_scene("climb_10km", &[]);
    let altitude = final_state(&report, "altitude_m");
    assert!((altitude - 10_000.0).abs() < 5.0, "altitude {altitude}");
    let heading = final_state(&report, "heading_rad").to_degrees();
    assert!((heading - 90.0).abs() < 0.5, "heading {heading}");
    let atmosphere = environment::evaluate(altitude, &Default::default()).atmosphere;
    let cas = airspeed::airspeeds(final_state(&report, "airspeed_mps"), &atmosphere).calibrated_airspeed_mps;
    assert!((cas - 130.0).abs() < 1.0, "CAS {cas}");
    // The climb keeps to the commanded 8 m/s within the loop's 10 % transient overshoot.
    let h = column(&trace, "altitude_m");
    let max_rate = h.windows(2).map(|w| (w[1].1 - w[0].1) / (w[1].0 - w[0].0)).fold(0.0, f64::max);
    assert!(max_rate < 8.8, "max climb rate {max_rate}");
    assert_eq!(report["event_counts"]["ground_contact"], 0);
}

#[test]
fn idle_glide_reaches_the_ground_when_the_glide_ratio_says() {
    let (report, _) = run_scene("glide", &[]);
    assert_eq!(report["event_counts"]["ground_contact"], 1);
    let contact_s = report["final"][0]["status_time_s"].as_f64().unwrap();
    // Quasi-steady prediction: the controls stay at their initial values (tail fixed, idle
    // fuel), so at each height the aircraft is near the equilibrium glide with that tail
    // (unknowns α, γ2, V with V̇ = γ̇2 = q̇ = 0). Descending into denser air it slows, and that
    // kinetic energy is spent too, so integrate the energy height E = h + V²/2g against its
    // rate V(D − N)/(m g) (§8-I2): t = ∫ dE / Ė, trapezoidal over 250 m steps.
    let model = transport();
    let (start_state, start_controls) =
        skyfleet::scene::build::idle_glide(&model, TrimRequest::level(3000.0, SpeedSpec::Eas(120.0))).unwrap();
    let equilibrium = |h: f64| {
        let state = |z: &[f64; 3]| State { alpha_rad: z[0], flight_path_rad: z[1], airspeed_mps: z[2], altitude_m: h, ..start_state };
        let residual = |z: &[f64; 3]| {
            let d = model.derivative(&state(z), &start_controls);
            [d.airspeed_mps, 100.0 * d.flight_path_rad, 100.0 * d.pitch_rate_radps]
        };
        let settings = NewtonSettings {
            difference_steps: [1e-7, 1e-7, 1e-5],
            max_steps: [0.05, 0.05, 20.0],
            lower_bounds: [-0.3, -0.5, 30.0],
            upper_bounds: [0.3, 0.5, 330.0],
            residual_tolerance: 1e-10,
            max_iterations: 60,
        };
        let z = solve(residual, [start_state.alpha_rad, start_state.flight_path_rad, start_state.airspeed_mps], &settings);
        assert_eq!(z.stop, NewtonStop::Converged, "glide equilibrium at {h} m: {z:?}");
        let glide = state(&z.unknowns);
        let v = model.physics(&glide, &start_controls).interface;
        let energy_height = h + glide.airspeed_mps.powi(2) / (2.0 * G0_MPS2);
        let energy_rate = glide.airspeed_mps * (v.drag_n - v.thrust_n) / (model.motion.mass_kg * G0_MPS2);
        (energy_height, energy_rate)
    };
    let points: Vec<(f64, f64)> = (0..=12).map(|i| equilibrium(250.0 * i as f64)).collect();
    let predicted: f64 = points.windows(2).map(|w| (w[1].0 - w[0].0) * 0.5 * (1.0 / w[0].1 + 1.0 / w[1].1)).sum();
    // The start sits on the 3000 m equilibrium; the integral starts there too.
    assert!((contact_s / predicted - 1.0).abs() < 0.01, "contact at {contact_s} s, predicted {predicted} s");
    assert_eq!(final_state(&report, "altitude_m"), 0.0);
}

#[test]
fn aileron_roll_reaches_the_steady_roll_rate_and_rolls_a_full_turn() {
    let (report, trace) = run_scene("aileron_roll", &[]);
    let p = column(&trace, "roll_rate_radps");
    let speed = column(&trace, "airspeed_mps");
    let peak = p.iter().map(|(_, v)| *v).fold(f64::MIN, f64::max);
    // §5.9/§8-I11: p′_ss = α_δ δ_A ΔI1/I2(1) = 0.0770483608 for 10° (δ_A < 0 rolls right,
    // p > 0), independent of V and Q; p = 2V p′/b. The aircraft speeds up while inverted, so
    // compare the reduced rate p b/(2V) at its peak.
    let span_m = (8.0f64 * 95.0).sqrt();
    let reduced_peak = p.iter().zip(&speed).map(|((_, p), (_, v))| p * span_m / (2.0 * v)).fold(f64::MIN, f64::max);
    assert!((reduced_peak / 0.0770483608 - 1.0).abs() < 0.005, "peak reduced roll rate {reduced_peak}");
    let bank = final_state(&report, "bank_rad");
    assert!((bank - 2.0 * std::f64::consts::PI).abs() < 0.1, "bank after the roll {bank}");
    // One time constant after the pulse (t = 6.845 + 0.295 s) the rate is down to ~1/e.
    let after = p.iter().find(|(t, _)| *t >= 6.845 + 0.2947).map(|(_, v)| *v).unwrap();
    assert!((after / peak - (-1f64).exp()).abs() < 0.03, "decay {}", after / peak);
}

#[test]
fn hundred_thousand_aircraft_fly_without_events() {
    let (report, _) = run_scene("fleet_100k", &["--duration", "0.05"]);
    assert_eq!(report["aircraft"], 100_000);
    assert_eq!(report["steps"], 5);
    assert!(report["event_counts"].as_object().unwrap().values().all(|v| v == 0));
}

#[test]
fn quickstart_writes_its_recording() {
    let dir = out_dir("e2e", "quickstart-mcap");
    let file = dir.join("quickstart.mcap");
    let output = Command::new(env!("CARGO_BIN_EXE_skyfleet"))
        .args(["run", "scenes/quickstart.toml", "--quiet", "--duration", "5", "--out"])
        .arg(&file)
        .output()
        .expect("runs");
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    assert!(file.exists() && !skyfleet::record::part_path(&file).exists());
    let inspect = Command::new(env!("CARGO_BIN_EXE_skyfleet")).arg("inspect").arg(&file).output().expect("runs");
    let text = String::from_utf8_lossy(&inspect.stdout);
    assert!(text.contains("complete") && text.contains("/fleet/state"), "{text}");
}

#[test]
fn run_overrides_are_validated() {
    let output = Command::new(env!("CARGO_BIN_EXE_skyfleet"))
        .args(["run", "scenes/doublet.toml", "--no-record", "--duration", "0.015"])
        .output()
        .expect("runs");
    assert_eq!(output.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(stderr.trim(), "error: --duration 0.015 s is not a whole number (≥ 1) of steps of dt_s = 0.01 s within (0, 1e7] s");
}
