//! #16 item 4: the model's domain produces events. Leaving it (V ≤ 0, above the 20 km
//! ceiling, Mach ≥ 1) stops that aircraft with its reason while the rest fly on; |α| beyond
//! 0.3 rad and Mach beyond 0.85 are warnings. The reproductions of the issue, as run by the
//! binary (report JSON) and by the engine (event log).

use std::path::{Path, PathBuf};

use skyfleet::model::environment;
use skyfleet::model::{Controls, State};
use skyfleet::step::FlightStatus;
use skyfleet::systems::{EventKind, Fleet, FleetConfig};
use skyfleet::trim::closed_form_level_trim;
use skyfleet::model::airspeed::SpeedSpec;
use crate::common;
use common::{out_dir, skyfleet, skyfleet_ok, transport};

const TRANSPORT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/aircraft/transport.toml");

/// A scene of the given `[[fleet]]` groups (TOML), 0.01 s steps for `duration_s`.
fn scene(dir: &Path, duration_s: f64, groups: &str) -> PathBuf {
    let path = dir.join("scene.toml");
    let text = format!("[simulation]\ndt_s = 0.01\nduration_s = {duration_s:?}\n\n[aircraft.transport]\nfile = \"{TRANSPORT}\"\n\n{groups}");
    std::fs::write(&path, text).expect("scene written");
    path
}

/// Runs a scene unrecorded; returns its report.
fn report_of(dir: &Path, scene: &Path) -> serde_json::Value {
    let report = dir.join("report.json");
    let args = ["run", scene.to_str().unwrap(), "--quiet", "--no-record", "--report", report.to_str().unwrap()];
    skyfleet_ok(&args);
    serde_json::from_str(&std::fs::read_to_string(report).expect("report")).expect("json")
}

/// (aircraft, kind, time) of every event of a report.
fn events(report: &serde_json::Value) -> Vec<(u64, String, f64)> {
    report["events"]
        .as_array()
        .expect("events")
        .iter()
        .map(|e| (e["aircraft"].as_u64().unwrap(), e["kind"].as_str().unwrap().to_string(), e["time_s"].as_f64().unwrap()))
        .collect()
}

/// The untrimmed stall (TAS 60 m/s, γ 30°, α 20°, idle) with the tail at its −20°
/// limit (−40° is an input error now: tests/malformed_scenes/50_…): α leaves 0.3 rad in the
/// first step and the warning says so; V falls towards 0 without reaching it.
#[test]
fn an_untrimmed_stall_warns_that_alpha_is_beyond_validity() {
    let dir = out_dir("validity", "stall");
    let stall = "[[fleet]]\naircraft = \"transport\"\ncount = 1\ninitial = { altitude_m = 5000.0, tas_mps = 60.0, flight_path_deg = 30.0, trim = false, alpha_deg = 20.0, tail_deg = -20.0, fuel_demand = 0.135 }\n";
    let report = report_of(&dir, &scene(&dir, 60.0, stall));
    let events = events(&report);
    assert_eq!(events.len(), 1, "{events:?}");
    let (aircraft, kind, time_s) = &events[0];
    assert_eq!((*aircraft, kind.as_str()), (0, "alpha_beyond_validity"));
    assert!((time_s - 0.01).abs() < 1e-9, "α = 20° = 0.349 rad is beyond 0.3 rad after the first step: {time_s}");
    assert_eq!(report["event_counts"]["alpha_beyond_validity"], 1);
}

/// A zoom climb through 20 km stops at the ceiling (status `above_ceiling`, the crossing time
/// interpolated within the step, frozen below the ceiling); the cruising aircraft flies on.
#[test]
fn above_the_ceiling_stops_the_aircraft_and_the_rest_fly_on() {
    let dir = out_dir("validity", "ceiling");
    let groups = "[[fleet]]\naircraft = \"transport\"\ncount = 1\ninitial = { altitude_m = 5000.0, mach = 0.6 }\n\n\
        [[fleet]]\naircraft = \"transport\"\ncount = 1\ninitial = { altitude_m = 19900.0, tas_mps = 250.0, flight_path_deg = 20.0, trim = false, alpha_deg = 2.0, tail_deg = 0.0, fuel_demand = 1.0, east_m = 2000.0 }\n";
    let report = report_of(&dir, &scene(&dir, 10.0, groups));
    let ceiling_m = environment::geometric_from_geopotential_m(environment::MAX_GEOPOTENTIAL_M);
    let zoom = &report["final"][1];
    assert_eq!(zoom["status"], "above_ceiling");
    let stopped_s = zoom["status_time_s"].as_f64().unwrap();
    // V sin γ2 ≈ 85 m/s from 19 900 m to 20 063.1 m: about 2.09 s.
    assert!((2.0..2.2).contains(&stopped_s), "stopped at {stopped_s} s");
    let frozen_h = zoom["state"]["altitude_m"].as_f64().unwrap();
    assert!(frozen_h <= ceiling_m && frozen_h > ceiling_m - 1.0, "frozen at h = {frozen_h} m, ceiling {ceiling_m} m");
    assert_eq!(events(&report), vec![(1, "above_ceiling".to_string(), stopped_s)]);
    assert_eq!(report["final"][0]["status"], "flying");
    assert_eq!(report["steps"], 1000, "the fleet flew the whole run");
}

/// A state out of the steep climb at low speed: V falls through 0 within a second.
fn tail_slide() -> State {
    let (cruise, _) = cruise();
    State { airspeed_mps: 10.0, flight_path_rad: 1.5, alpha_rad: 0.0, engine_speed: 0.325, ..cruise }
}

fn cruise() -> (State, Controls) {
    let point = closed_form_level_trim(&transport(), 5000.0, SpeedSpec::Mach(0.6)).expect("§6 trim");
    (point.state, point.controls)
}

/// V ≤ 0 stops the aircraft (it flew on with negative V before): status
/// `AirspeedNotPositive` at the interpolated time V reached 0, frozen at its last V > 0,
/// one event; the aircraft beside it flies on.
#[test]
fn airspeed_through_zero_stops_the_aircraft_at_the_crossing() {
    let (cruise, controls) = cruise();
    let idle = Controls { fuel_demand: 0.135, ..controls };
    let mut fleet = Fleet::new(FleetConfig { dt_s: 0.01, ..FleetConfig::default() }).expect("fleet");
    let model = fleet.add_model(transport());
    fleet.spawn([(model, tail_slide(), idle), (model, cruise, controls)]);
    fleet.run(300);
    let states = fleet.states();
    let (_, slid, health) = states[0];
    assert_eq!(health.status, FlightStatus::AirspeedNotPositive, "{slid:?}");
    // Frozen at the last state with V > 0: within one step of zero (|V̇| dt ≈ 0.7 m/s here).
    assert!(slid.airspeed_mps > 0.0 && slid.airspeed_mps < 1.0, "frozen at its last V > 0: {}", slid.airspeed_mps);
    // V̇ ≈ −g sin γ2 − D/m ≈ −9.9 m/s² from 10 m/s: about 1.0 s.
    assert!((0.9..1.1).contains(&health.status_time_s), "stopped at {} s", health.status_time_s);
    assert_eq!(states[1].2.status, FlightStatus::Flying);
    let kinds: Vec<_> = fleet.events().iter().filter(|e| e.aircraft.0 == 0).map(|e| (e.kind, e.time_s)).collect();
    assert!(kinds.contains(&(EventKind::AirspeedNotPositive, health.status_time_s)), "{kinds:?}");
    assert!(EventKind::AirspeedNotPositive.stops_aircraft() && !EventKind::AlphaBeyondValidity.stops_aircraft());
}

/// The heavy aircraft: 10⁶ kg on the transport's wing reached α = 0.84 rad silently.
/// Loaded to the validation's wing-loading limit and started well below its flying speed
/// (60 m/s, the light cruise's α and controls), it sinks with α rising past 0.3 rad; the
/// warning gives the time. (From the light cruise's 192 m/s it only dives, α ≈ 0.06.)
#[test]
fn a_heavy_aircraft_warns_when_alpha_leaves_the_linear_range() {
    let (cruise, controls) = cruise();
    let mut definition = common::transport_definition();
    // The heaviest the aircraft validation accepts (wing loading ≤ 2000 kg/m²; the issue's
    // 10⁶ kg is now rejected at load).
    definition.mass_kg = 1990.0 * definition.wing.area_m2;
    let heavy = common::model_of(&definition);
    let mut fleet = Fleet::new(FleetConfig { dt_s: 0.01, ..FleetConfig::default() }).expect("fleet");
    let model = fleet.add_model(heavy);
    fleet.spawn([(model, State { airspeed_mps: 60.0, ..cruise }, controls)]);
    fleet.run(6000);
    let alpha = fleet.events().iter().find(|e| e.kind == EventKind::AlphaBeyondValidity).map(|e| (e.time_s, e.state.alpha_rad));
    let (time_s, alpha_rad) = alpha.expect("the α warning is logged");
    assert!(alpha_rad > 0.3 && alpha_rad < 0.31, "logged at the step α passed 0.3 rad: {alpha_rad}");
    // γ̇ ≈ −g/V ≈ −0.16 rad/s drives α̇ = q − γ̇ up from 0.06 rad: a couple of seconds.
    assert!(time_s > 1.0 && time_s < 4.0, "{time_s}");
}

/// `skyfleet check` rejects the issue's −40° tail (beyond the transport's ±20°) at its key.
#[test]
fn an_initial_deflection_beyond_the_aircraft_limits_is_an_input_error() {
    let dir = out_dir("validity", "deflection");
    let group = "[[fleet]]\naircraft = \"transport\"\ncount = 1\ninitial = { altitude_m = 5000.0, tas_mps = 60.0, trim = false, alpha_deg = 2.0, tail_deg = -40.0, fuel_demand = 0.135 }\n";
    let path = scene(&dir, 1.0, group);
    let output = skyfleet(&["check", path.to_str().unwrap()]);
    common::assert_input_error(&output, &["scene.toml:11:", "fleet[0].initial.tail_deg = -40", "[-20, 20] deg"]);
}
