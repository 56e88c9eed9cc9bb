//! Outcome metrics: the built-in ones and those declared in `[[monte_carlo.outcome]]`, how
//! a sample's tracker is set up for them, and how its values are read at the end.
//!
//! Units are in the names (`_m`, `_s`, `_deg`, …). Times are from t = 0; a metric that never
//! happened (an event, a target never reached) is NaN, written as an empty CSV cell and left
//! out of the statistics (the `count` says how many samples have it).

use super::spec::{OutcomeKind, OutcomeSpec};
use crate::pilot::ControlPlan;
use crate::pilot::autopilot::AutopilotTargets;
use crate::model::State;
use crate::model::fields::{STATE_FIELDS, state_index};
use crate::systems::EventKind;
use crate::systems::FleetEvent;
use crate::montecarlo::tracker::{OutcomeTracker, Watch, WatchKind};

/// Built-in outcomes, in column order. The first [`DEFAULT_BUILT_IN`] are a study's columns
/// when it selects none; the rest (events added later) only when selected by name, so the
/// tables of existing studies keep their columns.
pub const BUILT_IN: &[&str] = &[
    "final_altitude_m",
    "final_airspeed_mps",
    "final_heading_deg",
    "final_flight_path_deg",
    "final_bank_deg",
    "final_east_m",
    "final_north_m",
    "final_engine_speed",
    "min_altitude_m",
    "max_altitude_m",
    "max_load_factor",
    "min_load_factor",
    "max_mach",
    "fuel_used_kg",
    "distance_flown_m",
    "time_to_altitude_target_s",
    "time_to_airspeed_target_s",
    "time_to_heading_target_s",
    "ground_contact_time_s",
    "limit_exceeded_time_s",
    "diverged_time_s",
    "above_ceiling_time_s",
    "high_mach_time_s",
    "engine_below_range_time_s",
    "airspeed_not_positive_time_s",
    "alpha_beyond_validity_time_s",
];

/// How many of [`BUILT_IN`] a study without an `outcomes` selection gets.
pub const DEFAULT_BUILT_IN: usize = 24;

/// Tolerances of the built-in autopilot-target times: the autopilot's promises.
pub const ALTITUDE_TOLERANCE_M: f64 = 5.0;
pub const AIRSPEED_TOLERANCE_MPS: f64 = 1.0;
pub const HEADING_TOLERANCE_RAD: f64 = 0.5 * std::f64::consts::PI / 180.0;

/// The outcome columns of a study: selected built-ins, then declared ones.
#[derive(Clone, Debug, PartialEq)]
pub struct OutcomeSet {
    pub built_in: Vec<usize>,
    pub declared: Vec<Declared>,
}

/// A declared outcome, resolved.
#[derive(Clone, Debug, PartialEq)]
pub struct Declared {
    pub name: String,
    pub watch: Watch,
}

impl OutcomeSet {
    /// Column names in order.
    pub fn names(&self) -> Vec<String> {
        self.built_in.iter().map(|&i| BUILT_IN[i].to_string()).chain(self.declared.iter().map(|d| d.name.clone())).collect()
    }

    /// Selects built-ins by name (all when `None`) and resolves declared outcomes; errors
    /// name the offending entry (`outcomes[i]` or `outcome[i]`) and what is allowed.
    pub fn new(selected: Option<&[String]>, declared: &[OutcomeSpec]) -> Result<Self, (String, String)> {
        let built_in = match selected {
            None => (0..DEFAULT_BUILT_IN).collect(),
            Some(names) => names
                .iter()
                .enumerate()
                .map(|(k, name)| {
                    BUILT_IN.iter().position(|b| b == name).ok_or_else(|| {
                        let hint = crate::scene::error::nearest(name, BUILT_IN.iter().copied())
                            .map_or_else(|| format!("built-in outcomes: {}", BUILT_IN.join(", ")), |n| format!("did you mean `{n}`?"));
                        (format!("outcomes[{k}]"), format!("no built-in outcome `{name}`; {hint}"))
                    })
                })
                .collect::<Result<_, _>>()?,
        };
        let declared = declared.iter().enumerate().map(|(k, spec)| resolve_declared(spec).map_err(|(key, m)| (format!("outcome[{k}]{key}"), m))).collect::<Result<Vec<_>, _>>()?;
        let set = OutcomeSet { built_in, declared };
        let names = set.names();
        for (k, name) in names.iter().enumerate() {
            if names[..k].contains(name) {
                return Err(("outcome".to_string(), format!("outcome `{name}` is named twice")));
            }
        }
        Ok(set)
    }

    /// The watches of one sample: the three autopilot-target times, then the declared ones.
    pub fn watches(&self, plan: &ControlPlan) -> Vec<Watch> {
        let mut watches = target_watches(plan).to_vec();
        watches.extend(self.declared.iter().map(|d| d.watch));
        watches
    }

    /// The sample's values in column order, from its tracker, final state and events.
    pub fn values(&self, tracker: &OutcomeTracker, last: &State, events: &[FleetEvent]) -> Vec<f64> {
        let first_time = |kind: EventKind| events.iter().find(|e| e.kind == kind).map_or(f64::NAN, |e| e.time_s);
        let built_in = self.built_in.iter().map(|&index| match BUILT_IN[index] {
            "final_altitude_m" => last.altitude_m,
            "final_airspeed_mps" => last.airspeed_mps,
            "final_heading_deg" => last.heading_rad.to_degrees(),
            "final_flight_path_deg" => last.flight_path_rad.to_degrees(),
            "final_bank_deg" => last.bank_rad.to_degrees(),
            "final_east_m" => last.east_m,
            "final_north_m" => last.north_m,
            "final_engine_speed" => last.engine_speed,
            "min_altitude_m" => tracker.min_altitude_m,
            "max_altitude_m" => tracker.max_altitude_m,
            "max_load_factor" => tracker.max_load_factor,
            "min_load_factor" => tracker.min_load_factor,
            "max_mach" => tracker.max_mach,
            "fuel_used_kg" => tracker.fuel_used_kg,
            "distance_flown_m" => tracker.distance_m,
            "time_to_altitude_target_s" => tracker.watches[0].result,
            "time_to_airspeed_target_s" => tracker.watches[1].result,
            "time_to_heading_target_s" => tracker.watches[2].result,
            "ground_contact_time_s" => first_time(EventKind::GroundContact),
            "limit_exceeded_time_s" => first_time(EventKind::LimitExceeded),
            "diverged_time_s" => first_time(EventKind::Diverged),
            "above_ceiling_time_s" => first_time(EventKind::AboveCeiling),
            "high_mach_time_s" => first_time(EventKind::HighMach),
            "airspeed_not_positive_time_s" => first_time(EventKind::AirspeedNotPositive),
            "alpha_beyond_validity_time_s" => first_time(EventKind::AlphaBeyondValidity),
            _ => first_time(EventKind::EngineBelowRange),
        });
        let declared = self.declared.iter().enumerate().map(|(k, d)| {
            let result = tracker.watches[3 + k].result;
            match d.watch.kind {
                WatchKind::Heading => result,
                WatchKind::Max(i) | WatchKind::Min(i) if STATE_FIELDS[i].ends_with("_rad") => result.to_degrees(),
                _ => result,
            }
        });
        built_in.chain(declared).collect()
    }
}

/// Declared outcome names: state variables by their field names (`STATE_FIELDS`; the old
/// symbols such as `h_m` as aliases), radians reported in degrees. Errors name the key (`.tolerance`, `.after_s`, or "" for the entry) and why.
fn resolve_declared(spec: &OutcomeSpec) -> Result<Declared, (&'static str, String)> {
    if let Some(tolerance) = spec.tolerance.filter(|t| !(t.is_finite() && *t > 0.0)) {
        return Err((".tolerance", format!("tolerance = {tolerance:?} must be a positive finite number (in the unit of `value`)")));
    }
    if !(spec.after_s.is_finite() && spec.after_s >= 0.0) {
        return Err((".after_s", format!("after_s = {:?} must be a finite time ≥ 0 s", spec.after_s)));
    }
    resolve_watch(spec).map_err(|m| ("", m))
}

/// The watch of a declared outcome whose tolerance and start are checked.
fn resolve_watch(spec: &OutcomeSpec) -> Result<Declared, String> {
    let need = |value: Option<f64>, key: &str| value.filter(|v| v.is_finite()).ok_or_else(|| format!("a {:?} outcome needs a finite `{key}`", spec.kind));
    if spec.name.is_empty() || spec.name.contains([',', '"', '\n', '.', '[']) {
        return Err(format!("outcome name `{}` must be non-empty, without commas, quotes, dots or brackets", spec.name));
    }
    let watch = match spec.kind {
        OutcomeKind::TimeToAltitude => Watch::time_to(WatchKind::Altitude, need(spec.value, "value")?, need(spec.tolerance, "tolerance")?, spec.after_s),
        OutcomeKind::TimeToAirspeed => Watch::time_to(WatchKind::Airspeed, need(spec.value, "value")?, need(spec.tolerance, "tolerance")?, spec.after_s),
        OutcomeKind::TimeToHeading => Watch::time_to(
            WatchKind::Heading,
            need(spec.value, "value")?.to_radians(),
            need(spec.tolerance, "tolerance")?.to_radians(),
            spec.after_s,
        ),
        OutcomeKind::Max | OutcomeKind::Min => {
            let quantity = spec.quantity.as_deref().ok_or("a max or min outcome needs `quantity`, a state name")?;
            let index = state_index(quantity).ok_or_else(|| format!("no state `{quantity}`; states: {}", STATE_FIELDS.join(", ")))?;
            Watch::extreme(if spec.kind == OutcomeKind::Max { WatchKind::Max(index) } else { WatchKind::Min(index) })
        }
    };
    Ok(Declared { name: spec.name.clone(), watch })
}

/// The autopilot's final altitude, airspeed and heading targets (after every scheduled
/// change), each timed from the change that set it; NaN watches where there is none.
fn target_watches(plan: &ControlPlan) -> [Watch; 3] {
    let none = |kind| Watch::time_to(kind, f64::NAN, 0.0, f64::INFINITY);
    let Some(autopilot) = &plan.autopilot else {
        return [none(WatchKind::Altitude), none(WatchKind::SpeedTarget(crate::model::airspeed::SpeedTarget::Tas(f64::NAN))), none(WatchKind::Heading)];
    };
    let changes = std::iter::once((0.0, autopilot.targets)).chain(autopilot.schedule.iter().map(|c| (c.at_s, c.targets)));
    let last = |pick: fn(&AutopilotTargets) -> bool| changes.clone().rfind(|(_, t)| pick(t));
    let finals = autopilot.targets_at(f64::INFINITY);
    let altitude = match (finals.altitude_m, last(|t| t.altitude_m.is_some() || t.vertical_speed_mps.is_some())) {
        (Some(h), Some((at, _))) => Watch::time_to(WatchKind::Altitude, h, ALTITUDE_TOLERANCE_M, at),
        _ => none(WatchKind::Altitude),
    };
    let speed = match (finals.airspeed, last(|t| t.airspeed.is_some())) {
        (Some(spec), Some((at, _))) => Watch::time_to(WatchKind::SpeedTarget(crate::model::airspeed::SpeedTarget::new(spec)), 0.0, AIRSPEED_TOLERANCE_MPS, at),
        _ => none(WatchKind::SpeedTarget(crate::model::airspeed::SpeedTarget::Tas(f64::NAN))),
    };
    let heading = match (finals.heading_rad, last(|t| t.heading_rad.is_some() || t.bank_rad.is_some())) {
        (Some(psi), Some((at, _))) => Watch::time_to(WatchKind::Heading, psi, HEADING_TOLERANCE_RAD, at),
        _ => none(WatchKind::Heading),
    };
    [altitude, speed, heading]
}
