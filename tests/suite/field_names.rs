//! One set of names for x and u in every output (issue #17): the trace CSV header, the
//! `--report` JSON's states, `trim --json` and `linearize --json`, and the MCAP schemas
//! stored in a recording all name the states and controls as the `State` and `Controls`
//! fields do (`skyfleet_model::fields`; python/tests/test_field_names.py checks Python's
//! `STATE_NAMES` against the CLI's outputs). Scenes naming a state by its old symbol still work.

use crate::common;

use std::collections::HashMap;
use std::path::Path;

use common::{out_dir, skyfleet_ok};
use mcap::read::MessageStream;
use prost_reflect::DescriptorPool;
use skyfleet::model::fields::{CONTROL_FIELDS, STATE_FIELDS};

/// The names every output must use: the `State` and `Controls` fields, in x and u order.
const STATES: [&str; 11] = STATE_FIELDS;
const CONTROLS: [&str; 4] = CONTROL_FIELDS;

/// A 10 s trimmed transport, recorded, with the same `final` altitude asked for by the old
/// symbol `h_m` and by the field name `altitude_m`.
const SCENE: &str = r#"
[simulation]
dt_s = 0.01
duration_s = 10.0

[aircraft.transport]
builtin = "transport"

[[fleet]]
aircraft = "transport"
count = 1
initial = { altitude_m = 5000.0, mach = 0.6 }

[[expect]]
quantity = "final"
signal = "h_m"
expected = 5000.0
tolerance = 1.0

[[expect]]
quantity = "final"
signal = "altitude_m"
expected = 5000.0
tolerance = 1.0
"#;

fn read_json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The keys of a JSON object, sorted.
fn keys(object: &serde_json::Value) -> Vec<String> {
    let mut keys: Vec<String> = object.as_object().unwrap_or_else(|| panic!("not an object: {object}")).keys().cloned().collect();
    keys.sort();
    keys
}

fn sorted(names: &[&str]) -> Vec<String> {
    let mut names: Vec<String> = names.iter().map(|n| n.to_string()).collect();
    names.sort();
    names
}

/// Field names of each message schema stored in an MCAP file, in field-number order.
fn schema_fields(bytes: &[u8]) -> HashMap<String, Vec<String>> {
    let mut fields = HashMap::new();
    for message in MessageStream::new(bytes).unwrap() {
        let schema = message.unwrap().channel.schema.clone().expect("every channel has a schema");
        fields.entry(schema.name.clone()).or_insert_with(|| {
            let pool = DescriptorPool::decode(schema.data.as_ref()).unwrap();
            let mut numbered: Vec<_> = pool.get_message_by_name(&schema.name).unwrap().fields().map(|f| (f.number(), f.name().to_string())).collect();
            numbered.sort();
            numbered.into_iter().map(|(_, name)| name).collect::<Vec<_>>()
        });
    }
    fields
}

#[test]
fn trace_report_and_recording_name_the_states_alike() {
    let out = out_dir("names", "run");
    let scene = out.join("names.toml");
    std::fs::write(&scene, SCENE).unwrap();
    let (trace, report, mcap) = (out.join("trace.csv"), out.join("report.json"), out.join("names.mcap"));
    let path = |p: &Path| p.to_str().unwrap().to_string();
    let run = ["run", &path(&scene), "--quiet", "--trace", &path(&trace), "--report", &path(&report), "--out", &path(&mcap)];
    skyfleet_ok(&run);

    let text = std::fs::read_to_string(&trace).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    assert_eq!(header[..2], ["t_s", "id"]);
    assert_eq!(header[2..13], STATES);
    assert_eq!(header[13], "status");

    let json = read_json(&report);
    assert_eq!(keys(&json["final"][0]["state"]), sorted(&STATES), "{}", json["final"][0]);
    let expectations = json["expectations"].as_array().unwrap();
    // The old symbol is read as its field: same signal, same value, reported by the new name.
    assert_eq!(expectations[0]["signal"], "altitude_m");
    assert_eq!(expectations[1]["signal"], "altitude_m");
    assert_eq!(expectations[0]["measured"], expectations[1]["measured"]);
    assert!((expectations[0]["measured"].as_f64().unwrap() - 5000.0).abs() < 1.0, "{}", expectations[0]);

    let schemas = schema_fields(&std::fs::read(&mcap).unwrap());
    let watched = &schemas["skyfleet.AircraftState"];
    // AircraftState: time, step, id, status, warnings, then x and u in order (fields 6–20).
    assert_eq!(watched[5..16], STATES);
    assert_eq!(watched[16..20], CONTROLS);
    let fleet = &schemas["skyfleet.FleetState"];
    for name in STATES {
        assert!(fleet.iter().any(|f| f == name), "FleetState lacks {name}: {fleet:?}");
    }
}

#[test]
fn trim_and_linearize_json_name_the_states_and_controls_alike() {
    let trim: serde_json::Value =
        serde_json::from_str(&skyfleet_ok(&["trim", "--aircraft", "transport", "--altitude", "5000", "--mach", "0.6", "--json"])).unwrap();
    assert_eq!(keys(&trim["state"]), sorted(&STATES));
    assert_eq!(keys(&trim["controls"]), sorted(&CONTROLS));
    // The scalars repeat two of them under the same names.
    assert_eq!(trim["engine_speed"], trim["state"]["engine_speed"]);
    assert_eq!(trim["fuel_demand"], trim["controls"]["fuel_demand"]);

    let linear: serde_json::Value =
        serde_json::from_str(&skyfleet_ok(&["linearize", "--aircraft", "transport", "--altitude", "5000", "--mach", "0.6", "--json"])).unwrap();
    assert_eq!(linear["states"], serde_json::json!(STATES));
    assert_eq!(linear["inputs"], serde_json::json!(CONTROLS));
    assert_eq!(linear["matrices"]["A_prime"]["rows"], serde_json::json!(STATES));
    let outputs: Vec<&str> = linear["outputs"].as_array().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
    assert_eq!(outputs[..2], ["airspeed_mps", "altitude_m"]);
    assert_eq!(outputs[4..6], ["roll_rate_radps", "pitch_rate_radps"]);
}
