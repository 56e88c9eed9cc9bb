//! The closed-form straight-and-level trim of SPEC_NOTES §4.
//!
//! With γ1 = γ2 = p = q = 0, α̇ = 0 and no flaps, L = W and M = 0 give (eqs 1.46–1.47)
//! α = W l_T/(Q S_W a_W l) and C_LT = S_W l_W C_LW/(S_T l_T), so
//! δ_T = C_LT/a_T − (1 − ε_α) α (eq 1.53); then D = N fixes the nett-thrust ratio
//! r = D/(n_eng δ X_max) and ω solves eq 1.31 on its upper branch.

use super::{Condition, TrimError, TrimPoint, check_aero_limits, check_thrust, flight_condition, trim_point};
use crate::aero::lift_slope::wing_lift_slope_per_rad;
use crate::airspeed::SpeedSpec;
use crate::propulsion::{self, ThrustKind};
use crate::{Controls, FlightModel, State, environment};

/// α and δ_T of the closed form at a condition, rad.
fn alpha_and_tail_rad(model: &FlightModel, condition: &Condition) -> (f64, f64) {
    let c = &model.aero;
    let atmosphere = environment::evaluate(condition.altitude_m, &model.environment).atmosphere;
    let qbar = 0.5 * atmosphere.density_kgpm3 * condition.airspeed_mps * condition.airspeed_mps;
    let wing_slope = wing_lift_slope_per_rad(c.wing_aspect_ratio, condition.mach, c.wing_slope_ratio);
    let tail_slope = wing_lift_slope_per_rad(c.tail_aspect_ratio, condition.mach, c.tail_slope_ratio);
    let length_m = c.wing_ahead_of_cg_m + c.tail_behind_cg_m;
    let weight_n = model.weight_n(condition.altitude_m);
    let alpha_rad = weight_n * c.tail_behind_cg_m / (qbar * c.wing_area_m2 * wing_slope * length_m);
    let wing_lift_coefficient = wing_slope * alpha_rad;
    let tail_lift_coefficient =
        c.wing_area_m2 * c.wing_ahead_of_cg_m * wing_lift_coefficient / (c.tail_area_m2 * c.tail_behind_cg_m);
    let tail_rad = tail_lift_coefficient / tail_slope - (1.0 - c.downwash_gradient_at(wing_slope)) * alpha_rad;
    (alpha_rad, tail_rad)
}

/// The wings-level state at a condition with a given α and ω.
fn level_state(condition: &Condition, alpha_rad: f64, omega: f64) -> State {
    State {
        airspeed_mps: condition.airspeed_mps,
        alpha_rad,
        altitude_m: condition.altitude_m,
        engine_speed: omega,
        ..State::default()
    }
}

/// SPEC_NOTES §4 closed-form level trim at geometric altitude `altitude_m` and `speed`.
///
/// Valid for the chapter's simple engine (eq 1.31) with any aerodynamic or gravity option:
/// the drag at L = W is taken from [`FlightModel::physics`], so the drag variant, the
/// inverse-square g and the downwash Mach factor are all honoured (the tail q term is
/// irrelevant at q = 0). Returns [`TrimError::ClosedFormNotApplicable`] for the
/// Bartel–Young engine.
pub fn closed_form_level_trim(model: &FlightModel, altitude_m: f64, speed: SpeedSpec) -> Result<TrimPoint, TrimError> {
    if model.engine.kind() != ThrustKind::Simple {
        let reason = "the eq 1.31 quadratic needs the chapter's simple engine".to_string();
        return Err(TrimError::ClosedFormNotApplicable { reason });
    }
    let condition = flight_condition(model, altitude_m, speed)?;
    let (alpha_rad, tail_rad) = alpha_and_tail_rad(model, &condition);
    check_aero_limits(model, alpha_rad, tail_rad)?;
    let mut controls = Controls { tail_rad, ..Controls::default() };
    // Drag at L = W from the model itself (α̇ = 0 here, so L = W exactly).
    let physics = model.physics(&level_state(&condition, alpha_rad, 1.0), &controls);
    let delta_rel = physics.outputs.environment.atmosphere.delta_rel;
    let thrust_ratio = physics.interface.drag_n / (model.engine.count * delta_rel * model.engine.max_gross_thrust_n);
    // No real root: the thrust needed is below the minimum of eq 1.31 (so below idle too);
    // ω = 0 then stands for "below idle" in the thrust check.
    let omega = propulsion::speed_for_thrust_ratio(thrust_ratio, condition.mach, &model.engine).unwrap_or(0.0);
    controls.fuel_demand = propulsion::fuel_flow_ratio(omega);
    let state = level_state(&condition, alpha_rad, omega);
    check_thrust(model, &state, &controls)?;
    Ok(trim_point(model, state, controls, 0))
}
