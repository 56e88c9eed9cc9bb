//! From a validated scene to aircraft: models, initial states (trimmed or as given), spawn
//! positions and control plans.

use std::collections::BTreeMap;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::error::{KeyPath, SceneError};
use super::format::*;
use super::load::{Context, Scene};
use crate::pilot::autopilot::{Autopilot, AutopilotGains, AutopilotTargets, ControlScaling, TargetChange};
use crate::pilot::{ControlPlan, PlanEntry, Signal};
use crate::airspeed::SpeedSpec;
use crate::environment;
use crate::propulsion;
use crate::{Controls, FlightModel, State};
use crate::trim::{self, TrimRequest};

/// One group ready to spawn: which model, each aircraft's initial state, the group's plan.
#[derive(Clone, Debug)]
pub struct GroupSetup {
    pub model_name: String,
    pub model: FlightModel,
    pub states: Vec<State>,
    pub plan: ControlPlan,
    pub scaling: ControlScaling,
}

impl GroupSetup {
    /// The plan that flies the group's aircraft; `None` when they hold their base controls
    /// (no signals, no autopilot).
    pub fn plan_entry(&self) -> Option<PlanEntry> {
        let flown = !self.plan.signals.is_empty() || self.plan.autopilot.is_some();
        flown.then(|| PlanEntry { plan: self.plan.clone(), scaling: self.scaling })
    }
}

impl Scene {
    /// The flight models of the scene's aircraft types.
    pub fn models(&self) -> Result<BTreeMap<String, FlightModel>, SceneError> {
        self.aircraft
            .iter()
            .map(|(name, definition)| {
                FlightModel::new(definition).map(|model| (name.clone(), model)).map_err(|error| self.error_at(
                    &KeyPath::root().key("aircraft").key(name),
                    format!("aircraft.{name}: {error}"),
                ))
            })
            .collect()
    }

    /// An error positioned at a key of this scene.
    pub fn error_at(&self, at: &KeyPath, message: String) -> SceneError {
        Context { text: &self.text, origin: &self.path.display().to_string() }.error(at, message)
    }

    /// Every group's setup, in order: trims, positions, plans.
    pub fn groups(&self) -> Result<Vec<GroupSetup>, SceneError> {
        let models = self.models()?;
        let mut groups = Vec::with_capacity(self.file.fleet.len());
        for (index, group) in self.file.fleet.iter().enumerate() {
            let at = KeyPath::root().key("fleet").index(index);
            let model_name = group.aircraft.clone().unwrap_or_else(|| models.keys().next().cloned().unwrap_or_default());
            let model = models[&model_name];
            deflection_limits(&model, &group.initial, &at.key("initial")).map_err(|(key, message)| self.error_at(&key, message))?;
            let (state, controls) = initial_condition(&model, &group.initial).map_err(|m| self.error_at(&at.key("initial"), format!("{at}.initial: {m}")))?;
            let states = positions(group, &state, self.file.simulation.seed, index);
            let plan = plan(group, controls);
            let scaling = ControlScaling::for_model(&model, &state, &controls);
            groups.push(GroupSetup { model_name, model, states, plan, scaling });
        }
        Ok(groups)
    }

    /// Number of steps of the scene's duration.
    pub fn steps(&self) -> u64 {
        (self.file.simulation.duration_s / self.file.simulation.dt_s).round() as u64
    }

    /// Total aircraft.
    pub fn aircraft_count(&self) -> usize {
        self.file.fleet.iter().map(|g| g.count).sum()
    }
}

/// The speed as given.
pub fn speed_of(initial: &Initial) -> SpeedSpec {
    match (initial.mach, initial.tas_mps, initial.eas_mps, initial.cas_mps) {
        (Some(mach), ..) => SpeedSpec::Mach(mach),
        (_, Some(tas), ..) => SpeedSpec::Tas(tas),
        (_, _, Some(eas), _) => SpeedSpec::Eas(eas),
        (_, _, _, Some(cas)) => SpeedSpec::Cas(cas),
        _ => SpeedSpec::Mach(f64::NAN),
    }
}

/// Geometric altitude of the initial condition, m.
pub fn geometric_altitude_m(initial: &Initial) -> f64 {
    match initial.altitude_reference {
        AltitudeReference::Geometric => initial.altitude_m,
        AltitudeReference::Pressure => environment::geometric_from_geopotential_m(initial.altitude_m),
    }
}

/// The group's nominal state and controls: trimmed, or as given.
pub fn initial_condition(model: &FlightModel, initial: &Initial) -> Result<(State, Controls), String> {
    let altitude_m = geometric_altitude_m(initial);
    let speed = speed_of(initial);
    let heading_rad = initial.heading_deg.to_radians();
    let flap_rad = initial.flap_deg.to_radians();
    if initial.trim {
        let mut request = TrimRequest::level(altitude_m, speed).with_flight_path(initial.flight_path_deg.to_radians());
        if initial.bank_deg != 0.0 {
            request = request.with_bank(initial.bank_deg.to_radians());
        }
        request.flap_rad = flap_rad;
        request.heading_rad = heading_rad;
        let (state, controls) = if initial.idle_glide {
            idle_glide(model, request)?
        } else {
            let point = trim::trim(model, &request).map_err(|error| format!("cannot trim: {error}"))?;
            (point.state, point.controls)
        };
        return Ok((State { east_m: initial.east_m, north_m: initial.north_m, ..state }, controls));
    }
    let atmosphere = environment::evaluate(altitude_m, &model.environment).atmosphere;
    let fuel_demand = initial.fuel_demand.unwrap_or(propulsion::IDLE_FUEL_DEMAND);
    let state = State {
        airspeed_mps: crate::airspeed::true_airspeed_mps(speed, &atmosphere),
        bank_rad: initial.bank_deg.to_radians(),
        flight_path_rad: initial.flight_path_deg.to_radians(),
        heading_rad,
        alpha_rad: initial.alpha_deg.unwrap_or_default().to_radians(),
        east_m: initial.east_m,
        north_m: initial.north_m,
        altitude_m,
        engine_speed: initial.engine_speed.unwrap_or_else(|| propulsion::speed_demand(fuel_demand)),
        ..State::default()
    };
    let controls = Controls { fuel_demand, tail_rad: initial.tail_deg.unwrap_or_default().to_radians(), aileron_rad: 0.0, flap_rad };
    Ok((state, controls))
}

/// Checks the initial tail and flap deflections against the aircraft's limits (which the
/// aerodynamics would otherwise clamp to silently, `aero::limited`): the key and message of
/// the first outside them.
fn deflection_limits(model: &FlightModel, initial: &Initial, at: &KeyPath) -> Result<(), (KeyPath, String)> {
    let tail_deg = model.aero.tail_max_deflection_rad.to_degrees();
    let flap_deg = model.aero.flap.max_deflection_rad.to_degrees();
    let surfaces = [
        ("tail_deg", initial.tail_deg, -tail_deg, tail_deg, "tail_max_deflection_rad"),
        ("flap_deg", Some(initial.flap_deg), 0.0, flap_deg, "flap.max_deflection_rad"),
    ];
    for (key, value, low, high, limit_key) in surfaces {
        let Some(value) = value else { continue };
        // 1e-9° of slack: a limit stored in radians need not convert to the degrees written.
        if !(low - 1e-9..=high + 1e-9).contains(&value) {
            let at = at.key(key);
            let (low, high) = (rounded(low), rounded(high));
            return Err((at.clone(), format!("{at} = {value} is outside the aircraft's deflection limits [{low}, {high}] deg (its {limit_key})")));
        }
    }
    Ok(())
}

/// A limit in degrees for a message: 4 decimals, trailing zeros dropped.
fn rounded(degrees: f64) -> f64 {
    (degrees * 1e4).round() / 1e4
}

/// The steady glide at flight idle (f = 0.135, ω = 0.325): Newton on α, δ_T and γ2 with
/// V̇ = γ̇2 = q̇ = 0 at the requested height and speed. (The general trim solves f on the
/// upper engine branch, where thrust rises with ω; at low Mach the idle point lies below
/// the minimum-thrust speed, so the glide is solved here with the engine pinned at idle.)
pub fn idle_glide(model: &FlightModel, request: TrimRequest) -> Result<(State, Controls), String> {
    let level = trim::trim(model, &request).map_err(|error| format!("cannot trim the level start: {error}"))?;
    let controls = Controls { fuel_demand: propulsion::IDLE_FUEL_DEMAND, ..level.controls };
    let state = |z: &[f64; 3]| State { alpha_rad: z[0], flight_path_rad: z[2], engine_speed: propulsion::IDLE_SPEED, ..level.state };
    let with_tail = |z: &[f64; 3]| Controls { tail_rad: z[1], ..controls };
    let residual = |z: &[f64; 3]| {
        let rate = model.derivative(&state(z), &with_tail(z));
        [rate.airspeed_mps, 100.0 * rate.flight_path_rad, 100.0 * rate.pitch_rate_radps]
    };
    let settings = trim::newton::NewtonSettings {
        difference_steps: [1e-7; 3],
        max_steps: [0.05; 3],
        lower_bounds: [-0.3, -model.aero.tail_max_deflection_rad, -0.5],
        upper_bounds: [0.3, model.aero.tail_max_deflection_rad, 0.0],
        residual_tolerance: 1e-11,
        max_iterations: 60,
    };
    let start = [level.state.alpha_rad, level.controls.tail_rad, -0.05];
    let result = trim::newton::solve(residual, start, &settings);
    if result.stop != trim::newton::NewtonStop::Converged {
        return Err(format!("no idle glide found ({:?}, residual {:e})", result.stop, result.residual_norm));
    }
    Ok((state(&result.unknowns), with_tail(&result.unknowns)))
}

/// Each aircraft's initial state: the nominal state moved by the spawn pattern.
fn positions(group: &FleetGroup, nominal: &State, seed: u64, group_index: usize) -> Vec<State> {
    let spawn = &group.spawn;
    let side = (group.count as f64).sqrt().ceil() as usize;
    let (line_sin, line_cos) = crate::maths::sin_cos(spawn.line_heading_deg.to_radians());
    let mut random = ChaCha8Rng::seed_from_u64(seed);
    random.set_stream(group_index as u64 + 1);
    (0..group.count)
        .map(|index| {
            let (east, north, up) = match spawn.pattern {
                SpawnPattern::Point => (0.0, 0.0, 0.0),
                SpawnPattern::Line => (index as f64 * spawn.spacing_m * line_sin, index as f64 * spawn.spacing_m * line_cos, 0.0),
                SpawnPattern::Grid => ((index % side) as f64 * spawn.spacing_m, (index / side) as f64 * spawn.spacing_m, 0.0),
                SpawnPattern::RandomBox => (
                    spawn.box_east_m * (random.random::<f64>() - 0.5),
                    spawn.box_north_m * (random.random::<f64>() - 0.5),
                    spawn.box_height_m * (random.random::<f64>() - 0.5),
                ),
            };
            State { east_m: nominal.east_m + east, north_m: nominal.north_m + north, altitude_m: nominal.altitude_m + up, ..*nominal }
        })
        .collect()
}

/// The group's control plan: base controls, signals in SI, autopilot.
pub fn plan(group: &FleetGroup, base: Controls) -> ControlPlan {
    let signals = group
        .inputs
        .iter()
        .map(|input| Signal {
            channel: input.control,
            shape: input.shape,
            start_s: input.start_s,
            amplitude: match input.control {
                crate::pilot::ControlChannel::Fuel => input.amplitude,
                _ => input.amplitude.to_radians(),
            },
            duration_s: input.duration_s,
            period_s: input.period_s,
        })
        .collect();
    let autopilot = group.autopilot.as_ref().map(|section| Autopilot {
        targets: targets(&section.targets),
        schedule: section.schedule.iter().map(|change| TargetChange { at_s: change.at_s, targets: targets(&change.targets) }).collect(),
        max_vertical_speed_mps: section.max_vertical_speed_mps,
        bank_limit_rad: section.bank_limit_deg.to_radians(),
        gains: AutopilotGains::default(),
    });
    ControlPlan { base, signals, autopilot }
}

fn targets(section: &TargetsSection) -> AutopilotTargets {
    let airspeed = match (section.cas_mps, section.tas_mps, section.mach) {
        (Some(cas), ..) => Some(SpeedSpec::Cas(cas)),
        (_, Some(tas), _) => Some(SpeedSpec::Tas(tas)),
        (_, _, Some(mach)) => Some(SpeedSpec::Mach(mach)),
        _ => None,
    };
    AutopilotTargets {
        altitude_m: section.altitude_m,
        vertical_speed_mps: section.vertical_speed_mps,
        airspeed,
        heading_rad: section.heading_deg.map(f64::to_radians),
        bank_rad: section.bank_deg.map(f64::to_radians),
    }
}
