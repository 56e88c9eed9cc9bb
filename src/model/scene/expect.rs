//! `[[expect]]`: what a scene demonstrates, as quantities the run measures from one
//! aircraft's sampled state and prints beside the expected value (`scenes/README.md`).

use serde::Deserialize;

use super::error::{KeyPath, nearest};
/// A key path and its one-line message (the shape of `validate::Invalid`, declared here so
/// the two modules do not import each other).
pub type Invalid = (KeyPath, String);
use crate::aircraft::Range;
use crate::fields::{STATE_FIELDS, STATE_SYMBOLS, canonical_state, state_index};

/// Names of the events an `event_time` can wait for (the engine's event kinds).
pub const EVENT_NAMES: [&str; 8] = [
    "ground_contact",
    "limit_exceeded",
    "diverged",
    "above_ceiling",
    "high_mach",
    "engine_below_range",
    "airspeed_not_positive",
    "alpha_beyond_validity",
];

/// What is measured, from the samples of `signal` in the window `[from_s, to_s]`.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// Damped period from successive crossings of `level` (default: the value at t = 0), s.
    Period,
    /// Damping ratio from the logarithmic decrement of successive peaks about `level`.
    DampingRatio,
    /// Time to 63.2 % of a step response that starts at `from_s` and settles by `to_s`, s.
    TimeConstant,
    /// First time the signal crosses `level`, s.
    CrossingTime,
    /// The value at `to_s` (or the end of the run).
    Final,
    Max,
    Min,
    /// Least-squares slope of the signal, its unit per second.
    Rate,
    /// Time of the `occurrence`-th `event` of the aircraft, s.
    EventTime,
}

impl Quantity {
    /// snake_case name, as written in scenes.
    pub fn name(self) -> &'static str {
        match self {
            Quantity::Period => "period",
            Quantity::DampingRatio => "damping_ratio",
            Quantity::TimeConstant => "time_constant",
            Quantity::CrossingTime => "crossing_time",
            Quantity::Final => "final",
            Quantity::Max => "max",
            Quantity::Min => "min",
            Quantity::Rate => "rate",
            Quantity::EventTime => "event_time",
        }
    }

    fn uses_level(self) -> bool {
        matches!(self, Quantity::Period | Quantity::DampingRatio | Quantity::CrossingTime)
    }
}

/// One `[[expect]]` entry.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Expectation {
    /// Shown in the summary (default: the quantity and the signal).
    #[serde(default)]
    pub name: Option<String>,
    pub quantity: Quantity,
    /// A state field (`airspeed_mps`, `altitude_m`, …, [`STATE_FIELDS`]); every quantity
    /// but `event_time` needs one. An old symbol (`V_mps`, `h_m`, …) is read as its field.
    #[serde(default, deserialize_with = "field_name")]
    pub signal: Option<String>,
    /// The aircraft id measured.
    #[serde(default)]
    pub aircraft: u32,
    /// The expected value, in the quantity's unit.
    pub expected: f64,
    /// The accepted |measured − expected|, same unit.
    pub tolerance: f64,
    /// Window start, s (default 0).
    #[serde(default)]
    pub from_s: f64,
    /// Window end, s (default: the end of the run).
    #[serde(default)]
    pub to_s: Option<f64>,
    /// Reference level of `period`, `damping_ratio` (default: the value at t = 0, the trim)
    /// and `crossing_time` (required).
    #[serde(default)]
    pub level: Option<f64>,
    /// The event of an `event_time`.
    #[serde(default)]
    pub event: Option<String>,
    /// Which occurrence of the event (1: the first).
    #[serde(default = "first")]
    pub occurrence: usize,
}

fn first() -> usize {
    1
}

/// `signal` as its field name: an old symbol (`h_m`) becomes its field (`altitude_m`), so
/// labels and reports name it as every other output does.
fn field_name<'de, D: serde::Deserializer<'de>>(deserializer: D) -> Result<Option<String>, D::Error> {
    Ok(Option::<String>::deserialize(deserializer)?.map(|name| canonical_state(&name)))
}

impl Expectation {
    /// The label of the summary line.
    pub fn label(&self) -> String {
        match (&self.name, &self.signal, &self.event) {
            (Some(name), _, _) => name.clone(),
            (None, Some(signal), _) => format!("{} of {signal}", self.quantity.name()),
            (None, None, Some(event)) => format!("time of {event}"),
            (None, None, None) => self.quantity.name().to_string(),
        }
    }

    /// The index of `signal` in the state, when it names a field.
    pub fn signal_index(&self) -> Option<usize> {
        self.signal.as_deref().and_then(state_index)
    }

    /// The unit of the measured value (`s`, `m/s`, `rad/s`, …; empty when none).
    pub fn unit(&self) -> String {
        let signal_unit = self.signal.as_deref().map(signal_unit).unwrap_or("");
        match self.quantity {
            Quantity::Period | Quantity::TimeConstant | Quantity::CrossingTime | Quantity::EventTime => "s".to_string(),
            Quantity::DampingRatio => String::new(),
            Quantity::Final | Quantity::Max | Quantity::Min => signal_unit.to_string(),
            Quantity::Rate if signal_unit.is_empty() => "1/s".to_string(),
            Quantity::Rate => format!("{signal_unit}/s").replace("m/s/s", "m/s²").replace("rad/s/s", "rad/s²"),
        }
    }
}

/// The unit a state field's name ends with.
pub fn signal_unit(signal: &str) -> &'static str {
    match signal.rsplit('_').next() {
        Some("mps") => "m/s",
        Some("radps") => "rad/s",
        Some("rad") => "rad",
        Some("m") => "m",
        _ => "",
    }
}

/// Every entry against the scene: known signal and event, the aircraft exists, the window
/// lies in the run, the keys the quantity needs and no others.
pub fn validate(expectations: &[Expectation], aircraft: usize, duration_s: f64) -> Result<(), Invalid> {
    for (index, expectation) in expectations.iter().enumerate() {
        entry(expectation, &KeyPath::root().key("expect").index(index), aircraft, duration_s)?;
    }
    Ok(())
}

fn invalid(at: &KeyPath, reason: impl std::fmt::Display) -> Invalid {
    (at.clone(), format!("{at}: {reason}"))
}

fn check(at: &KeyPath, value: f64, range: Range) -> Result<(), Invalid> {
    if range.contains(value) { Ok(()) } else { Err((at.clone(), format!("{at} = {value} is outside the allowed range {range}"))) }
}

fn entry(expectation: &Expectation, at: &KeyPath, aircraft: usize, duration_s: f64) -> Result<(), Invalid> {
    let quantity = expectation.quantity.name();
    if expectation.aircraft as usize >= aircraft {
        return Err(invalid(&at.key("aircraft"), format!("aircraft {} does not exist (ids 0..{aircraft})", expectation.aircraft)));
    }
    check(&at.key("expected"), expectation.expected, Range::closed(-1e12, 1e12, ""))?;
    check(&at.key("tolerance"), expectation.tolerance, Range::above(0.0, 1e12, "(the quantity's unit)"))?;
    check(&at.key("from_s"), expectation.from_s, Range::closed(0.0, duration_s, "s"))?;
    if let Some(to_s) = expectation.to_s {
        if !(to_s > expectation.from_s && to_s <= duration_s) {
            return Err(invalid(&at.key("to_s"), format!("{to_s} s is outside ({} s, {duration_s} s] (after from_s, within the run)", expectation.from_s)));
        }
    }
    signal(expectation, at, quantity)?;
    event(expectation, at, quantity)?;
    match (expectation.level, expectation.quantity) {
        (Some(_), q) if !q.uses_level() => Err(invalid(&at.key("level"), format!("is not used by quantity = \"{quantity}\"; remove it"))),
        (Some(level), _) => check(&at.key("level"), level, Range::closed(-1e12, 1e12, "")),
        (None, Quantity::CrossingTime) => Err(invalid(at, "quantity = \"crossing_time\" needs `level`, the value crossed")),
        (None, _) => Ok(()),
    }
}

fn signal(expectation: &Expectation, at: &KeyPath, quantity: &str) -> Result<(), Invalid> {
    match (&expectation.signal, expectation.quantity) {
        (Some(_), Quantity::EventTime) => Err(invalid(&at.key("signal"), "is not used by quantity = \"event_time\"; remove it")),
        (None, Quantity::EventTime) => Ok(()),
        (None, _) => Err(invalid(at, format!("quantity = \"{quantity}\" needs `signal`, one of {}", STATE_FIELDS.join(", ")))),
        (Some(_), _) if expectation.signal_index().is_some() => Ok(()),
        (Some(name), _) => {
            let hint = nearest_field(name).map(|n| format!("; did you mean `{n}`?")).unwrap_or_default();
            Err(invalid(&at.key("signal"), format!("`{name}` is not a state field (one of {}){hint}", STATE_FIELDS.join(", "))))
        }
    }
}

/// The field nearest to a misspelt name, or the field of the nearest old symbol (`V_mp` →
/// `airspeed_mps`).
fn nearest_field(name: &str) -> Option<&'static str> {
    nearest(name, STATE_FIELDS).or_else(|| nearest(name, STATE_SYMBOLS).and_then(state_index).map(|index| STATE_FIELDS[index]))
}

fn event(expectation: &Expectation, at: &KeyPath, quantity: &str) -> Result<(), Invalid> {
    match (&expectation.event, expectation.quantity) {
        (None, Quantity::EventTime) => Err(invalid(at, format!("quantity = \"event_time\" needs `event`, one of {}", EVENT_NAMES.join(", ")))),
        (Some(_), q) if q != Quantity::EventTime => Err(invalid(&at.key("event"), format!("is not used by quantity = \"{quantity}\"; remove it"))),
        (Some(name), _) if !EVENT_NAMES.contains(&name.as_str()) => {
            let hint = nearest(name, EVENT_NAMES).map(|n| format!("; did you mean `{n}`?")).unwrap_or_default();
            Err(invalid(&at.key("event"), format!("`{name}` is not an event (one of {}){hint}", EVENT_NAMES.join(", "))))
        }
        _ if expectation.occurrence == 0 => Err(invalid(&at.key("occurrence"), "counts from 1 (the first occurrence)")),
        _ => Ok(()),
    }
}
