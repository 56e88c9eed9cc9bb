//! One aircraft, one fixed step: integrate, then check the model's validity and the ground.
//!
//! The kernel shared by the ECS motion system and the plain hand-written loop of the
//! benchmarks, so the two measure the same work. No allocation, no I/O.

use crate::integrator::Integrator;
use crate::model::environment::{self, MAX_GEOPOTENTIAL_M};
use crate::model::propulsion::IDLE_SPEED;
use crate::model::{Controls, FlightModel, State};

/// Mach number above which the model's accuracy is questionable (chapter targets 0.85).
pub const MACH_WARNING: f64 = 0.85;
/// Mach number at which the model stops being defined (eqs 1.41, 1.78): a hard limit.
pub const MACH_LIMIT: f64 = 1.0;

/// Where an aircraft is in its life. Only `Flying` aircraft are stepped.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
#[serde(rename_all = "snake_case")]
#[repr(u8)]
pub enum FlightStatus {
    #[default]
    Flying = 0,
    /// Ground contact (h ≤ 0): frozen at the contact point.
    Landed = 1,
    /// Reached a hard validity limit (Mach ≥ 1): frozen at the last valid state.
    LimitExceeded = 2,
    /// The state became non-finite: frozen at the last finite state.
    Diverged = 3,
}

/// Validity warnings, set once when first seen (bits of [`Health::warnings`]).
pub mod warning {
    /// Geopotential altitude above 20 km (ISA model undefined, eq 1.10).
    pub const ABOVE_CEILING: u8 = 1 << 0;
    /// Mach above 0.85.
    pub const HIGH_MACH: u8 = 1 << 1;
    /// Engine speed ω below flight idle 0.325 (engine model invalid).
    pub const ENGINE_BELOW_RANGE: u8 = 1 << 2;
    /// Every warning bit.
    pub const ALL: u8 = ABOVE_CEILING | HIGH_MACH | ENGINE_BELOW_RANGE;
}

/// Status and validity record of one aircraft.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Health {
    pub status: FlightStatus,
    /// Warning bits seen so far (never cleared).
    pub warnings: u8,
    /// Time at which `status` left `Flying` (interpolated for ground contact), s.
    pub status_time_s: f64,
}

/// What one step changed for the event log.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct StepChange {
    /// The status left `Flying` in this step.
    pub status_changed: bool,
    /// Warning bits first seen in this step.
    pub new_warnings: u8,
}

impl StepChange {
    /// True when the step produced anything for the event log.
    #[inline]
    pub fn any(&self) -> bool {
        self.status_changed || self.new_warnings != 0
    }
}

/// Advances one aircraft from `time_s` by `dt_s` unless it is no longer flying.
#[inline]
pub fn advance(
    model: &FlightModel,
    integrator: Integrator,
    dt_s: f64,
    time_s: f64,
    state: &mut State,
    controls: &Controls,
    health: &mut Health,
) -> StepChange {
    if health.status != FlightStatus::Flying {
        return StepChange::default();
    }
    let next = integrator.step(model, state, controls, dt_s);
    let end_time_s = time_s + dt_s;
    let mut change = StepChange::default();
    if !next.is_finite() {
        return stop(health, FlightStatus::Diverged, end_time_s);
    }
    let geopotential_m = environment::geopotential_from_geometric_m(next.altitude_m);
    let mach = next.airspeed_mps / speed_of_sound_at(geopotential_m);
    if !(mach < MACH_LIMIT) {
        *state = next;
        return stop(health, FlightStatus::LimitExceeded, end_time_s);
    }
    if next.altitude_m <= 0.0 {
        let fraction = state.altitude_m / (state.altitude_m - next.altitude_m);
        let contact_fraction = if fraction.is_finite() { fraction.clamp(0.0, 1.0) } else { 1.0 };
        *state = interpolate(state, &next, contact_fraction);
        state.altitude_m = 0.0;
        return stop(health, FlightStatus::Landed, time_s + contact_fraction * dt_s);
    }
    *state = next;
    let warnings = warnings_of(state, geopotential_m, mach);
    change.new_warnings = warnings & !health.warnings;
    health.warnings |= warnings;
    change
}

/// Marks the aircraft stopped with `status` at `time_s`.
#[inline]
fn stop(health: &mut Health, status: FlightStatus, time_s: f64) -> StepChange {
    health.status = status;
    health.status_time_s = time_s;
    StepChange { status_changed: true, new_warnings: 0 }
}

/// Speed of sound at a geopotential altitude, m/s (eqs 1.10, 1.15).
#[inline]
fn speed_of_sound_at(geopotential_m: f64) -> f64 {
    let temperature = environment::temperature_k(geopotential_m);
    (environment::GAMMA_AIR * environment::R_AIR * temperature).sqrt()
}

/// Warning bits that apply to a state at geopotential altitude H and Mach M.
#[inline]
pub fn warnings_of(state: &State, geopotential_m: f64, mach: f64) -> u8 {
    let mut bits = 0;
    if geopotential_m > MAX_GEOPOTENTIAL_M {
        bits |= warning::ABOVE_CEILING;
    }
    if mach > MACH_WARNING {
        bits |= warning::HIGH_MACH;
    }
    if state.engine_speed < IDLE_SPEED - 1e-9 {
        bits |= warning::ENGINE_BELOW_RANGE;
    }
    bits
}

/// Linear interpolation between two states.
#[inline]
fn interpolate(from: &State, to: &State, fraction: f64) -> State {
    let (a, b) = (from.to_array(), to.to_array());
    State::from_array(std::array::from_fn(|i| a[i] + fraction * (b[i] - a[i])))
}
