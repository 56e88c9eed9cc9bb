//! A simple autopilot for the flight-path model: altitude or vertical-speed hold on the tail,
//! airspeed hold on fuel flow, heading or bank-angle hold on the ailerons, with targets that
//! change at scheduled times.
//!
//! Cascaded proportional–integral loops, linear and bounded; the gains are scaled by the
//! aircraft's own control power so one set of defaults serves every shipped aircraft:
//! - vertical: ḣ_c = clamp(k_h (h_c − h), ±ḣ_max), γ_c = asin(ḣ_c/V); δ_T = δ_T0 −
//!   (k_γ e + k_γi ∫e) + k_q q, e = γ_c − γ2 (δ_T > 0 pitches nose down).
//! - speed: f = f0 + k_v (V_c − V) + k_vi ∫(V_c − V), clamped to [0.135, 1].
//! - lateral: φ_c = clamp(k_ψ wrap(ψ_c − ψ), ±φ_max) (or the bank target);
//!   δ_A = k_φ (φ − φ_c) (δ_A > 0 rolls left).
//!
//! What it promises (tested on the shipped scenes): altitude captured to within 5 m of the
//! target and held there, vertical speed within 0.5 m/s, airspeed within 1 m/s, heading
//! within 0.5°, bank within 0.5°, each once the transient (30–60 s) has passed.

use crate::maths::lanes::LANES;
use crate::airspeed::{self, SpeedSpec, SpeedTarget};
use crate::environment::Atmosphere;
use crate::propulsion::{IDLE_FUEL_DEMAND, MAX_FUEL_DEMAND};
use crate::{Controls, State};

/// What the autopilot holds. `None` leaves that channel to the open-loop plan.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AutopilotTargets {
    /// Altitude hold (geometric), m.
    pub altitude_m: Option<f64>,
    /// Vertical-speed hold, m/s (used when no altitude target is set).
    pub vertical_speed_mps: Option<f64>,
    /// Airspeed hold by fuel flow.
    pub airspeed: Option<SpeedSpec>,
    /// Heading hold, rad from North.
    pub heading_rad: Option<f64>,
    /// Bank-angle hold, rad (used when no heading target is set).
    pub bank_rad: Option<f64>,
}

impl AutopilotTargets {
    /// These targets with every target `change` sets replacing its counterpart. Setting an
    /// altitude clears a vertical-speed target and vice versa; likewise heading and bank.
    pub fn updated(&self, change: &AutopilotTargets) -> AutopilotTargets {
        let mut next = *self;
        if change.altitude_m.is_some() || change.vertical_speed_mps.is_some() {
            next.altitude_m = change.altitude_m;
            next.vertical_speed_mps = change.vertical_speed_mps;
        }
        if change.airspeed.is_some() {
            next.airspeed = change.airspeed;
        }
        if change.heading_rad.is_some() || change.bank_rad.is_some() {
            next.heading_rad = change.heading_rad;
            next.bank_rad = change.bank_rad;
        }
        next
    }
}

/// New targets from a time on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TargetChange {
    pub at_s: f64,
    pub targets: AutopilotTargets,
}

/// Loop gains (SI, radians).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AutopilotGains {
    /// k_h, (m/s) per m.
    pub altitude: f64,
    /// k_γ, rad of tail per rad of flight-path error (before control-power scaling).
    pub flight_path: f64,
    /// k_γi, per second.
    pub flight_path_integral: f64,
    /// k_q, rad of tail per rad/s of pitch rate.
    pub pitch_rate: f64,
    /// k_v, fuel demand per m/s.
    pub speed: f64,
    /// k_vi, fuel demand per m.
    pub speed_integral: f64,
    /// k_ψ, rad of bank per rad of heading error.
    pub heading: f64,
    /// k_φ, rad of aileron per rad of bank error.
    pub bank: f64,
}

impl Default for AutopilotGains {
    fn default() -> Self {
        AutopilotGains {
            altitude: 0.08,
            flight_path: 0.6,
            flight_path_integral: 0.25,
            pitch_rate: 0.4,
            speed: 0.03,
            speed_integral: 0.002,
            heading: 1.5,
            bank: 0.12,
        }
    }
}

/// The autopilot of one aircraft (its configuration; the memory is separate).
#[derive(Clone, Debug, PartialEq)]
pub struct Autopilot {
    pub targets: AutopilotTargets,
    /// Target changes in time order.
    pub schedule: Vec<TargetChange>,
    /// Largest vertical speed the altitude hold commands, m/s.
    pub max_vertical_speed_mps: f64,
    /// Largest bank the heading hold commands, rad.
    pub bank_limit_rad: f64,
    pub gains: AutopilotGains,
}

/// Per-aircraft controller memory (integrators and the slewed vertical-speed command).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AutopilotMemory {
    pub flight_path_integral_rad_s: f64,
    pub speed_integral_m: f64,
    /// ḣ_c after the acceleration limit, m/s.
    pub vertical_speed_command_mps: f64,
    /// The airspeed target last seen and its atmosphere-independent part (worked out when
    /// the target changes, not every step).
    pub speed_target: Option<(SpeedSpec, SpeedTarget)>,
}

/// Largest change of the commanded vertical speed, m/s² (about 0.05 g): the climb starts
/// and ends smoothly instead of stepping the flight-path command.
const MAX_VERTICAL_ACCELERATION_MPS2: f64 = 0.5;

/// sin 0.35, the bound of ḣ_c/V: |γ_c| ≤ 0.35 rad (the literal is the maths seam's sine
/// of 0.35, checked in the tests below).
const SIN_MAX_PATH_COMMAND: f64 = 0.34289780745545134;
/// Largest integrator contribution to the tail, rad.
const MAX_TAIL_INTEGRAL_RAD: f64 = 0.2;

impl Autopilot {
    /// The targets in force at time t.
    pub fn targets_at(&self, time_s: f64) -> AutopilotTargets {
        self.schedule.iter().take_while(|change| change.at_s <= time_s).fold(self.targets, |t, c| t.updated(&c.targets))
    }

    /// The controls at t: the open-loop `u` with the held channels replaced; `atmosphere` is
    /// the air at the aircraft (its air data), `scaling` adapts the surface gains to the
    /// aircraft (see [`ControlScaling::for_model`]).
    #[allow(clippy::too_many_arguments)]
    pub fn command(
        &self,
        time_s: f64,
        dt_s: f64,
        state: &State,
        atmosphere: &Atmosphere,
        open_loop: &Controls,
        scaling: &ControlScaling,
        memory: &mut AutopilotMemory,
    ) -> Controls {
        let targets = self.targets_at(time_s);
        let wanted_mps = self.speed_target(&targets, memory).map(|target| target.true_airspeed_mps(atmosphere));
        self.command_for(&targets, wanted_mps, dt_s, state, open_loop, scaling, memory)
    }

    /// The airspeed target of `targets` with its atmosphere-independent part worked out
    /// (kept in `memory` until the target changes).
    pub fn speed_target(&self, targets: &AutopilotTargets, memory: &mut AutopilotMemory) -> Option<SpeedTarget> {
        let speed = targets.airspeed?;
        Some(match memory.speed_target {
            Some((spec, target)) if spec == speed => target,
            _ => {
                let target = SpeedTarget::new(speed);
                memory.speed_target = Some((speed, target));
                target
            }
        })
    }

    /// [`Self::command`] for the targets in force, with the airspeed target already
    /// converted to true airspeed (the fleet converts [`LANES`] aircraft's at once:
    /// [`true_airspeeds_of`]).
    #[allow(clippy::too_many_arguments)]
    pub fn command_for(
        &self,
        targets: &AutopilotTargets,
        wanted_airspeed_mps: Option<f64>,
        dt_s: f64,
        state: &State,
        open_loop: &Controls,
        scaling: &ControlScaling,
        memory: &mut AutopilotMemory,
    ) -> Controls {
        let mut u = *open_loop;
        if let Some(path_command) = self.path_command(targets, state, dt_s, memory) {
            u.tail_rad = self.tail_command(path_command, dt_s, state, open_loop.tail_rad, scaling, memory);
        }
        if let Some(wanted_mps) = wanted_airspeed_mps {
            u.fuel_demand = self.fuel_command(wanted_mps, dt_s, state, open_loop.fuel_demand, memory);
        }
        if let Some(bank_command) = self.bank_command(targets, state) {
            u.aileron_rad = self.gains.bank * scaling.aileron_per_roll_authority * (state.bank_rad - bank_command);
        }
        u
    }

    /// γ_c from the altitude or vertical-speed target, rad, with ḣ_c slewed at 0.5 m/s².
    fn path_command(&self, targets: &AutopilotTargets, state: &State, dt_s: f64, memory: &mut AutopilotMemory) -> Option<f64> {
        let limit = self.max_vertical_speed_mps;
        let wanted = match (targets.altitude_m, targets.vertical_speed_mps) {
            (Some(altitude), _) => (self.gains.altitude * (altitude - state.altitude_m)).clamp(-limit, limit),
            (None, Some(vertical_speed)) => vertical_speed,
            (None, None) => return None,
        };
        let slew = MAX_VERTICAL_ACCELERATION_MPS2 * dt_s;
        let previous = memory.vertical_speed_command_mps;
        let vertical_speed = previous + (wanted - previous).clamp(-slew, slew);
        memory.vertical_speed_command_mps = vertical_speed;
        let sine = (vertical_speed / state.airspeed_mps).clamp(-SIN_MAX_PATH_COMMAND, SIN_MAX_PATH_COMMAND);
        Some(crate::maths::asin(sine))
    }

    fn tail_command(
        &self,
        path_command: f64,
        dt_s: f64,
        state: &State,
        base_tail_rad: f64,
        scaling: &ControlScaling,
        memory: &mut AutopilotMemory,
    ) -> f64 {
        let gains = &self.gains;
        let error = path_command - state.flight_path_rad;
        let integral_limit = MAX_TAIL_INTEGRAL_RAD / (gains.flight_path_integral * scaling.tail_per_pitch_authority);
        memory.flight_path_integral_rad_s = (memory.flight_path_integral_rad_s + error * dt_s).clamp(-integral_limit, integral_limit);
        let nose_up = gains.flight_path * error + gains.flight_path_integral * memory.flight_path_integral_rad_s
            - gains.pitch_rate * state.pitch_rate_radps;
        base_tail_rad - scaling.tail_per_pitch_authority * nose_up
    }

    fn fuel_command(&self, wanted_mps: f64, dt_s: f64, state: &State, base_fuel: f64, memory: &mut AutopilotMemory) -> f64 {
        let error = wanted_mps - state.airspeed_mps;
        let unclamped = base_fuel + self.gains.speed * error + self.gains.speed_integral * memory.speed_integral_m;
        // Anti-windup: integrate inside the range, or when the error drives the demand back in.
        let winding_up = (unclamped > MAX_FUEL_DEMAND && error > 0.0) || (unclamped < IDLE_FUEL_DEMAND && error < 0.0);
        if !winding_up {
            memory.speed_integral_m += error * dt_s;
        }
        unclamped.clamp(IDLE_FUEL_DEMAND, MAX_FUEL_DEMAND)
    }

    /// φ_c from the heading or bank target, rad.
    fn bank_command(&self, targets: &AutopilotTargets, state: &State) -> Option<f64> {
        let limit = self.bank_limit_rad;
        match (targets.heading_rad, targets.bank_rad) {
            (Some(heading), _) => Some((self.gains.heading * wrap_pi(heading - state.heading_rad)).clamp(-limit, limit)),
            (None, Some(bank)) => Some(bank.clamp(-limit, limit)),
            (None, None) => None,
        }
    }
}

/// The true airspeeds the autopilots of [`LANES`] aircraft want, each at its own
/// atmosphere: the CAS conversions' power runs in vector lanes. Lane by lane bit-identical
/// to [`SpeedTarget::true_airspeed_mps`] (as [`Autopilot::command`] converts); lanes without
/// a target give NaN.
#[inline(always)]
pub fn true_airspeeds_of(targets: &[Option<SpeedTarget>; LANES], atmospheres: &[Atmosphere; LANES]) -> [f64; LANES] {
    let targets = targets.map(|target| target.unwrap_or(SpeedTarget::Tas(f64::NAN)));
    airspeed::true_airspeeds_lanes(&targets, atmospheres)
}

/// How strongly this aircraft's surfaces act, so gains in "rad of response" map to rad of
/// deflection: tail per unit of nose-up demand, aileron per unit of roll demand.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlScaling {
    pub tail_per_pitch_authority: f64,
    pub aileron_per_roll_authority: f64,
}

/// ∂q̇/∂δ_T and ∂ṗ/∂δ_A of the reference the default gains were tuned on (the §6 transport
/// at 5 km, M 0.6), 1/s² per rad.
const REFERENCE_PITCH_POWER: f64 = 9.9;
const REFERENCE_ROLL_POWER: f64 = 20.9;

impl ControlScaling {
    /// Scaling from the model's control power at a state (central differences of q̇ in δ_T
    /// and ṗ in δ_A), relative to the reference aircraft.
    pub fn for_model(model: &crate::FlightModel, state: &State, controls: &Controls) -> Self {
        let step = 1e-4;
        let rate = |tail: f64, aileron: f64| {
            let u = Controls { tail_rad: controls.tail_rad + tail, aileron_rad: controls.aileron_rad + aileron, ..*controls };
            model.derivative(state, &u)
        };
        let pitch_power = (rate(step, 0.0).pitch_rate_radps - rate(-step, 0.0).pitch_rate_radps).abs() / (2.0 * step);
        let roll_power = (rate(0.0, step).roll_rate_radps - rate(0.0, -step).roll_rate_radps).abs() / (2.0 * step);
        let ratio = |reference: f64, power: f64| if power > 1e-9 && power.is_finite() { reference / power } else { 1.0 };
        ControlScaling {
            tail_per_pitch_authority: ratio(REFERENCE_PITCH_POWER, pitch_power),
            aileron_per_roll_authority: ratio(REFERENCE_ROLL_POWER, roll_power),
        }
    }
}

impl Default for ControlScaling {
    fn default() -> Self {
        ControlScaling { tail_per_pitch_authority: 1.0, aileron_per_roll_authority: 1.0 }
    }
}

/// An angle wrapped to (−π, π].
pub fn wrap_pi(angle_rad: f64) -> f64 {
    use std::f64::consts::TAU;
    // f64::rem_euclid without its fmod when |angle| < 2π, where fmod returns the angle itself.
    let remainder = if angle_rad.abs() < TAU { angle_rad } else { angle_rad % TAU };
    let wrapped = if remainder < 0.0 { remainder + TAU } else { remainder };
    if wrapped > std::f64::consts::PI { wrapped - TAU } else { wrapped }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The literal bound is the sine the model's own maths gives (the platform's `sin`
    /// is not used for anything that reaches a result).
    #[test]
    fn the_path_command_bound_is_the_sine_of_the_largest_path_command() {
        assert_eq!(SIN_MAX_PATH_COMMAND.to_bits(), crate::maths::sin_cos(0.35).0.to_bits());
        assert_eq!(SIN_MAX_PATH_COMMAND.to_bits(), libm::sin(0.35).to_bits());
    }
}
