//! The general trim: Newton on the model's own derivative.
//!
//! Unknowns z = (α, δ_T, ω, q); residuals r = (V̇, γ̇2, q̇, α̇) of [`FlightModel::derivative`]
//! with γ1 = φ (bank), the requested γ2, p = 0 and f = f(ω) of eq 1.26. Because eq 1.36 is
//! the exact inverse of eq 1.26, ω = ω_demand(f) and ω̇ = 0 hold identically inside the
//! engine's range, so iterating on ω is iterating on the fuel demand f without the kink of
//! eq 1.26 at ω = 0.7444 (thrust is smooth in ω). The pitch rate q is solved, not assumed:
//! in a level turn it converges to g sinφ tanφ/V (SPEC_NOTES §8-I4).
//!
//! Under `bank_kinematics = "exact"` a climbing or descending turn also needs a roll rate
//! (and the aileron that holds it against the roll damping) to keep its bank: see
//! [`hold_bank_exactly`].
//!
//! The tail travel is widened during the solve (the model clamps δ_T, which would make the
//! Jacobian singular at the stop) and the solution is then checked against the aircraft's
//! real limit, so "the tail cannot balance" is reported with the deflection it would need.

use super::newton::{self, NewtonResult, NewtonSettings, NewtonStop};
use super::{
    Condition, MAX_TRIM_ALPHA_RAD, MAX_TRIM_BANK_RAD, MAX_TRIM_FLIGHT_PATH_RAD, Manoeuvre, TRIM_RESIDUAL_TOLERANCE,
    TrimError, TrimPoint, TrimRequest, check_aero_limits, check_thrust, flight_condition, least_thrust_speed,
    thrust_at_n, trim_point,
};
use crate::aircraft::BankKinematics;
use crate::propulsion;
use crate::{Controls, FlightModel, State, environment};

/// Number of unknowns (α, δ_T, ω, q).
const UNKNOWNS: usize = 4;
/// Box of the iteration: α and δ_T in rad, ω, q in rad/s. Reaching a bound means no
/// equilibrium exists on that side.
const ALPHA_BOUND_RAD: f64 = 0.6;
const TAIL_BOUND_RAD: f64 = 0.7;
const OMEGA_UPPER_BOUND: f64 = 1.8;
const PITCH_RATE_BOUND_RADPS: f64 = 1.0;

/// The fixed part of the problem: condition, angles, flap.
#[derive(Clone, Copy, Debug)]
struct Problem {
    condition: Condition,
    bank_rad: f64,
    flight_path_rad: f64,
    heading_rad: f64,
    flap_rad: f64,
}

impl Problem {
    fn state(&self, z: &[f64; UNKNOWNS]) -> State {
        State {
            airspeed_mps: self.condition.airspeed_mps,
            bank_rad: self.bank_rad,
            flight_path_rad: self.flight_path_rad,
            heading_rad: self.heading_rad,
            pitch_rate_radps: z[3],
            alpha_rad: z[0],
            altitude_m: self.condition.altitude_m,
            engine_speed: z[2],
            ..State::default()
        }
    }

    fn controls(&self, z: &[f64; UNKNOWNS]) -> Controls {
        Controls { fuel_demand: propulsion::fuel_flow_ratio(z[2]), tail_rad: z[1], aileron_rad: 0.0, flap_rad: self.flap_rad }
    }

    /// r(z) = (V̇, γ̇2, q̇, α̇).
    fn residuals(&self, model: &FlightModel, z: &[f64; UNKNOWNS]) -> [f64; UNKNOWNS] {
        let d = model.derivative(&self.state(z), &self.controls(z));
        [d.airspeed_mps, d.flight_path_rad, d.pitch_rate_radps, d.alpha_rad]
    }
}

fn check_angle(field: &'static str, value: f64, limit: f64) -> Result<(), TrimError> {
    if !value.is_finite() || value.abs() > limit {
        let reason = format!("must be finite and within ±{limit} rad");
        return Err(TrimError::InvalidRequest { field, value, reason });
    }
    Ok(())
}

/// Bank angle of the request, rad: given, or from a coordinated turn rate via
/// tan φ = V γ̇3/g (eq 1.7 with γ̇2 = 0).
fn bank_rad(model: &FlightModel, request: &TrimRequest, condition: &Condition) -> Result<f64, TrimError> {
    let bank = match request.manoeuvre {
        Manoeuvre::Straight => 0.0,
        Manoeuvre::Bank(bank) => bank,
        Manoeuvre::TurnRate(rate) => {
            if !rate.is_finite() {
                let reason = "must be a finite number".into();
                return Err(TrimError::InvalidRequest { field: "turn_rate_radps", value: rate, reason });
            }
            let gravity = environment::gravity_mps2(condition.altitude_m, model.environment.gravity);
            crate::maths::atan(condition.airspeed_mps * rate / gravity)
        }
    };
    check_angle("bank_rad", bank, MAX_TRIM_BANK_RAD)?;
    Ok(bank)
}

fn problem(model: &FlightModel, request: &TrimRequest) -> Result<Problem, TrimError> {
    let condition = flight_condition(model, request.altitude_m, request.speed)?;
    check_angle("flight_path_rad", request.flight_path_rad, MAX_TRIM_FLIGHT_PATH_RAD)?;
    check_angle("heading_rad", request.heading_rad, 1e6)?;
    check_angle("flap_rad", request.flap_rad, model.aero.flap.max_deflection_rad)?;
    Ok(Problem {
        condition,
        bank_rad: bank_rad(model, request, &condition)?,
        flight_path_rad: request.flight_path_rad,
        heading_rad: request.heading_rad,
        flap_rad: request.flap_rad,
    })
}

/// ω at which the nett thrust is smallest at this condition. Below it eq 1.31 has its
/// non-physical lower branch, so the iteration stays above.
fn minimum_thrust_speed(model: &FlightModel, problem: &Problem) -> f64 {
    let z = [0.0, 0.0, 0.8, 0.0];
    least_thrust_speed(model, &problem.state(&z), &problem.controls(&z), 0.0, 1.0)
}

/// Starting point: α scaled from the model's lift at 0.05 rad, δ_T = 0, ω = 0.8 and the
/// coordinated-turn pitch rate g sinφ tanφ/V (a guess only; q is solved).
fn initial_guess(model: &FlightModel, problem: &Problem, omega_min: f64) -> [f64; UNKNOWNS] {
    let probe_alpha = 0.05;
    let z = [probe_alpha, 0.0, 0.8, 0.0];
    let physics = model.physics(&problem.state(&z), &problem.controls(&z));
    let gravity = physics.interface.gravity_mps2;
    let (sin_bank, cos_bank) = crate::maths::sin_cos(problem.bank_rad);
    let lift_needed = model.weight_n(problem.condition.altitude_m) * crate::maths::sin_cos(problem.flight_path_rad).1 / cos_bank;
    let alpha = (probe_alpha * lift_needed / physics.interface.lift_n).clamp(-0.5, 0.5);
    let pitch_rate = gravity * sin_bank * sin_bank / cos_bank / problem.condition.airspeed_mps;
    [alpha, 0.0, 0.8_f64.max(omega_min + 0.05), pitch_rate]
}

fn settings(omega_min: f64) -> NewtonSettings<UNKNOWNS> {
    NewtonSettings {
        difference_steps: [1e-7, 1e-7, 1e-7, 1e-8],
        max_steps: [0.1, 0.1, 0.2, 0.05],
        lower_bounds: [-ALPHA_BOUND_RAD, -TAIL_BOUND_RAD, omega_min, -PITCH_RATE_BOUND_RADPS],
        upper_bounds: [ALPHA_BOUND_RAD, TAIL_BOUND_RAD, OMEGA_UPPER_BOUND, PITCH_RATE_BOUND_RADPS],
        residual_tolerance: TRIM_RESIDUAL_TOLERANCE,
        max_iterations: 60,
    }
}

/// The thrust error at the last iterate with ω forced to `omega` (the thrust needed,
/// N − m V̇ = D + W sin γ2, does not depend on ω).
fn thrust_error(model: &FlightModel, problem: &Problem, z: &[f64; UNKNOWNS], omega: f64) -> Option<TrimError> {
    let forced = [z[0], z[1], omega, z[3]];
    check_thrust(model, &problem.state(&forced), &problem.controls(&forced)).err()
}

/// True when a solve ended at a root (or stalled within 100 × the tolerance of one).
fn is_converged<const N: usize>(result: &NewtonResult<N>) -> bool {
    result.stop == NewtonStop::Converged || (result.stop == NewtonStop::Stalled && result.residual_norm <= 100.0 * TRIM_RESIDUAL_TOLERANCE)
}

/// Unknowns of the balance with the engine pinned at full power: (α, δ_T, q).
const PINNED_UNKNOWNS: usize = 3;
/// α box of that balance, rad: wider than the trim's, so that far beyond validity (the lift
/// is linear in α, eq 1.46) it still finds the α needed, to report it.
const PINNED_ALPHA_BOUND_RAD: f64 = 1.5;

/// The lift and moment balance (γ̇2 = q̇ = α̇ = 0) with ω pinned at full power, solved for
/// (α, δ_T, q) from the starting guess: the α and tail the condition truly needs whatever
/// the thrust, so a failure can quote the real requirement, not the last iterate.
fn balance_at_full_power(model: &FlightModel, problem: &Problem, start: &[f64; UNKNOWNS], omega_min: f64) -> NewtonResult<PINNED_UNKNOWNS> {
    let full = |y: &[f64; PINNED_UNKNOWNS]| [y[0], y[1], 1.0, y[2]];
    let residuals = |y: &[f64; PINNED_UNKNOWNS]| {
        let r = problem.residuals(model, &full(y));
        [r[1], r[2], r[3]]
    };
    let four = settings(omega_min);
    let pinned = |values: [f64; UNKNOWNS]| [values[0], values[1], values[3]];
    let settings = NewtonSettings {
        difference_steps: pinned(four.difference_steps),
        max_steps: pinned(four.max_steps),
        lower_bounds: [-PINNED_ALPHA_BOUND_RAD, four.lower_bounds[1], four.lower_bounds[3]],
        upper_bounds: [PINNED_ALPHA_BOUND_RAD, four.upper_bounds[1], four.upper_bounds[3]],
        residual_tolerance: four.residual_tolerance,
        max_iterations: four.max_iterations,
    };
    newton::solve(residuals, pinned(*start), &settings)
}

/// Why no equilibrium exists, from the balance at full power: the α it needs when beyond
/// validity (or beyond the iteration's box), else the thrust it needs, D + W sin γ2 =
/// N − m V̇ (eq 1.7), against full power. `None` when that balance has no solution either.
fn full_power_diagnosis(model: &FlightModel, problem: &Problem, omega_min: f64) -> Option<TrimError> {
    let balance = balance_at_full_power(model, problem, &initial_guess(model, problem, omega_min), omega_min);
    let [alpha_rad, tail_rad, pitch_rate_radps] = balance.unknowns;
    let at_bound = (alpha_rad.abs() - PINNED_ALPHA_BOUND_RAD).abs() < 1e-9;
    if at_bound || (is_converged(&balance) && alpha_rad.abs() > MAX_TRIM_ALPHA_RAD) {
        return Some(TrimError::AlphaTooLarge { alpha_rad, limit_rad: MAX_TRIM_ALPHA_RAD });
    }
    if !is_converged(&balance) {
        return None;
    }
    let z = [alpha_rad, tail_rad, 1.0, pitch_rate_radps];
    let (state, controls) = (problem.state(&z), problem.controls(&z));
    let max_thrust_n = thrust_at_n(model, &state, &controls, 1.0);
    let thrust_needed_n = max_thrust_n - model.motion.mass_kg * model.derivative(&state, &controls).airspeed_mps;
    (thrust_needed_n > max_thrust_n).then_some(TrimError::ThrustInsufficient { thrust_needed_n, max_thrust_n })
}

/// Names the reason an unconverged iteration stopped, from the bound it ran into: at the α
/// bound or beyond full power, the balance at full power says what is truly needed.
fn diagnose(model: &FlightModel, problem: &Problem, result: &NewtonResult<UNKNOWNS>, omega_min: f64) -> TrimError {
    let [alpha, tail, omega, _] = result.unknowns;
    let at = |value: f64, bound: f64| (value.abs() - bound).abs() < 1e-9;
    if (at(alpha, ALPHA_BOUND_RAD) || omega >= OMEGA_UPPER_BOUND - 1e-9)
        && let Some(error) = full_power_diagnosis(model, problem, omega_min)
    {
        return error;
    }
    if at(alpha, ALPHA_BOUND_RAD) {
        return TrimError::AlphaTooLarge { alpha_rad: alpha, limit_rad: MAX_TRIM_ALPHA_RAD };
    }
    if at(tail, TAIL_BOUND_RAD) {
        return TrimError::TailCannotBalance { tail_rad: tail, limit_rad: TAIL_BOUND_RAD };
    }
    let forced_speed = if omega >= OMEGA_UPPER_BOUND - 1e-9 {
        Some(OMEGA_UPPER_BOUND)
    } else if omega <= omega_min + 1e-9 && result.residuals[0] > 0.0 {
        Some(0.0)
    } else {
        None
    };
    if let Some(error) = forced_speed.and_then(|speed| thrust_error(model, problem, &result.unknowns, speed)) {
        return error;
    }
    TrimError::NotConverged {
        iterations: result.iterations,
        residual_norm: result.residual_norm,
        detail: format!("{:?} at alpha {alpha:.4} rad, tail {tail:.4} rad, omega {omega:.4}", result.stop),
    }
}

/// Trims the aircraft for `request` by Newton's method on the model's derivative.
///
/// Steady straight flight at any γ2 (`Manoeuvre::Straight`), or a steady coordinated turn
/// at a bank angle or turn rate. Works for every model option and both engine models.
/// Errors name the reason no equilibrium exists (see [`TrimError`]).
pub fn trim(model: &FlightModel, request: &TrimRequest) -> Result<TrimPoint, TrimError> {
    let problem = problem(model, request)?;
    let mut wide = *model;
    wide.aero.tail_max_deflection_rad = f64::INFINITY;
    let omega_min = minimum_thrust_speed(&wide, &problem);
    let start = initial_guess(&wide, &problem, omega_min);
    let result = newton::solve(|z| problem.residuals(&wide, z), start, &settings(omega_min));
    if !is_converged(&result) {
        return Err(diagnose(&wide, &problem, &result, omega_min));
    }
    let z = result.unknowns;
    check_aero_limits(model, z[0], z[1])?;
    check_thrust(&wide, &problem.state(&z), &problem.controls(&z))?;
    if !needs_roll_rate(model, &problem) {
        return Ok(trim_point(model, problem.state(&z), problem.controls(&z), result.iterations));
    }
    let (state, controls, iterations) = hold_bank_exactly(model, &problem, z, omega_min)?;
    check_aero_limits(model, state.alpha_rad, controls.tail_rad)?;
    check_aileron(model, controls.aileron_rad)?;
    check_thrust(&wide, &state, &controls)?;
    Ok(trim_point(model, state, controls, result.iterations + iterations))
}

/// Unknowns of the exact-bank trim: (α, δ_T, ω, q, p, δ_A).
const EXACT_UNKNOWNS: usize = 6;

/// True when the bank of the trim is held only with a roll rate: `bank_kinematics =
/// "exact"` (SPEC_NOTES §0 #10, γ̇1 = p + γ̇3 sin γ2) in a climbing or descending turn.
fn needs_roll_rate(model: &FlightModel, problem: &Problem) -> bool {
    model.motion.bank_kinematics == BankKinematics::Exact && problem.bank_rad != 0.0 && problem.flight_path_rad != 0.0
}

/// The equilibrium under exact bank kinematics: γ̇1 = p + γ̇3 sin γ2 = 0 needs the roll rate
/// p = −γ̇3 sin γ2, and p meets the wing's roll damping (eq 1.63, C_K = −a p′ I2), which the
/// ailerons balance (eq 1.72) so that ṗ = K/J1 = 0. Newton on (α, δ_T, ω, q, p, δ_A) with
/// residuals (V̇, γ̇2, q̇, α̇, γ̇1, ṗ), from the p = 0 solution `z`.
fn hold_bank_exactly(model: &FlightModel, problem: &Problem, z: [f64; UNKNOWNS], omega_min: f64) -> Result<(State, Controls, usize), TrimError> {
    let mut wide = *model;
    wide.aero.tail_max_deflection_rad = f64::INFINITY;
    wide.aero.aileron.max_deflection_rad = f64::INFINITY;
    let state = |y: &[f64; EXACT_UNKNOWNS]| State { roll_rate_radps: y[4], ..problem.state(&[y[0], y[1], y[2], y[3]]) };
    let controls = |y: &[f64; EXACT_UNKNOWNS]| Controls { aileron_rad: y[5], ..problem.controls(&[y[0], y[1], y[2], y[3]]) };
    let residuals = |y: &[f64; EXACT_UNKNOWNS]| {
        let d = wide.derivative(&state(y), &controls(y));
        [d.airspeed_mps, d.flight_path_rad, d.pitch_rate_radps, d.alpha_rad, d.bank_rad, d.roll_rate_radps]
    };
    let heading_rate = wide.derivative(&problem.state(&z), &problem.controls(&z)).heading_rad;
    let start = [z[0], z[1], z[2], z[3], -heading_rate * crate::maths::sin_cos(problem.flight_path_rad).0, 0.0];
    let four = settings(omega_min);
    let widen = |four: [f64; UNKNOWNS], p: f64, aileron: f64| [four[0], four[1], four[2], four[3], p, aileron];
    let settings = NewtonSettings {
        difference_steps: widen(four.difference_steps, 1e-8, 1e-7),
        max_steps: widen(four.max_steps, 0.05, 0.1),
        lower_bounds: widen(four.lower_bounds, -PITCH_RATE_BOUND_RADPS, -TAIL_BOUND_RAD),
        upper_bounds: widen(four.upper_bounds, PITCH_RATE_BOUND_RADPS, TAIL_BOUND_RAD),
        residual_tolerance: four.residual_tolerance,
        max_iterations: four.max_iterations,
    };
    let result = newton::solve(residuals, start, &settings);
    if !is_converged(&result) {
        let detail = format!("{:?} holding the bank with exact kinematics, p {:.6} rad/s, aileron {:.6} rad", result.stop, result.unknowns[4], result.unknowns[5]);
        return Err(TrimError::NotConverged { iterations: result.iterations, residual_norm: result.residual_norm, detail });
    }
    Ok((state(&result.unknowns), controls(&result.unknowns), result.iterations))
}

/// The ailerons' deflection holding the roll rate must lie within their travel.
fn check_aileron(model: &FlightModel, aileron_rad: f64) -> Result<(), TrimError> {
    let limit_rad = model.aero.aileron.max_deflection_rad;
    if aileron_rad.abs() > limit_rad {
        return Err(TrimError::AileronCannotHold { aileron_rad, limit_rad });
    }
    Ok(())
}
