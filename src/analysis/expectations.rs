//! A scene's `[[expect]]` entries, measured on a run: the measured aircraft's state sampled at
//! every step ([`StateSamples`]), each entry's quantity taken from its window with the
//! functions of [`super::measure`], and judged against the expected value and tolerance.

use serde::Serialize;

use super::measure;
use crate::model::scene::expect::{Expectation, Quantity};
use crate::model::state::STATE_COUNT;
use crate::systems::{FleetEvent, Fleet};

/// The state of the aircraft some expectation measures, at every step.
#[derive(Debug, Default)]
pub struct StateSamples {
    ids: Vec<u32>,
    times_s: Vec<f64>,
    /// Per id (in `ids` order), one state array per time.
    states: Vec<Vec<[f64; STATE_COUNT]>>,
}

impl StateSamples {
    /// Samples for the aircraft the expectations name (none: sampling costs nothing).
    pub fn new(expectations: &[Expectation]) -> Self {
        let mut ids: Vec<u32> = expectations.iter().filter(|e| e.quantity != Quantity::EventTime).map(|e| e.aircraft).collect();
        ids.sort_unstable();
        ids.dedup();
        let states = vec![Vec::new(); ids.len()];
        StateSamples { ids, times_s: Vec::new(), states }
    }

    /// Records the fleet's present state of every measured aircraft.
    pub fn sample(&mut self, fleet: &mut Fleet) {
        if self.ids.is_empty() {
            return;
        }
        self.times_s.push(fleet.time_s());
        for (id, state, _) in fleet.states_of(&self.ids) {
            if let Some(slot) = self.ids.iter().position(|i| *i == id.0) {
                self.states[slot].push(state.to_array());
            }
        }
    }

    /// The times and values of one state field of one aircraft.
    fn series(&self, aircraft: u32, field: usize) -> Option<(&[f64], Vec<f64>)> {
        let slot = self.ids.iter().position(|i| *i == aircraft)?;
        Some((&self.times_s, self.states[slot].iter().map(|row| row[field]).collect()))
    }
}

/// One expectation and what the run measured.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Measured {
    pub name: String,
    pub quantity: &'static str,
    pub signal: Option<String>,
    pub event: Option<String>,
    pub aircraft: u32,
    pub from_s: f64,
    pub to_s: f64,
    pub level: Option<f64>,
    pub unit: String,
    pub expected: f64,
    pub tolerance: f64,
    /// None when the run did not show the quantity (`note` says why).
    pub measured: Option<f64>,
    pub passed: bool,
    pub note: Option<String>,
}

/// Measures every expectation on the samples and the event log of a run that ended at `end_s`.
pub fn evaluate(expectations: &[Expectation], samples: &StateSamples, events: &[FleetEvent], end_s: f64) -> Vec<Measured> {
    expectations.iter().map(|e| measured(e, samples, events, end_s)).collect()
}

fn measured(expectation: &Expectation, samples: &StateSamples, events: &[FleetEvent], end_s: f64) -> Measured {
    let to_s = expectation.to_s.unwrap_or(end_s).min(end_s);
    let value = match expectation.quantity {
        Quantity::EventTime => event_time(expectation, events),
        _ => signal_quantity(expectation, samples, to_s),
    };
    let (measured, note) = match value {
        Ok(value) => (Some(value), None),
        Err(note) => (None, Some(note)),
    };
    let passed = measured.is_some_and(|v| (v - expectation.expected).abs() <= expectation.tolerance);
    Measured {
        name: expectation.label(),
        quantity: expectation.quantity.name(),
        signal: expectation.signal.clone(),
        event: expectation.event.clone(),
        aircraft: expectation.aircraft,
        from_s: expectation.from_s,
        to_s,
        level: expectation.level,
        unit: expectation.unit(),
        expected: expectation.expected,
        tolerance: expectation.tolerance,
        measured,
        passed,
        note,
    }
}

fn event_time(expectation: &Expectation, events: &[FleetEvent]) -> Result<f64, String> {
    let name = expectation.event.as_deref().unwrap_or_default();
    let times: Vec<f64> = events.iter().filter(|e| e.aircraft.0 == expectation.aircraft && e.kind.name() == name).map(|e| e.time_s).collect();
    let found = times.get(expectation.occurrence - 1).copied();
    found.ok_or_else(|| format!("aircraft {} had {} {name} events, not {}", expectation.aircraft, times.len(), expectation.occurrence))
}

fn signal_quantity(expectation: &Expectation, samples: &StateSamples, to_s: f64) -> Result<f64, String> {
    let field = expectation.signal_index().ok_or("no signal")?;
    let (times_s, values) = samples.series(expectation.aircraft, field).ok_or("not sampled")?;
    let reference = expectation.level.or(values.first().copied()).unwrap_or_default();
    let (t, y) = measure::window(times_s, &values, expectation.from_s, to_s);
    let missing = |what: &str| format!("{what} between {} s and {to_s} s", expectation.from_s);
    match expectation.quantity {
        Quantity::Period => measure::period(t, y, reference).ok_or_else(|| missing(&format!("fewer than 3 crossings of {reference}"))),
        Quantity::DampingRatio => measure::damping_ratio(t, y, reference).ok_or_else(|| missing(&format!("fewer than 2 half-cycle peaks about {reference}"))),
        Quantity::TimeConstant => measure::time_constant(t, y).ok_or_else(|| missing("no step response")),
        Quantity::CrossingTime => measure::crossing_time(t, y, reference).ok_or_else(|| missing(&format!("no crossing of {reference}"))),
        Quantity::Final => measure::final_value(y).ok_or_else(|| missing("no samples")),
        Quantity::Max => measure::max_value(y).ok_or_else(|| missing("no samples")),
        Quantity::Min => measure::min_value(y).ok_or_else(|| missing("no samples")),
        Quantity::Rate => measure::rate(t, y).ok_or_else(|| missing("fewer than 2 samples")),
        Quantity::EventTime => Err("an event, not a signal".to_string()),
    }
}

impl Measured {
    /// One summary line: label, measured value (7 significant figures), expected value ±
    /// tolerance as the scene gives them, the verdict.
    pub fn line(&self) -> String {
        let unit = if self.unit.is_empty() { String::new() } else { format!(" {}", self.unit) };
        let measured = self.measured.map_or_else(|| "not measured".to_string(), |v| format!("{}{unit}", significant(v)));
        let verdict = if self.passed { "pass" } else { "FAIL" };
        let note = self.note.as_ref().map(|n| format!(" ({n})")).unwrap_or_default();
        format!("{:<30} {measured:>18}   expected {} ± {}{unit}   {verdict}{note}", self.name, self.expected, self.tolerance)
    }
}

/// Seven significant figures in plain notation.
fn significant(value: f64) -> String {
    if value == 0.0 || !value.is_finite() {
        return format!("{value}");
    }
    let decimals = (6 - value.abs().log10().floor() as i32).clamp(0, 12) as usize;
    format!("{value:.decimals$}")
}

#[cfg(test)]
mod tests {
    use crate::model::scene::expect::EVENT_NAMES;
    use crate::systems::EventKind;

    #[test]
    fn scenes_name_the_engine_events() {
        let names: Vec<&str> = EventKind::ALL.iter().map(|kind| kind.name()).collect();
        assert_eq!(names, EVENT_NAMES);
    }
}
