//! Motion block: flight-path equations of motion with bank-to-turn (eqs 1.1–1.9), the
//! dynamics H of eq 1.81 together with the engine state equation (eq 1.37).
//!
//! Sign conventions of SPEC_NOTES §1: γ2 > 0 climbs, γ1 > 0 is right wing down, h is up.

use super::aircraft::BankKinematics;
use crate::maths::Real;
use super::propulsion::{self, EngineConstants};
use super::state::State;

/// The physics/dynamics interface v of eqs 1.80–1.81: everything H needs besides x.
/// (SPEC_NOTES §2.10: v = (L, D, M, K, N, g) plus ω_d, so that H has no direct u dependence.)
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Interface<R = f64> {
    /// L, N.
    pub lift_n: R,
    /// D, N.
    pub drag_n: R,
    /// M, pitching moment, N·m.
    pub pitching_moment_nm: R,
    /// K, rolling moment, N·m.
    pub rolling_moment_nm: R,
    /// N, total nett thrust, N.
    pub thrust_n: R,
    /// g, m/s².
    pub gravity_mps2: R,
    /// ω_d, the engine speed demand of eq 1.36.
    pub engine_speed_demand: R,
}

/// Number of entries of v.
pub const INTERFACE_COUNT: usize = 7;
/// Names of v in array order.
pub const INTERFACE_NAMES: [&str; INTERFACE_COUNT] = ["L_n", "D_n", "M_nm", "K_nm", "N_n", "g_mps2", "omega_demand"];

impl Interface {
    pub fn to_array(&self) -> [f64; INTERFACE_COUNT] {
        [
            self.lift_n,
            self.drag_n,
            self.pitching_moment_nm,
            self.rolling_moment_nm,
            self.thrust_n,
            self.gravity_mps2,
            self.engine_speed_demand,
        ]
    }

    pub fn from_array(v: [f64; INTERFACE_COUNT]) -> Self {
        let [lift_n, drag_n, pitching_moment_nm, rolling_moment_nm, thrust_n, gravity_mps2, engine_speed_demand] = v;
        Self { lift_n, drag_n, pitching_moment_nm, rolling_moment_nm, thrust_n, gravity_mps2, engine_speed_demand }
    }
}

/// Mass properties and kinematic options of the Motion block. Built by [`MotionConstants::new`]
/// so the reciprocals the step multiplies by always match m, J1 and J2.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotionConstants<R = f64> {
    /// m, kg.
    pub mass_kg: R,
    /// J1, kg·m².
    pub roll_inertia_kgm2: R,
    /// J2, kg·m².
    pub pitch_inertia_kgm2: R,
    pub bank_kinematics: BankKinematics,
    inverse_mass: R,
    inverse_roll_inertia: R,
    inverse_pitch_inertia: R,
}

// The mass properties of a batch, one aircraft per lane; they share the bank kinematics.
crate::lane_gather!(MotionConstants {
    mass_kg, roll_inertia_kgm2, pitch_inertia_kgm2, inverse_mass, inverse_roll_inertia, inverse_pitch_inertia,
} shared { bank_kinematics });

impl MotionConstants {
    pub fn new(mass_kg: f64, roll_inertia_kgm2: f64, pitch_inertia_kgm2: f64, bank_kinematics: BankKinematics) -> Self {
        MotionConstants {
            mass_kg,
            roll_inertia_kgm2,
            pitch_inertia_kgm2,
            bank_kinematics,
            inverse_mass: 1.0 / mass_kg,
            inverse_roll_inertia: 1.0 / roll_inertia_kgm2,
            inverse_pitch_inertia: 1.0 / pitch_inertia_kgm2,
        }
    }
}

/// sin and cos of the three flight-path angles, computed once per evaluation.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FlightPathTrig<R = f64> {
    pub sin_bank: R,
    pub cos_bank: R,
    pub sin_path: R,
    pub cos_path: R,
    pub sin_heading: R,
    pub cos_heading: R,
}

impl<R: Real> FlightPathTrig<R> {
    #[inline(always)]
    pub fn new(state: &State<R>) -> Self {
        let (sin_bank, cos_bank) = state.bank_rad.sin_cos();
        let (sin_path, cos_path) = state.flight_path_rad.sin_cos();
        let (sin_heading, cos_heading) = state.heading_rad.sin_cos();
        Self { sin_bank, cos_bank, sin_path, cos_path, sin_heading, cos_heading }
    }
}

/// SPEC_NOTES §4 step 9, the α̇ loop in closed form. With L = L0 + L_α̇ α̇,
/// α̇ = q − γ̇ (eq 1.8) and γ̇ = L/(mV) − g cγ1 cγ2/V (eqs 1.6–1.7):
/// α̇ = [q − L0/(mV) + g cγ1 cγ2/V] / [1 + L_α̇/(mV)], rad/s.
#[inline(always)]
pub fn alpha_dot_closed_form<R: Real>(
    pitch_rate_radps: R,
    lift_no_lag_n: R,
    lift_per_alpha_dot: R,
    mass_kg: R,
    gravity_mps2: R,
    inverse_airspeed: R,
    trig: &FlightPathTrig<R>,
) -> R {
    let inverse_mass_airspeed = inverse_airspeed / mass_kg;
    let numerator =
        pitch_rate_radps - lift_no_lag_n * inverse_mass_airspeed + gravity_mps2 * trig.cos_bank * trig.cos_path * inverse_airspeed;
    numerator / (lift_per_alpha_dot * inverse_mass_airspeed + 1.0)
}

/// Eq 1.6: γ̇ = γ̇2 cos γ1 + γ̇3 cos γ2 sin γ1, the pitch-plane flight-path rate.
#[inline(always)]
pub fn pitch_plane_path_rate<R: Real>(path_rate: R, heading_rate: R, trig: &FlightPathTrig<R>) -> R {
    path_rate * trig.cos_bank + heading_rate * trig.cos_path * trig.sin_bank
}

/// The dynamics H (eq 1.81): ẋ from v and x. Eqs 1.7–1.9 (1.9 corrected) and 1.37.
#[inline(always)]
pub fn state_derivative<R: Real>(
    constants: &MotionConstants<R>,
    engine: &EngineConstants<R>,
    v: &Interface<R>,
    x: &State<R>,
    trig: &FlightPathTrig<R>,
) -> State<R> {
    let airspeed = x.airspeed_mps;
    let inverse_mass = constants.inverse_mass;
    let inverse_airspeed = R::splat(1.0) / airspeed;
    let g = v.gravity_mps2;
    // Eq 1.7.
    let airspeed_rate = (v.thrust_n - v.drag_n) * inverse_mass - g * trig.sin_path;
    let lift_term = v.lift_n * inverse_mass * inverse_airspeed;
    let path_rate = lift_term * trig.cos_bank - g * trig.cos_path * inverse_airspeed;
    let heading_rate = lift_term * trig.sin_bank / trig.cos_path;
    // Eq 1.8; SPEC_NOTES §0 #2: q̇ = M/J2 and α̇ = q − γ̇ (printed 1.4 is dimensionally wrong).
    let bank_rate = match constants.bank_kinematics {
        BankKinematics::AsPrinted => x.roll_rate_radps,
        BankKinematics::Exact => x.roll_rate_radps + heading_rate * trig.sin_path,
    };
    let alpha_rate = x.pitch_rate_radps - pitch_plane_path_rate(path_rate, heading_rate, trig);
    // Eq 1.9; SPEC_NOTES §0 #1: ḣ = +V sin γ2 (the printed −V sin γ2 is the Down rate).
    let ground_speed = airspeed * trig.cos_path;
    State {
        airspeed_mps: airspeed_rate,
        bank_rad: bank_rate,
        flight_path_rad: path_rate,
        heading_rad: heading_rate,
        roll_rate_radps: v.rolling_moment_nm * constants.inverse_roll_inertia,
        pitch_rate_radps: v.pitching_moment_nm * constants.inverse_pitch_inertia,
        alpha_rad: alpha_rate,
        east_m: ground_speed * trig.sin_heading,
        north_m: ground_speed * trig.cos_heading,
        altitude_m: airspeed * trig.sin_path,
        engine_speed: propulsion::engine_speed_rate(v.engine_speed_demand, x.engine_speed, engine),
    }
}

crate::lane_accessor!(Interface {
    lift_n,
    drag_n,
    pitching_moment_nm,
    rolling_moment_nm,
    thrust_n,
    gravity_mps2,
    engine_speed_demand,
});
