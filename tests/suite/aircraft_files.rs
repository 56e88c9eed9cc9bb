//! Invalid aircraft definitions and the exact error each produces (`AircraftError`'s
//! Display). Every malformed file is the shipped scenes/aircraft/transport.toml with exactly
//! one textual change, so each case tests one rule. The shipped files themselves must load
//! and give a finite derivative.

use std::path::{Path, PathBuf};

use skyfleet::model::{AircraftDefinition, AircraftError, Controls, FlightModel, State};

const ORIGIN: &str = "transport.toml";

fn scenes_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes/aircraft")
}

fn transport_text() -> String {
    std::fs::read_to_string(scenes_dir().join("transport.toml")).expect("transport.toml readable")
}

/// The transport file with `old` (which must occur exactly once, as a whole line) replaced
/// by `new` (an empty `new` removes the line).
fn edited(old: &str, new: &str) -> String {
    let text = transport_text();
    let hits = text.lines().filter(|line| *line == old).count();
    assert_eq!(hits, 1, "line {old:?} must occur exactly once in transport.toml");
    text.lines()
        .filter_map(|line| if line == old { (!new.is_empty()).then_some(new) } else { Some(line) })
        .collect::<Vec<_>>()
        .join("\n")
        + "\n"
}

/// The transport file with `old` (a whole line inside `[section]`) replaced by `new`.
fn edited_in_section(section: &str, old: &str, new: &str) -> String {
    let text = transport_text();
    let mut current = String::new();
    let mut hits = 0;
    let lines: Vec<String> = text
        .lines()
        .filter_map(|line| {
            if line.starts_with('[') {
                current = line.to_string();
            }
            if current == format!("[{section}]") && line == old {
                hits += 1;
                (!new.is_empty()).then(|| new.to_string())
            } else {
                Some(line.to_string())
            }
        })
        .collect();
    assert_eq!(hits, 1, "line {old:?} must occur exactly once in [{section}]");
    lines.join("\n") + "\n"
}

/// The toml crate's error layout: "ORIGIN: TOML parse error at line L, column C", the source
/// line with a gutter as wide as L, a caret run under the offending span, then the reason.
/// The line number is found in the edited text, so comment edits to transport.toml do not
/// break the tests.
fn toml_error(text: &str, line_text: &str, column: usize, caret_len: usize, reason: &str) -> String {
    let line = 1 + text.lines().position(|l| l == line_text).expect("line present");
    let pad = " ".repeat(line.to_string().len());
    format!(
        "{ORIGIN}: TOML parse error at line {line}, column {column}\n{pad} |\n{line} | {line_text}\n{pad} | {}{}\n{reason}\n",
        " ".repeat(column - 1),
        "^".repeat(caret_len)
    )
}

/// Parses text that must be rejected and returns the error's Display.
#[track_caller]
fn rejected(text: &str) -> String {
    match AircraftDefinition::from_toml_str(text, ORIGIN) {
        Ok(definition) => panic!("definition {:?} was accepted", definition.name),
        Err(error) => error.to_string(),
    }
}

#[test]
fn the_unedited_file_is_valid() {
    // Guards the edit helpers: with a no-op edit the file still loads.
    let same = edited("mass_kg = 40000.0", "mass_kg = 40000.0");
    AircraftDefinition::from_toml_str(&same, ORIGIN).expect("unedited transport.toml loads");
}

#[test]
fn negative_mass() {
    let text = edited("mass_kg = 40000.0", "mass_kg = -40000.0");
    assert_eq!(rejected(&text), "mass_kg = -40000 is outside the allowed range (0, 1000000] kg");
}

#[test]
fn zero_span() {
    let text = edited_in_section("wing", "aspect_ratio = 8.0", "span_m = 0.0");
    assert_eq!(rejected(&text), "wing.span_m = 0 is outside the allowed range (0, 200] m");
}

#[test]
fn flap_span_inverted() {
    let text = edited_in_section("flap", "inner_eta = 0.0", "inner_eta = 0.8");
    assert_eq!(
        rejected(&text),
        "flap.outer_eta: outer_eta = 0.6 must be greater than inner_eta = 0.8 (span inverted or empty)"
    );
}

#[test]
fn flap_chord_ratio_zero_and_one() {
    let zero = edited_in_section("flap", "chord_ratio = 0.25", "chord_ratio = 0.0");
    assert_eq!(rejected(&zero), "flap.chord_ratio = 0 is outside the allowed range (0, 1)");
    let one = edited_in_section("flap", "chord_ratio = 0.25", "chord_ratio = 1.0");
    assert_eq!(rejected(&one), "flap.chord_ratio = 1 is outside the allowed range (0, 1)");
    let aileron = edited_in_section("aileron", "chord_ratio = 0.25", "chord_ratio = 1.0");
    assert_eq!(rejected(&aileron), "aileron.chord_ratio = 1 is outside the allowed range (0, 1)");
}

#[test]
fn unknown_key() {
    let text = edited_in_section("wing", "thickness_ratio = 0.10", "thickness_ratio = 0.10\nsweep_deg = 25.0");
    let message = rejected(&text);
    assert!(message.contains("sweep_deg"), "the message must name the key: {message}");
    let reason = "unknown field `sweep_deg`, expected one of `area_m2`, `aspect_ratio`, `span_m`, `thickness_ratio`";
    assert_eq!(message, toml_error(&text, "sweep_deg = 25.0", 1, "sweep_deg".len(), reason));
    // An unknown top-level key and an unknown option are rejected the same way.
    let top = edited("mass_kg = 40000.0", "mass_kg = 40000.0\nfuel_kg = 9000.0");
    assert!(rejected(&top).contains("unknown field `fuel_kg`"));
    let option = edited("tail_q_term = false", "tail_q_term = false\nstall_model = true");
    assert!(rejected(&option).contains("stall_model"));
}

#[test]
fn wrong_type() {
    let text = edited("mass_kg = 40000.0", "mass_kg = \"heavy\"");
    let reason = "invalid type: string \"heavy\", expected f64";
    assert_eq!(rejected(&text), toml_error(&text, "mass_kg = \"heavy\"", 11, "\"heavy\"".len(), reason));
}

#[test]
fn missing_field() {
    let text = edited("mass_kg = 40000.0", "");
    // toml reports a missing top-level field at the start of the document.
    let first = text.lines().next().unwrap();
    assert_eq!(rejected(&text), toml_error(&text, first, 1, 1, "missing field `mass_kg`"));
}

#[test]
fn both_span_and_aspect_ratio() {
    let text = edited_in_section("wing", "aspect_ratio = 8.0", "aspect_ratio = 8.0\nspan_m = 27.568");
    assert_eq!(rejected(&text), "wing: give exactly one of aspect_ratio or span_m");
}

#[test]
fn tail_height_beyond_span() {
    let text = edited("tail_height_m = 1.5", "tail_height_m = 30.0");
    let span = (8.0f64 * 95.0).sqrt();
    assert_eq!(
        rejected(&text),
        format!("layout.tail_height_m = 30 is outside the allowed range ({}, {span}) m (|h| < wing span)", -span)
    );
    assert_eq!(span.to_string(), "27.568097504180443");
}

#[test]
fn engine_count_zero() {
    let text = edited("count = 3", "count = 0");
    assert_eq!(rejected(&text), "engine.count = 0 is outside the allowed range [1, 8]");
}

#[test]
fn validation_also_guards_flight_model_construction() {
    // A definition edited in memory after loading is re-validated by FlightModel::new.
    let mut definition = AircraftDefinition::from_toml_str(&transport_text(), ORIGIN).unwrap();
    definition.mass_kg = f64::NAN;
    let error = FlightModel::new(&definition).unwrap_err();
    assert_eq!(error.to_string(), "mass_kg = NaN is outside the allowed range (0, 1000000] kg");
    assert!(matches!(error, AircraftError::OutOfRange { .. }));
}

#[test]
fn unreadable_file() {
    let error = AircraftDefinition::from_file(Path::new("/nonexistent/skyfleet/plane.toml")).unwrap_err();
    assert!(matches!(error, AircraftError::Unreadable { .. }));
    assert!(error.to_string().starts_with("cannot read aircraft file /nonexistent/skyfleet/plane.toml: "));
}

#[test]
fn shipped_files_load_and_give_a_finite_derivative() {
    let mut count = 0;
    for entry in std::fs::read_dir(scenes_dir()).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) != Some("toml") {
            continue;
        }
        count += 1;
        let definition = AircraftDefinition::from_file(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let model = FlightModel::new(&definition).unwrap();
        for (altitude, airspeed) in [(0.0, 80.0), (5000.0, 190.0), (11_000.0, 230.0), (19_000.0, 250.0)] {
            let x = State {
                airspeed_mps: airspeed,
                bank_rad: 0.2,
                flight_path_rad: 0.05,
                roll_rate_radps: 0.1,
                pitch_rate_radps: 0.02,
                alpha_rad: 0.05,
                altitude_m: altitude,
                engine_speed: 0.8,
                ..State::default()
            };
            let u = Controls { fuel_demand: 0.6, tail_rad: -0.01, aileron_rad: 0.05, flap_rad: 0.1 };
            let e = model.evaluate(&x, &u);
            assert!(e.derivative.is_finite(), "{}: derivative {:?}", path.display(), e.derivative);
            assert!(e.outputs.aero.drag_n > 0.0 && e.outputs.aero.lift_n.is_finite());
        }
    }
    assert!(count >= 2, "expected transport.toml and bizjet.toml, found {count} files");
}

// #16 item 3: values no aircraft can fly with are rejected, with the physical bound stated.

#[test]
fn a_denormal_mass_is_rejected_by_its_wing_loading() {
    let text = edited("mass_kg = 40000.0", "mass_kg = 5e-324");
    assert_eq!(
        rejected(&text),
        "mass_kg: wing loading m/S = 0 kg/m² is outside [5, 2000] kg/m² (from gliders to fighters)"
    );
}

#[test]
fn a_tiny_roll_inertia_is_rejected_by_its_radius_of_gyration() {
    let text = edited("roll_inertia_kgm2 = 0.7e6", "roll_inertia_kgm2 = 1e-6");
    assert_eq!(
        rejected(&text),
        "roll_inertia_kgm2: radius of gyration √(J1/m) = 0.000005 m is outside [0.276, 13.8] m (0.01 to 0.5 of the wing span b = 27.6 m)"
    );
}

#[test]
fn a_pitch_inertia_of_a_point_mass_far_away_is_rejected() {
    let text = edited("pitch_inertia_kgm2 = 2.0e6", "pitch_inertia_kgm2 = 1e10");
    assert_eq!(
        rejected(&text),
        "pitch_inertia_kgm2: radius of gyration √(J2/m) = 500 m is outside [0.3, 30] m (0.02 to 2 of the wing-to-tail distance l = 15 m)"
    );
}
