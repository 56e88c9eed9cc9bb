//! Trim: equilibrium points of the Simple Flight Model (SPEC_NOTES §4 "level trim", §6).
//!
//! - [`closed_form_level_trim`]: the closed form of SPEC_NOTES §4 (α = W l_T/(Q S_W a_W l),
//!   δ_T from M = 0, ω from the eq 1.31 quadratic) for straight and level flight with the
//!   chapter's simple engine.
//! - [`trim`]: a general Newton solver (central-difference Jacobian, backtracking line
//!   search) for steady straight flight at any flight-path angle γ2 and for steady
//!   coordinated turns, for any model options and either engine model.
//!
//! Both evaluate the physics only through [`FlightModel::physics`] and
//! [`FlightModel::derivative`] (one source of truth), and both check the equilibrium against
//! the model's validity and the aircraft's limits, returning a typed [`TrimError`] naming
//! the reason when none exists.

mod general;
mod level;
pub mod newton;

pub use general::trim;
pub use level::closed_form_level_trim;

use crate::airspeed::{self, SpeedSpec};
use crate::environment::{self, MAX_GEOPOTENTIAL_M};
use crate::propulsion::IDLE_SPEED;
use crate::{Controls, FlightModel, State};

/// Largest |α| accepted at trim, rad. The model has no stall (SPEC_NOTES §2.5: valid for
/// |α| ≲ 10°); 0.3 rad = 17° is the outer edge of plausibility.
pub const MAX_TRIM_ALPHA_RAD: f64 = crate::validity::MAX_ALPHA_RAD;
/// Largest trim Mach number (SPEC_NOTES §3: the model is valid to about M 0.9; eq 1.41 and
/// 1.78 break at M = 1).
pub const MAX_TRIM_MACH: f64 = 0.9;
/// Largest |bank| of a trimmed turn, rad (85°; the load factor is then 11.5).
pub const MAX_TRIM_BANK_RAD: f64 = 85.0 * std::f64::consts::PI / 180.0;
/// Largest |γ2| of a trimmed straight climb or descent, rad (30°).
pub const MAX_TRIM_FLIGHT_PATH_RAD: f64 = std::f64::consts::FRAC_PI_6;
/// Residual norm below which a Newton trim counts as converged.
pub const TRIM_RESIDUAL_TOLERANCE: f64 = 1e-11;

/// The manoeuvre to trim for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Manoeuvre {
    /// Wings level, γ1 = 0.
    Straight,
    /// Coordinated turn at a bank angle γ1, rad (> 0 right turn).
    Bank(f64),
    /// Coordinated turn at a turn rate γ̇3, rad/s; the bank follows from tan φ = V γ̇3 / g.
    TurnRate(f64),
}

/// What to trim: altitude, speed, flight-path angle and manoeuvre.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrimRequest {
    /// Geometric altitude h, m (the state; the atmosphere sees H = r0 h/(r0 + h)).
    pub altitude_m: f64,
    pub speed: SpeedSpec,
    /// γ2, rad (> 0 climbing).
    pub flight_path_rad: f64,
    pub manoeuvre: Manoeuvre,
    /// Flap deflection held during the trim, rad (> 0 TE down).
    pub flap_rad: f64,
    /// Heading γ3 of the returned state, rad (no effect on the equilibrium).
    pub heading_rad: f64,
}

impl TrimRequest {
    /// Straight and level flight at a geometric altitude and speed, flaps up.
    pub fn level(altitude_m: f64, speed: SpeedSpec) -> Self {
        TrimRequest { altitude_m, speed, flight_path_rad: 0.0, manoeuvre: Manoeuvre::Straight, flap_rad: 0.0, heading_rad: 0.0 }
    }

    /// The same request in a coordinated turn at bank `bank_rad`.
    pub fn with_bank(self, bank_rad: f64) -> Self {
        TrimRequest { manoeuvre: Manoeuvre::Bank(bank_rad), ..self }
    }

    /// The same request on flight-path angle `flight_path_rad`.
    pub fn with_flight_path(self, flight_path_rad: f64) -> Self {
        TrimRequest { flight_path_rad, ..self }
    }
}

/// Why no trim was returned.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TrimError {
    /// The request itself is malformed (non-finite, negative speed, …).
    #[error("invalid trim request: {field} = {value}: {reason}")]
    InvalidRequest { field: &'static str, value: f64, reason: String },
    /// The condition lies outside the model's validity (Mach, altitude).
    #[error("beyond the model's validity: {quantity} = {value} exceeds {limit}")]
    BeyondValidity { quantity: &'static str, value: f64, limit: f64 },
    /// The lift needed requires an angle of attack beyond the model's validity (too slow).
    #[error(
        "no equilibrium: alpha = {alpha_rad:.6} rad needed, beyond the model's validity of \
         ±{limit_rad} rad (too slow or too heavily loaded for this altitude)"
    )]
    AlphaTooLarge { alpha_rad: f64, limit_rad: f64 },
    /// The tail cannot balance the pitching moment within its travel.
    #[error(
        "no equilibrium: tail rotation {tail_rad:.6} rad needed to balance the pitching moment, \
         beyond the tail's travel of ±{limit_rad:.6} rad"
    )]
    TailCannotBalance { tail_rad: f64, limit_rad: f64 },
    /// The ailerons cannot hold the roll rate an exactly kinematic climbing turn needs.
    #[error(
        "no equilibrium: aileron {aileron_rad:.6} rad needed to hold the roll rate that keeps the \
         bank (exact bank kinematics), beyond the ailerons' travel of ±{limit_rad:.6} rad"
    )]
    AileronCannotHold { aileron_rad: f64, limit_rad: f64 },
    /// Even full fuel flow cannot supply the thrust needed.
    #[error(
        "no equilibrium: thrust insufficient, {thrust_needed_n:.1} N needed (drag + weight × sin γ2) \
         but the engines give at most {max_thrust_n:.1} N at full power"
    )]
    ThrustInsufficient { thrust_needed_n: f64, max_thrust_n: f64 },
    /// Even at flight idle the engines give more thrust than needed (steep descent).
    #[error(
        "no equilibrium: too much thrust at idle, {thrust_needed_n:.1} N needed but the engines \
         give at least {least_thrust_n:.1} N between flight idle and full power"
    )]
    IdleThrustTooHigh { thrust_needed_n: f64, least_thrust_n: f64 },
    /// Newton's method did not reach the tolerance.
    #[error("trim did not converge after {iterations} iterations: residual norm {residual_norm:e} ({detail})")]
    NotConverged { iterations: usize, residual_norm: f64, detail: String },
    /// The closed form does not apply to this aircraft or condition.
    #[error("the closed-form level trim does not apply: {reason}")]
    ClosedFormNotApplicable { reason: String },
}

/// An equilibrium and everything a user wants to know about it. SI units, radians.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrimPoint {
    pub state: State,
    pub controls: Controls,
    pub true_airspeed_mps: f64,
    pub equivalent_airspeed_mps: f64,
    pub calibrated_airspeed_mps: f64,
    pub mach: f64,
    pub dynamic_pressure_pa: f64,
    pub alpha_rad: f64,
    pub tail_rad: f64,
    /// f, the referred fuel-flow demand (eq 1.36).
    pub fuel_input: f64,
    /// ω, the referred engine speed (= ω_demand(f) at equilibrium).
    pub omega: f64,
    /// Ω = ω Ω_max √θ, rpm (eq 1.22).
    pub shaft_speed_rpm: f64,
    /// Fuel flow of all engines, kg/s.
    pub fuel_flow_kgps: f64,
    /// N, total nett thrust, N.
    pub thrust_n: f64,
    pub drag_n: f64,
    pub lift_n: f64,
    pub weight_n: f64,
    /// n = L/W.
    pub load_factor: f64,
    pub lift_coefficient: f64,
    pub drag_coefficient: f64,
    pub wing_lift_coefficient: f64,
    pub tail_lift_coefficient: f64,
    /// γ̇3 at the trim, rad/s.
    pub turn_rate_radps: f64,
    /// ḣ at the trim, m/s.
    pub climb_rate_mps: f64,
    /// ‖(V̇, γ̇2, q̇, α̇, ω̇)‖₂ at the returned point, in the SI units of each rate.
    pub residual_norm: f64,
    /// Newton iterations (0 for the closed form).
    pub iterations: usize,
}

/// The trim residuals r = (V̇, γ̇2, q̇, α̇, ω̇) of a derivative.
pub fn trim_residuals(derivative: &State) -> [f64; 5] {
    [
        derivative.airspeed_mps,
        derivative.flight_path_rad,
        derivative.pitch_rate_radps,
        derivative.alpha_rad,
        derivative.engine_speed,
    ]
}

/// A validated flight condition: geometric altitude, TAS and Mach.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Condition {
    pub altitude_m: f64,
    pub airspeed_mps: f64,
    pub mach: f64,
}

fn require_finite(field: &'static str, value: f64) -> Result<(), TrimError> {
    if value.is_finite() {
        return Ok(());
    }
    Err(TrimError::InvalidRequest { field, value, reason: "must be a finite number".into() })
}

fn speed_value(speed: SpeedSpec) -> (&'static str, f64) {
    match speed {
        SpeedSpec::Tas(v) => ("speed (TAS, m/s)", v),
        SpeedSpec::Eas(v) => ("speed (EAS, m/s)", v),
        SpeedSpec::Cas(v) => ("speed (CAS, m/s)", v),
        SpeedSpec::Mach(v) => ("speed (Mach)", v),
    }
}

/// Checks altitude and speed and converts the speed to TAS at that altitude.
pub(crate) fn flight_condition(model: &FlightModel, altitude_m: f64, speed: SpeedSpec) -> Result<Condition, TrimError> {
    require_finite("altitude_m", altitude_m)?;
    if altitude_m < 0.0 {
        let reason = "the ISA model starts at sea level".into();
        return Err(TrimError::InvalidRequest { field: "altitude_m", value: altitude_m, reason });
    }
    let geopotential_m = environment::geopotential_from_geometric_m(altitude_m);
    if geopotential_m > MAX_GEOPOTENTIAL_M {
        return Err(TrimError::BeyondValidity {
            quantity: "geopotential altitude H (m)",
            value: geopotential_m,
            limit: MAX_GEOPOTENTIAL_M,
        });
    }
    let (field, value) = speed_value(speed);
    require_finite(field, value)?;
    if value <= 0.0 {
        return Err(TrimError::InvalidRequest { field, value, reason: "must be positive".into() });
    }
    let atmosphere = environment::evaluate(altitude_m, &model.environment).atmosphere;
    let airspeed_mps = airspeed::true_airspeed_mps(speed, &atmosphere);
    let mach = environment::mach_number(airspeed_mps, atmosphere.speed_of_sound_mps);
    if !mach.is_finite() || mach > MAX_TRIM_MACH {
        return Err(TrimError::BeyondValidity { quantity: "Mach number", value: mach, limit: MAX_TRIM_MACH });
    }
    Ok(Condition { altitude_m, airspeed_mps, mach })
}

/// Checks the aerodynamic side of an equilibrium: |α| within validity, then the tail
/// travel.
pub(crate) fn check_aero_limits(model: &FlightModel, alpha_rad: f64, tail_rad: f64) -> Result<(), TrimError> {
    if alpha_rad.abs() > MAX_TRIM_ALPHA_RAD {
        return Err(TrimError::AlphaTooLarge { alpha_rad, limit_rad: MAX_TRIM_ALPHA_RAD });
    }
    let limit_rad = model.aero.tail_max_deflection_rad;
    if tail_rad.abs() > limit_rad {
        return Err(TrimError::TailCannotBalance { tail_rad, limit_rad });
    }
    Ok(())
}

/// Nett thrust of all engines at `state` with the engine speed replaced by `omega`, N
/// (from [`FlightModel::physics`]).
pub(crate) fn thrust_at_n(model: &FlightModel, state: &State, controls: &Controls, omega: f64) -> f64 {
    model.physics(&State { engine_speed: omega, ..*state }, controls).interface.thrust_n
}

/// The engine speed in [low, high] with the least nett thrust (ternary search: the thrust
/// of eq 1.29, and of eq 1.34 × x(ω), is a convex quadratic in ω).
pub(crate) fn least_thrust_speed(model: &FlightModel, state: &State, controls: &Controls, low: f64, high: f64) -> f64 {
    let (mut low, mut high) = (low, high);
    for _ in 0..80 {
        let (a, b) = (low + (high - low) / 3.0, high - (high - low) / 3.0);
        if thrust_at_n(model, state, controls, a) < thrust_at_n(model, state, controls, b) {
            high = b;
        } else {
            low = a;
        }
    }
    0.5 * (low + high)
}

/// Checks the engine side of an equilibrium at (x, u): the thrust needed for V̇ = 0,
/// N − m V̇, against what the engines give between flight idle (ω = 0.325) and full power.
pub(crate) fn check_thrust(model: &FlightModel, state: &State, controls: &Controls) -> Result<(), TrimError> {
    let omega = state.engine_speed;
    if (IDLE_SPEED - 1e-12..=1.0 + 1e-12).contains(&omega) {
        return Ok(());
    }
    let airspeed_rate = model.derivative(state, controls).airspeed_mps;
    let thrust_needed_n = thrust_at_n(model, state, controls, omega) - model.motion.mass_kg * airspeed_rate;
    if omega > 1.0 {
        let max_thrust_n = thrust_at_n(model, state, controls, 1.0);
        return Err(TrimError::ThrustInsufficient { thrust_needed_n, max_thrust_n });
    }
    let least_speed = least_thrust_speed(model, state, controls, IDLE_SPEED, 1.0);
    let least_thrust_n = thrust_at_n(model, state, controls, least_speed);
    Err(TrimError::IdleThrustTooHigh { thrust_needed_n, least_thrust_n })
}

/// Builds the [`TrimPoint`] at (x, u) by one evaluation of the real model.
pub(crate) fn trim_point(model: &FlightModel, state: State, controls: Controls, iterations: usize) -> TrimPoint {
    let evaluation = model.evaluate(&state, &controls);
    let outputs = &evaluation.outputs;
    let atmosphere = &outputs.environment.atmosphere;
    let speeds = airspeed::airspeeds(state.airspeed_mps, atmosphere);
    let v = &evaluation.interface;
    let weight_n = model.weight_n(state.altitude_m);
    let residual_norm = trim_residuals(&evaluation.derivative).iter().map(|r| r * r).sum::<f64>().sqrt();
    TrimPoint {
        state,
        controls,
        true_airspeed_mps: state.airspeed_mps,
        equivalent_airspeed_mps: speeds.equivalent_airspeed_mps,
        calibrated_airspeed_mps: speeds.calibrated_airspeed_mps,
        mach: outputs.mach,
        dynamic_pressure_pa: outputs.dynamic_pressure_pa,
        alpha_rad: state.alpha_rad,
        tail_rad: controls.tail_rad,
        fuel_input: controls.fuel_demand,
        omega: state.engine_speed,
        shaft_speed_rpm: state.engine_speed * model.engine.max_speed_rpm * atmosphere.theta_rel.sqrt(),
        fuel_flow_kgps: outputs.propulsion.fuel_flow_total_kgps,
        thrust_n: v.thrust_n,
        drag_n: v.drag_n,
        lift_n: v.lift_n,
        weight_n,
        load_factor: v.lift_n / weight_n,
        lift_coefficient: outputs.aero.lift_coefficient,
        drag_coefficient: outputs.aero.drag_coefficient,
        wing_lift_coefficient: outputs.aero.wing_lift_coefficient,
        tail_lift_coefficient: outputs.aero.tail_lift_coefficient,
        turn_rate_radps: evaluation.derivative.heading_rad,
        climb_rate_mps: evaluation.derivative.altitude_m,
        residual_norm,
        iterations,
    }
}
