//! Aerodynamics block: wing/tail lift with downwash and its lag, drag, pitching moment,
//! rolling moment from roll damping and ailerons, flaps (eqs 1.38–1.74).
//!
//! Evaluated in two phases around the α̇ algebraic loop (SPEC_NOTES §0 #9, §4 steps 3–12):
//! [`lift_before_lag`] gives the lift without and per unit α̇; the executive solves the loop
//! in closed form ([`crate::motion::alpha_dot_closed_form`]); [`forces`] completes
//! forces and moments with that α̇.

pub mod controls;
pub mod downwash;
pub mod drag;
pub mod lift_distribution;
pub mod lift_slope;

use super::aircraft::{AircraftDefinition, DownwashLag, DragLift};
use super::state::{Controls, State};
use crate::maths::Real;

/// Everything of the aerodynamics that does not depend on the flight state, computed once
/// per aircraft.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AeroConstants<R = f64> {
    pub wing_area_m2: R,
    pub wing_span_m: R,
    pub wing_chord_m: R,
    pub wing_aspect_ratio: R,
    pub wing_thickness_ratio: R,
    /// κ_W = a_2D/2π of the wing section (eq 1.40).
    pub wing_slope_ratio: R,
    pub tail_area_m2: R,
    pub tail_aspect_ratio: R,
    /// κ_T of the tail section.
    pub tail_slope_ratio: R,
    /// Eq 1.41 constants of the wing and the tail.
    pub wing_slope: lift_slope::SlopeConstants<R>,
    pub tail_slope: lift_slope::SlopeConstants<R>,
    /// 1/(πe A_W), the induced-drag factor of eq 1.43.
    pub induced_drag_factor: R,
    /// S_T/S_W.
    pub tail_to_wing_area: R,
    /// l_W, m.
    pub wing_ahead_of_cg_m: R,
    /// l_T, m.
    pub tail_behind_cg_m: R,
    /// Length behind t′ = length/V of eq 1.51, m.
    pub lag_length_m: R,
    /// ε_α of eq 1.52 (without the optional Mach factor).
    pub downwash_gradient: R,
    /// a_W at M = 0, for the optional downwash Mach factor.
    pub wing_slope_incompressible: R,
    pub downwash_mach_factor: bool,
    pub tail_q_term: bool,
    pub drag_lift: DragLift,
    /// λ of eq 1.57.
    pub uniform_fraction: R,
    /// I2(1), roll damping (eq 1.63 corrected).
    pub second_moment: R,
    pub zero_lift_drag: R,
    pub pi_e: R,
    pub korn_factor: R,
    pub flap: ControlConstants<R>,
    pub aileron: ControlConstants<R>,
    pub tail_max_deflection_rad: R,
}

/// Per control surface: α_δ, the span integral it covers, K_m, and its drag factor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlConstants<R = f64> {
    /// α_δ of eq 1.70.
    pub effectiveness: R,
    /// I0(η_O) − I0(η_I) for flaps, I1(η_O) − I1(η_I) for ailerons.
    pub span_integral: R,
    /// K_m of eq 1.73.
    pub moment_factor: R,
    /// 1.7 (c_F/c)^1.38 (S_F/S) of eq 1.68.
    pub drag_factor: R,
    pub max_deflection_rad: R,
}

impl AeroConstants {
    /// Precomputes the state-independent parts of eqs 1.40–1.74 for a validated aircraft.
    pub fn new(aircraft: &AircraftDefinition) -> Self {
        let wing = &aircraft.wing;
        let wing_span_m = wing.span_m();
        let wing_aspect_ratio = wing.aspect_ratio();
        let wing_slope_ratio = lift_slope::section_slope_ratio(wing.thickness_ratio);
        let tail_slope_ratio = lift_slope::section_slope_ratio(aircraft.tail.thickness_ratio);
        let layout = &aircraft.layout;
        let tail_behind_cg_m = aircraft.tail_behind_cg_m();
        let k_a = downwash::aspect_ratio_factor(wing_aspect_ratio);
        let k_t = downwash::tail_position_factor(layout.wing_to_tail_m, layout.tail_height_m, wing_span_m);
        let uniform_fraction = lift_distribution::uniform_fraction(lift_distribution::planform_parameter(
            wing_aspect_ratio,
            wing_slope_ratio,
        ));
        let control = |surface: &super::aircraft::ControlSurfaceDefinition, order: u32| ControlConstants {
            effectiveness: controls::flap_effectiveness(surface.chord_ratio),
            span_integral: lift_distribution::lift_integral_span(order, surface.inner_eta, surface.outer_eta, uniform_fraction),
            moment_factor: controls::moment_factor(surface.chord_ratio),
            drag_factor: drag::control_drag_factor(surface.chord_ratio, surface.outer_eta - surface.inner_eta),
            max_deflection_rad: surface.max_deflection_rad,
        };
        let options = &aircraft.options;
        AeroConstants {
            wing_area_m2: wing.area_m2,
            wing_span_m,
            wing_chord_m: wing.chord_m(),
            wing_aspect_ratio,
            wing_thickness_ratio: wing.thickness_ratio,
            wing_slope_ratio,
            tail_area_m2: aircraft.tail.area_m2,
            tail_aspect_ratio: aircraft.tail.aspect_ratio(),
            tail_slope_ratio,
            wing_slope: lift_slope::SlopeConstants::new(wing_aspect_ratio, wing_slope_ratio),
            tail_slope: lift_slope::SlopeConstants::new(aircraft.tail.aspect_ratio(), tail_slope_ratio),
            induced_drag_factor: drag::induced_drag_factor(aircraft.drag.pi_e, wing_aspect_ratio),
            tail_to_wing_area: aircraft.tail.area_m2 / wing.area_m2,
            wing_ahead_of_cg_m: layout.wing_ahead_of_cg_m,
            tail_behind_cg_m,
            lag_length_m: match options.downwash_lag {
                DownwashLag::WingToTail => layout.wing_to_tail_m,
                DownwashLag::CgToTail => tail_behind_cg_m,
            },
            downwash_gradient: downwash::downwash_gradient(k_a, k_t),
            wing_slope_incompressible: lift_slope::wing_lift_slope_per_rad(wing_aspect_ratio, 0.0, wing_slope_ratio),
            downwash_mach_factor: options.downwash_mach_factor,
            tail_q_term: options.tail_q_term,
            drag_lift: options.drag_lift,
            uniform_fraction,
            second_moment: lift_distribution::lift_integral(2, 1.0, uniform_fraction),
            zero_lift_drag: aircraft.drag.zero_lift,
            pi_e: aircraft.drag.pi_e,
            korn_factor: aircraft.drag.korn_factor,
            flap: control(&aircraft.flap, 0),
            aileron: control(&aircraft.aileron, 1),
            tail_max_deflection_rad: aircraft.tail_max_deflection_rad,
        }
    }

    /// Neutral point l_W,np = S_T l a′_T / (S_W a_W + S_T a′_T) at a Mach number, m ahead of
    /// the CG measured like l_W (SPEC_NOTES §6, §8-I15).
    pub fn neutral_point_m(&self, mach: f64) -> f64 {
        let wing_slope = lift_slope::wing_lift_slope_per_rad(self.wing_aspect_ratio, mach, self.wing_slope_ratio);
        let tail_slope = lift_slope::wing_lift_slope_per_rad(self.tail_aspect_ratio, mach, self.tail_slope_ratio);
        let tail_slope_eff = tail_slope * (1.0 - self.downwash_gradient_at(wing_slope));
        let length = self.wing_ahead_of_cg_m + self.tail_behind_cg_m;
        self.tail_area_m2 * length * tail_slope_eff / (self.wing_area_m2 * wing_slope + self.tail_area_m2 * tail_slope_eff)
    }

}

impl<R: Real> AeroConstants<R> {
    /// ε_α, with the DATCOM Mach factor a_W(M)/a_W(0) when that option is on.
    #[inline(always)]
    pub fn downwash_gradient_at(&self, wing_slope_per_rad: R) -> R {
        if self.downwash_mach_factor {
            self.downwash_gradient * wing_slope_per_rad / self.wing_slope_incompressible
        } else {
            self.downwash_gradient
        }
    }
}

crate::lane_gather!(ControlConstants { effectiveness, span_integral, moment_factor, drag_factor, max_deflection_rad });

// The aerodynamic constants of a batch, one aircraft per lane; they share the options
// (downwash Mach factor, tail q term, drag lift).
crate::lane_gather!(AeroConstants {
    wing_area_m2, wing_span_m, wing_chord_m, wing_aspect_ratio, wing_thickness_ratio, wing_slope_ratio,
    tail_area_m2, tail_aspect_ratio, tail_slope_ratio, wing_slope, tail_slope, induced_drag_factor,
    tail_to_wing_area, wing_ahead_of_cg_m, tail_behind_cg_m, lag_length_m, downwash_gradient,
    wing_slope_incompressible, uniform_fraction, second_moment, zero_lift_drag, pi_e, korn_factor,
    flap, aileron, tail_max_deflection_rad,
} shared { downwash_mach_factor, tail_q_term, drag_lift });

/// Inputs of the Aerodynamics block (Figure 1.17: ρ via Q, V, M_N, α, p, q, controls).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AeroInputs<R = f64> {
    pub dynamic_pressure_pa: R,
    pub mach: R,
    pub true_airspeed_mps: R,
    pub alpha_rad: R,
    pub roll_rate_radps: R,
    pub pitch_rate_radps: R,
    pub controls: ControlTerms<R>,
}

impl<R: Real> AeroInputs<R> {
    /// The inputs at state x, given the environment's Q and M_N and the step's control terms.
    #[inline(always)]
    pub fn at(x: &State<R>, dynamic_pressure_pa: R, mach: R, controls: ControlTerms<R>) -> Self {
        AeroInputs {
            dynamic_pressure_pa,
            mach,
            true_airspeed_mps: x.airspeed_mps,
            alpha_rad: x.alpha_rad,
            roll_rate_radps: x.roll_rate_radps,
            pitch_rate_radps: x.pitch_rate_radps,
            controls,
        }
    }
}

/// Control deflections after clamping to the aircraft's limits.
#[inline(always)]
fn limited<R: Real>(deflection_rad: R, limit_rad: R) -> R {
    deflection_rad.clamp(-limit_rad, limit_rad)
}

/// The parts of eqs 1.50 and 1.68–1.74 that depend only on the controls u. The integrator
/// holds u over a step, so these are computed once per step, not once per stage.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ControlTerms<R = f64> {
    /// δ_T after the tail's deflection limit, rad.
    pub tail_rad: R,
    /// α_δ δ_F [I0(η_O) − I0(η_I)]: eq 1.72 flap lift per unit a_W.
    pub flap_lift_per_slope: R,
    /// −α_δ δ_A [I1(η_O) − I1(η_I)]: eq 1.72 aileron ΔC_K per unit a_W.
    pub aileron_roll_per_slope: R,
    /// ΔC_D of flaps plus ailerons (eq 1.68).
    pub control_drag_coefficient: R,
}

impl<R: Real> ControlTerms<R> {
    /// Clamps the deflections to the aircraft's limits and evaluates the control factors.
    #[inline(always)]
    pub fn new(constants: &AeroConstants<R>, controls: &Controls<R>) -> Self {
        let deflections = Deflections::limited(constants, controls);
        deflections.terms(constants, deflections.flap_rad.sin_cos().0, deflections.aileron_rad.sin_cos().0)
    }
}

/// The surface deflections after the aircraft's limits, rad.
#[derive(Clone, Copy, Debug)]
struct Deflections<R = f64> {
    tail_rad: R,
    flap_rad: R,
    aileron_rad: R,
}

impl<R: Real> Deflections<R> {
    #[inline(always)]
    fn limited(c: &AeroConstants<R>, controls: &Controls<R>) -> Self {
        Deflections {
            tail_rad: limited(controls.tail_rad, c.tail_max_deflection_rad),
            flap_rad: limited(controls.flap_rad, c.flap.max_deflection_rad),
            aileron_rad: limited(controls.aileron_rad, c.aileron.max_deflection_rad),
        }
    }

    /// The control factors of eqs 1.68 and 1.72, given sin δ_F and sin δ_A.
    #[inline(always)]
    fn terms(&self, c: &AeroConstants<R>, flap_sine: R, aileron_sine: R) -> ControlTerms<R> {
        let one = R::splat(1.0);
        ControlTerms {
            tail_rad: self.tail_rad,
            flap_lift_per_slope: controls::flap_lift_increment(one, c.flap.effectiveness, self.flap_rad, c.flap.span_integral),
            aileron_roll_per_slope: controls::aileron_roll_increment(one, c.aileron.effectiveness, self.aileron_rad, c.aileron.span_integral),
            control_drag_coefficient: drag::control_drag_from_sine(c.flap.drag_factor, flap_sine)
                + drag::control_drag_from_sine(c.aileron.drag_factor, aileron_sine),
        }
    }
}

/// Phase 1 (SPEC_NOTES §4 steps 3–8): lift coefficients before the downwash lag.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LiftBeforeLag<R = f64> {
    /// a_W, per rad (eq 1.41).
    pub wing_slope_per_rad: R,
    /// a_T, per rad (eq 1.41).
    pub tail_slope_per_rad: R,
    /// C_LW = a_W α + ΔC_L,F (eqs 1.48, 1.72).
    pub wing_lift_coefficient: R,
    /// ΔC_M,F about the wing quarter-chord (eq 1.74 corrected).
    pub flap_moment_coefficient: R,
    /// C_LT0 = a_T(1 − ε_α)α + a_T δ_T (+ a_T q l_T/V with the tail q option) (eq 1.53).
    pub tail_lift_coefficient_no_lag: R,
    /// C_LT,α̇ = a_T t′ ε_α, per rad/s (eq 1.53).
    pub tail_lift_per_alpha_dot: R,
    /// L0 = Q(S_W C_LW + S_T C_LT0), N.
    pub lift_no_lag_n: R,
    /// L_α̇ = Q S_T C_LT,α̇, N per rad/s.
    pub lift_per_alpha_dot: R,
    /// 1/V, 1/(m/s), shared with phase 2.
    pub inverse_airspeed: R,
}

/// Aerodynamics phase 1: SPEC_NOTES §4 steps 3–8.
#[inline(always)]
pub fn lift_before_lag<R: Real>(constants: &AeroConstants<R>, inputs: &AeroInputs<R>) -> LiftBeforeLag<R> {
    let c = constants;
    let mach = inputs.mach;
    let wing_slope_per_rad = c.wing_slope.slope_per_rad(mach);
    let tail_slope_per_rad = c.tail_slope.slope_per_rad(mach);
    let downwash_gradient = c.downwash_gradient_at(wing_slope_per_rad);
    // Eq 1.72 (corrected): ΔC_L,F = a_W α_δ δ_F [I0(η_O) − I0(η_I)].
    let flap_lift = wing_slope_per_rad * inputs.controls.flap_lift_per_slope;
    let wing_lift_coefficient = wing_slope_per_rad * inputs.alpha_rad + flap_lift;
    let inverse_airspeed = R::splat(1.0) / inputs.true_airspeed_mps;
    let mut tail_alpha = (R::splat(1.0) - downwash_gradient) * inputs.alpha_rad + inputs.controls.tail_rad;
    if c.tail_q_term {
        tail_alpha += inputs.pitch_rate_radps * c.tail_behind_cg_m * inverse_airspeed;
    }
    let tail_lift_coefficient_no_lag = tail_slope_per_rad * tail_alpha;
    // Eq 1.51: t′ = l/V (or l_T/V); the lag term is +t′ ε_α α̇.
    let lag_time_s = c.lag_length_m * inverse_airspeed;
    let tail_lift_per_alpha_dot = tail_slope_per_rad * lag_time_s * downwash_gradient;
    let qbar = inputs.dynamic_pressure_pa;
    LiftBeforeLag {
        wing_slope_per_rad,
        tail_slope_per_rad,
        wing_lift_coefficient,
        flap_moment_coefficient: controls::flap_moment_increment(c.flap.moment_factor, flap_lift),
        tail_lift_coefficient_no_lag,
        tail_lift_per_alpha_dot,
        lift_no_lag_n: qbar * (c.wing_area_m2 * wing_lift_coefficient + c.tail_area_m2 * tail_lift_coefficient_no_lag),
        lift_per_alpha_dot: qbar * c.tail_area_m2 * tail_lift_per_alpha_dot,
        inverse_airspeed,
    }
}

/// Outputs of the Aerodynamics block (Table 1.2: L, D, M, K) and the coefficients behind them.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AeroOutputs<R = f64> {
    pub lift_n: R,
    pub drag_n: R,
    /// M: pitching moment about the CG, N·m (> 0 nose up).
    pub pitching_moment_nm: R,
    /// K: rolling moment about V, N·m (> 0 right wing down).
    pub rolling_moment_nm: R,
    /// C_L = L/(Q S_W), total.
    pub lift_coefficient: R,
    pub drag_coefficient: R,
    pub wing_lift_coefficient: R,
    pub tail_lift_coefficient: R,
    pub critical_mach: R,
    /// C_K, reference S_W b_W/2.
    pub roll_coefficient: R,
}

/// Aerodynamics phase 2 (SPEC_NOTES §4 steps 9–12): forces and moments with the loop's α̇.
#[inline(always)]
pub fn forces<R: Real>(constants: &AeroConstants<R>, inputs: &AeroInputs<R>, lift: &LiftBeforeLag<R>, alpha_dot_radps: R) -> AeroOutputs<R> {
    let c = constants;
    let qbar = inputs.dynamic_pressure_pa;
    let tail_lift_coefficient = lift.tail_lift_coefficient_no_lag + lift.tail_lift_per_alpha_dot * alpha_dot_radps;
    // Eq 1.46.
    let lift_n = qbar * (c.wing_area_m2 * lift.wing_lift_coefficient + c.tail_area_m2 * tail_lift_coefficient);
    let wing_force_per_coefficient = qbar * c.wing_area_m2;
    // C_L = L/(Q S_W) = C_LW + (S_T/S_W) C_LT, without the division.
    let lift_coefficient = lift.wing_lift_coefficient + c.tail_to_wing_area * tail_lift_coefficient;
    let polar_lift = match c.drag_lift {
        DragLift::Total => lift_coefficient,
        DragLift::Wing => lift.wing_lift_coefficient,
    };
    // Eqs 1.42–1.45 and 1.68 (flaps and ailerons).
    let critical_mach = drag::critical_mach(c.korn_factor, c.wing_thickness_ratio, polar_lift);
    let drag_coefficient = c.zero_lift_drag
        + drag::induced_drag_coefficient(polar_lift, c.induced_drag_factor)
        + drag::wave_drag_coefficient(inputs.mach, critical_mach)
        + inputs.controls.control_drag_coefficient;
    // Eq 1.47 plus the flap moment of eq 1.74 (SPEC_NOTES §2.6 gap).
    let pitching_moment_nm = qbar
        * (c.wing_area_m2 * c.wing_ahead_of_cg_m * lift.wing_lift_coefficient
            - c.tail_area_m2 * c.tail_behind_cg_m * tail_lift_coefficient
            + c.wing_area_m2 * c.wing_chord_m * lift.flap_moment_coefficient);
    // Eqs 1.61–1.63 (corrected) and 1.72: roll damping and aileron.
    let reduced_roll_rate = c.wing_span_m * 0.5 * inputs.roll_rate_radps * lift.inverse_airspeed;
    // Eq 1.72 (corrected): ΔC_K = −a_W α_δ δ_A [I1(η_O) − I1(η_I)].
    let roll_coefficient = lift_distribution::roll_damping_coefficient(lift.wing_slope_per_rad, reduced_roll_rate, c.second_moment)
        + lift.wing_slope_per_rad * inputs.controls.aileron_roll_per_slope;
    AeroOutputs {
        lift_n,
        drag_n: wing_force_per_coefficient * drag_coefficient,
        pitching_moment_nm,
        rolling_moment_nm: wing_force_per_coefficient * 0.5 * c.wing_span_m * roll_coefficient,
        lift_coefficient,
        drag_coefficient,
        wing_lift_coefficient: lift.wing_lift_coefficient,
        tail_lift_coefficient,
        critical_mach,
        roll_coefficient,
    }
}

crate::lane_accessor!(AeroOutputs {
    lift_n,
    drag_n,
    pitching_moment_nm,
    rolling_moment_nm,
    lift_coefficient,
    drag_coefficient,
    wing_lift_coefficient,
    tail_lift_coefficient,
    critical_mach,
    roll_coefficient,
});
