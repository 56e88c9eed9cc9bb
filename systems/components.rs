//! Components of an aircraft entity and the fleet-wide resources.
//!
//! Hot components (read and written every step by the fused integrator) are small and dense:
//! [`FlightState`], [`ControlInputs`], [`ModelRef`], [`Status`]. Output components hold the
//! Table 1.2 visible outputs and are written only on observation ticks.

use bevy_ecs::prelude::*;

use skyfleet_model::integrator::Integrator;
use skyfleet_model::airspeed::Airspeeds;
use skyfleet_model::environment::{self, Atmosphere, EnvironmentOutputs};
use skyfleet_model::propulsion::PropulsionOutputs;
use skyfleet_model::{Controls, FlightModel, State};
use skyfleet_model::step::{FlightStatus, Health};

/// Stable index of an aircraft in its fleet (spawn order); orders every report.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize)]
pub struct AircraftId(pub u32);

/// Who an aircraft is: its id and which model it flies (one component, 8 bytes).
#[derive(Component, Clone, Copy, Debug, PartialEq, Eq)]
pub struct Aircraft {
    pub id: AircraftId,
    pub model: ModelRef,
}

/// The state x (Motion block state).
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct FlightState(pub State);

/// The control inputs u held during a step; a piloted aircraft's are written by its plan (in the
/// Step pass, or in the Pilots set on observation ticks).
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct ControlInputs(pub Controls);

/// Which aircraft model (index into [`ModelTable`]) an aircraft flies.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ModelRef(pub u32);

/// Flying / landed / limit exceeded / diverged and validity warnings, with what the events
/// set has already reported of them.
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct Status {
    pub health: Health,
    pub reported_status: FlightStatus,
    pub reported_warnings: u8,
}

/// Motion block outputs: the state at the observed instant (captured before the step).
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct MotionOutputs(pub State);

/// Flight Environment block outputs (Table 1.2: δ, θ, ρ, g, M_N) with the air data of
/// eqs 1.38 and 1.75–1.79 at the observed instant. δ, θ and σ are derived on read, with the
/// model's own formulas (eqs 1.16–1.17).
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct EnvironmentOut {
    pub geopotential_altitude_m: f64,
    pub temperature_k: f64,
    pub pressure_pa: f64,
    pub density_kgpm3: f64,
    pub speed_of_sound_mps: f64,
    pub gravity_mps2: f64,
    pub mach: f64,
    pub dynamic_pressure_pa: f64,
    pub equivalent_airspeed_mps: f64,
    pub calibrated_airspeed_mps: f64,
}

impl EnvironmentOut {
    pub fn new(outputs: &EnvironmentOutputs, speeds: &Airspeeds) -> Self {
        let atmosphere = &outputs.atmosphere;
        EnvironmentOut {
            geopotential_altitude_m: atmosphere.geopotential_altitude_m,
            temperature_k: atmosphere.temperature_k,
            pressure_pa: atmosphere.pressure_pa,
            density_kgpm3: atmosphere.density_kgpm3,
            speed_of_sound_mps: atmosphere.speed_of_sound_mps,
            gravity_mps2: outputs.gravity_mps2,
            mach: speeds.mach,
            dynamic_pressure_pa: speeds.dynamic_pressure_pa,
            equivalent_airspeed_mps: speeds.equivalent_airspeed_mps,
            calibrated_airspeed_mps: speeds.calibrated_airspeed_mps,
        }
    }

    /// The full block outputs, δ = P/P0, θ = T/T0, σ = ρ/ρ0 recomputed exactly as the model does.
    pub fn to_outputs(&self) -> EnvironmentOutputs {
        let delta_rel = environment::relative_pressure(self.pressure_pa);
        let theta_rel = environment::relative_temperature(self.temperature_k);
        EnvironmentOutputs {
            atmosphere: Atmosphere {
                geopotential_altitude_m: self.geopotential_altitude_m,
                temperature_k: self.temperature_k,
                pressure_pa: self.pressure_pa,
                density_kgpm3: self.density_kgpm3,
                speed_of_sound_mps: self.speed_of_sound_mps,
                delta_rel,
                theta_rel,
                sigma_rel: environment::relative_density(self.density_kgpm3),
            },
            gravity_mps2: self.gravity_mps2,
        }
    }
}

/// Propulsion block outputs (N, fuel flow) at the observed instant.
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct PropulsionOut(pub PropulsionOutputs);

/// Aerodynamics block outputs (L, D, M, K and α̇) at the observed instant.
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct AeroOut {
    pub lift_n: f64,
    pub drag_n: f64,
    pub pitching_moment_nm: f64,
    pub rolling_moment_nm: f64,
    pub lift_coefficient: f64,
    pub alpha_dot_radps: f64,
}

/// The aircraft models of the fleet; [`ModelRef`] indexes it. Shared, never per entity.
#[derive(Resource, Default)]
pub struct ModelTable(pub Vec<FlightModel>);

/// Simulated time: step index k and t_k = k·dt at the start of the current tick.
#[derive(Resource, Clone, Copy, Debug)]
pub struct SimClock {
    pub step_index: u64,
    pub dt_s: f64,
    pub integrator: Integrator,
    /// Observation every this many steps (0: never).
    pub observe_every: u64,
    /// Observation ticks also compute the Aerodynamics block's outputs (`AeroOut`).
    pub observe_aerodynamics: bool,
}

impl SimClock {
    /// t_k, s.
    pub fn time_s(&self) -> f64 {
        self.step_index as f64 * self.dt_s
    }

    /// True on the ticks whose starting instant is observed (outputs computed and recorded).
    pub fn is_observation_tick(&self) -> bool {
        self.observe_every != 0 && self.step_index % self.observe_every == 0
    }

    /// True on observation ticks of a fleet that observes the Aerodynamics block.
    pub fn is_aerodynamics_observation_tick(&self) -> bool {
        self.observe_aerodynamics && self.is_observation_tick()
    }
}

/// The worker threads of the fleet. `None` runs every system on the calling thread.
#[derive(Resource)]
pub struct WorkerPool {
    /// Shared with the `Fleet`, which runs its ticks on it.
    pub pool: Option<std::sync::Arc<rayon::ThreadPool>>,
    /// Below this many aircraft, stepping stays serial (threading does not pay).
    pub parallel_threshold: usize,
    /// Aircraft per parallel task (at most: see [`WorkerPool::chunk_for`]).
    pub chunk_size: usize,
}

impl WorkerPool {
    /// Aircraft per parallel task for a table of `len` aircraft: `chunk_size`, or less so
    /// that each worker gets at least four tasks (small fleets still spread), but never
    /// below one batch of the step kernel. Results never depend on it.
    pub fn chunk_for(&self, len: usize) -> usize {
        let workers = self.pool.as_ref().map_or(1, |pool| pool.current_num_threads());
        let batch = skyfleet_model::maths::lanes::LANES;
        let spread = len.div_ceil(4 * workers).next_multiple_of(batch);
        self.chunk_size.min(spread).max(batch)
    }
}

/// Aircraft whose status or warnings changed in this tick's step and the events set has not
/// looked at yet (written by the Step set, read and reset by the Events set).
#[derive(Resource, Default, Debug, Clone, Copy)]
pub struct PendingChanges(pub usize);
