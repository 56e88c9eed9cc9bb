//! Dispersion paths: which scene value a dispersion replaces, checked against the nominal
//! scene (the path exists and holds a number), and applied to one sample's copy.
//!
//! - `aircraft.NAME.a.b.c`: a numeric field of the aircraft definition (after the scene's
//!   overrides), set with [`set_dotted`] on its TOML table and re-validated.
//! - `fleet[0].initial.KEY`, `fleet[0].inputs[i].KEY`, `fleet[0].autopilot.KEY`,
//!   `fleet[0].autopilot.schedule[i].KEY`: a value of the study's one fleet group.

use crate::model::AircraftDefinition;
use crate::scene::error::Segment;
use crate::scene::format::{FleetGroup, TargetsSection};
use crate::scene::load::set_dotted;
use crate::scene::KeyPath;

/// Where a dispersion writes.
#[derive(Clone, Debug, PartialEq)]
pub enum Target {
    /// A dotted field of an aircraft type's definition.
    Aircraft { name: String, dotted: String },
    /// A value of the fleet group, by the path's segments after `fleet[0]`.
    Fleet(Vec<Segment>),
}

const INITIAL_KEYS: &[&str] = &[
    "altitude_m", "mach", "tas_mps", "eas_mps", "cas_mps", "heading_deg", "flight_path_deg", "bank_deg", "east_m", "north_m",
    "alpha_deg", "tail_deg", "fuel_demand", "engine_speed", "flap_deg",
];
const INPUT_KEYS: &[&str] = &["start_s", "amplitude", "duration_s", "period_s"];
const TARGET_KEYS: &[&str] = &["altitude_m", "vertical_speed_mps", "cas_mps", "tas_mps", "mach", "heading_deg", "bank_deg"];
const AUTOPILOT_KEYS: &[&str] = &["max_vertical_speed_mps", "bank_limit_deg"];

/// A numeric slot of the fleet group.
enum Slot<'a> {
    Plain(&'a mut f64),
    Optional(&'a mut Option<f64>),
}

impl Slot<'_> {
    fn value(&self) -> Option<f64> {
        match self {
            Slot::Plain(value) => Some(**value),
            Slot::Optional(value) => **value,
        }
    }

    fn set(self, value: f64) {
        match self {
            Slot::Plain(slot) => *slot = value,
            Slot::Optional(slot) => *slot = Some(value),
        }
    }
}

/// Parses and checks a path against the nominal scene; returns the target and the nominal
/// value. Errors name the path and what is allowed there.
pub fn resolve(
    path: &str,
    group: &FleetGroup,
    aircraft: &std::collections::BTreeMap<String, AircraftDefinition>,
) -> Result<(Target, f64), String> {
    let parsed = KeyPath::parse(path);
    match parsed.0.as_slice() {
        [Segment::Key(root), Segment::Key(name), rest @ ..] if root == "aircraft" && !rest.is_empty() => {
            let definition = aircraft.get(name).ok_or_else(|| {
                format!("`{path}`: no aircraft type `{name}`; types: {}", aircraft.keys().cloned().collect::<Vec<_>>().join(", "))
            })?;
            let dotted = path.splitn(3, '.').nth(2).unwrap_or_default().to_string();
            let nominal = aircraft_value(definition, &dotted).map_err(|reason| format!("`{path}`: {reason}"))?;
            Ok((Target::Aircraft { name: name.clone(), dotted }, nominal))
        }
        [Segment::Key(root), Segment::Index(0), rest @ ..] if root == "fleet" => {
            let mut copy = group.clone();
            let slot = fleet_slot(&mut copy, rest).map_err(|reason| format!("`{path}`: {reason}"))?;
            let nominal = slot.value().ok_or_else(|| format!("`{path}` is not set in the scene; a dispersion needs its nominal value"))?;
            Ok((Target::Fleet(rest.to_vec()), nominal))
        }
        _ => Err(format!(
            "`{path}` is not a dispersable path; give `aircraft.NAME.FIELD` (e.g. aircraft.transport.mass_kg) or `fleet[0].…` \
             (initial.KEY, inputs[i].KEY, autopilot.KEY, autopilot.schedule[i].KEY); a study has one fleet group, fleet[0]"
        )),
    }
}

/// The numeric value at a dotted path of an aircraft definition.
pub fn aircraft_value(definition: &AircraftDefinition, dotted: &str) -> Result<f64, String> {
    let table = toml::Table::try_from(definition).map_err(|e| e.to_string())?;
    let mut current = &table;
    let keys: Vec<&str> = dotted.split('.').collect();
    for (position, key) in keys.iter().enumerate() {
        let numeric_keys = || current.iter().filter(|(_, v)| v.is_float() || v.is_integer()).map(|(k, _)| k.as_str()).collect::<Vec<_>>().join(", ");
        let tables = || current.iter().filter(|(_, v)| v.is_table()).map(|(k, _)| k.as_str()).collect::<Vec<_>>().join(", ");
        let value = current.get(*key).ok_or_else(|| format!("no field `{key}`; numeric fields here: {}; tables: {}", numeric_keys(), tables()))?;
        let last = position + 1 == keys.len();
        match (value, last) {
            (toml::Value::Float(x), true) => return Ok(*x),
            (toml::Value::Integer(n), true) => return Ok(*n as f64),
            (toml::Value::Table(inner), false) => current = inner,
            (_, true) => return Err(format!("`{key}` is not a number; numeric fields here: {}", numeric_keys())),
            (_, false) => return Err(format!("`{key}` is not a table")),
        }
    }
    Err("empty path".to_string())
}

/// The definition with one dotted field replaced, re-deserialized and validated.
pub fn with_aircraft_values(definition: &AircraftDefinition, changes: &[(&str, f64)]) -> Result<AircraftDefinition, String> {
    let mut table = toml::Table::try_from(definition).map_err(|e| e.to_string())?;
    for (dotted, value) in changes {
        let value = match integer_field(&table, dotted) {
            true => toml::Value::Integer(value.round() as i64),
            false => toml::Value::Float(*value),
        };
        set_dotted(&mut table, dotted, value)?;
    }
    let changed: AircraftDefinition = toml::Value::Table(table).try_into().map_err(|e: toml::de::Error| e.message().to_string())?;
    changed.validate().map_err(|e| e.to_string())?;
    Ok(changed)
}

/// True when the field at `dotted` holds an integer (e.g. `engine.count`).
fn integer_field(table: &toml::Table, dotted: &str) -> bool {
    let mut current = table;
    let keys: Vec<&str> = dotted.split('.').collect();
    for key in &keys[..keys.len() - 1] {
        match current.get(*key) {
            Some(toml::Value::Table(inner)) => current = inner,
            _ => return false,
        }
    }
    matches!(current.get(keys[keys.len() - 1]), Some(toml::Value::Integer(_)))
}

/// Sets one fleet-group value (the path's segments after `fleet[0]`).
pub fn set_fleet_value(group: &mut FleetGroup, segments: &[Segment], value: f64) -> Result<(), String> {
    fleet_slot(group, segments).map(|slot| slot.set(value))
}

fn fleet_slot<'a>(group: &'a mut FleetGroup, segments: &[Segment]) -> Result<Slot<'a>, String> {
    let key = |segment: &Segment| match segment {
        Segment::Key(key) => Some(key.clone()),
        Segment::Index(_) => None,
    };
    match segments {
        [Segment::Key(section), Segment::Key(field)] if section == "initial" => initial_slot(group, field),
        [Segment::Key(section), Segment::Index(index), Segment::Key(field)] if section == "inputs" => {
            let count = group.inputs.len();
            let input = group.inputs.get_mut(*index).ok_or_else(|| format!("the group has {count} inputs (indices 0..{count})"))?;
            match field.as_str() {
                "start_s" => Ok(Slot::Plain(&mut input.start_s)),
                "amplitude" => Ok(Slot::Plain(&mut input.amplitude)),
                "duration_s" => Ok(Slot::Plain(&mut input.duration_s)),
                "period_s" => Ok(Slot::Plain(&mut input.period_s)),
                _ => Err(format!("inputs[{index}] has no numeric key `{field}`; allowed: {}", INPUT_KEYS.join(", "))),
            }
        }
        [Segment::Key(section), rest @ ..] if section == "autopilot" => {
            let autopilot = group.autopilot.as_mut().ok_or("the group has no [fleet.autopilot]")?;
            match rest {
                [Segment::Key(field)] => match field.as_str() {
                    "max_vertical_speed_mps" => Ok(Slot::Plain(&mut autopilot.max_vertical_speed_mps)),
                    "bank_limit_deg" => Ok(Slot::Plain(&mut autopilot.bank_limit_deg)),
                    _ => target_slot(&mut autopilot.targets, field, "autopilot", AUTOPILOT_KEYS),
                },
                [Segment::Key(schedule), Segment::Index(index), Segment::Key(field)] if schedule == "schedule" => {
                    let count = autopilot.schedule.len();
                    let change = autopilot
                        .schedule
                        .get_mut(*index)
                        .ok_or_else(|| format!("the autopilot schedule has {count} entries (indices 0..{count})"))?;
                    match field.as_str() {
                        "at_s" => Ok(Slot::Plain(&mut change.at_s)),
                        _ => target_slot(&mut change.targets, field, &format!("autopilot.schedule[{index}]"), &["at_s"]),
                    }
                }
                _ => Err(format!("allowed under autopilot: {}, {}, schedule[i].KEY", TARGET_KEYS.join(", "), AUTOPILOT_KEYS.join(", "))),
            }
        }
        _ => Err(format!(
            "not a dispersable fleet value (`{}`); allowed: initial.KEY, inputs[i].KEY, autopilot.KEY, autopilot.schedule[i].KEY",
            segments.iter().filter_map(key).collect::<Vec<_>>().join(".")
        )),
    }
}

fn initial_slot<'a>(group: &'a mut FleetGroup, field: &str) -> Result<Slot<'a>, String> {
    let initial = &mut group.initial;
    Ok(match field {
        "altitude_m" => Slot::Plain(&mut initial.altitude_m),
        "mach" => Slot::Optional(&mut initial.mach),
        "tas_mps" => Slot::Optional(&mut initial.tas_mps),
        "eas_mps" => Slot::Optional(&mut initial.eas_mps),
        "cas_mps" => Slot::Optional(&mut initial.cas_mps),
        "heading_deg" => Slot::Plain(&mut initial.heading_deg),
        "flight_path_deg" => Slot::Plain(&mut initial.flight_path_deg),
        "bank_deg" => Slot::Plain(&mut initial.bank_deg),
        "east_m" => Slot::Plain(&mut initial.east_m),
        "north_m" => Slot::Plain(&mut initial.north_m),
        "alpha_deg" => Slot::Optional(&mut initial.alpha_deg),
        "tail_deg" => Slot::Optional(&mut initial.tail_deg),
        "fuel_demand" => Slot::Optional(&mut initial.fuel_demand),
        "engine_speed" => Slot::Optional(&mut initial.engine_speed),
        "flap_deg" => Slot::Plain(&mut initial.flap_deg),
        _ => return Err(format!("initial has no numeric key `{field}`; allowed: {}", INITIAL_KEYS.join(", "))),
    })
}

fn target_slot<'a>(targets: &'a mut TargetsSection, field: &str, at: &str, extra: &[&str]) -> Result<Slot<'a>, String> {
    Ok(Slot::Optional(match field {
        "altitude_m" => &mut targets.altitude_m,
        "vertical_speed_mps" => &mut targets.vertical_speed_mps,
        "cas_mps" => &mut targets.cas_mps,
        "tas_mps" => &mut targets.tas_mps,
        "mach" => &mut targets.mach,
        "heading_deg" => &mut targets.heading_deg,
        "bank_deg" => &mut targets.bank_deg,
        _ => return Err(format!("{at} has no numeric key `{field}`; allowed: {}, {}", TARGET_KEYS.join(", "), extra.join(", "))),
    }))
}
