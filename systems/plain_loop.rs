//! The plain hand-written loop: the fleet as a few `Vec`s, stepped with the same kernel
//! (`skyfleet_model::step::advance_all`) and the same thread pool policy as the ECS engine, so the ECS
//! overhead is measured in the same run. Aircraft hold their controls or are flown by a
//! control plan (as a scene's are: `skyfleet bench --scene`, through `crate::spawn`).

use rayon::prelude::*;

use skyfleet_model::pilot::{AutopilotMemory, Pilot, PlanEntry};
use skyfleet_model::integrator::Integrator;
use skyfleet_model::{Controls, FlightModel, State};
use skyfleet_model::step::{self, Health};

/// A fleet as struct-of-vectors, no ECS.
pub struct PlainFleet {
    pub models: Vec<FlightModel>,
    pub plans: Vec<PlanEntry>,
    pub states: Vec<State>,
    pub controls: Vec<Controls>,
    pub model_refs: Vec<u32>,
    /// Each aircraft's plan (an index into `plans`) and autopilot memory, `None` if held;
    /// empty while every aircraft holds its controls (so an open-loop fleet streams no
    /// pilot data, as the engine's held aircraft have no `Piloting`).
    pub pilots: Vec<Option<(u32, AutopilotMemory)>>,
    pub health: Vec<Health>,
    pub dt_s: f64,
    pub integrator: Integrator,
    pub step_index: u64,
    pool: Option<rayon::ThreadPool>,
    chunk_size: usize,
}

/// One chunk of a plain fleet's rows.
type Rows<'a> = (&'a mut [State], &'a mut [Controls], &'a [u32], Option<&'a mut [Option<(u32, AutopilotMemory)>]>, &'a mut [Health]);

impl PlainFleet {
    /// A fleet of one model (more with [`Self::add_model`]); `threads` > 1 builds a pool of
    /// exactly that many workers.
    pub fn new(model: FlightModel, dt_s: f64, integrator: Integrator, threads: usize, chunk_size: usize) -> Self {
        let mut fleet = Self::empty(dt_s, integrator, threads, chunk_size);
        fleet.add_model(model);
        fleet
    }

    /// A fleet with no model yet ([`Self::add_model`]).
    pub fn empty(dt_s: f64, integrator: Integrator, threads: usize, chunk_size: usize) -> Self {
        let pool = (threads > 1).then(|| rayon::ThreadPoolBuilder::new().num_threads(threads).build().ok()).flatten();
        PlainFleet {
            models: Vec::new(),
            plans: Vec::new(),
            states: Vec::new(),
            controls: Vec::new(),
            model_refs: Vec::new(),
            pilots: Vec::new(),
            health: Vec::new(),
            dt_s,
            integrator,
            step_index: 0,
            pool,
            chunk_size: chunk_size.max(1),
        }
    }

    /// Adds a model; returns its index.
    pub fn add_model(&mut self, model: FlightModel) -> u32 {
        self.models.push(model);
        (self.models.len() - 1) as u32
    }

    /// Adds a control plan; returns its index.
    pub fn add_plan(&mut self, plan: PlanEntry) -> u32 {
        self.plans.push(plan);
        (self.plans.len() - 1) as u32
    }

    /// Adds one aircraft of model 0 that holds its controls.
    pub fn push(&mut self, state: State, controls: Controls) {
        self.push_flown(0, state, controls, None);
    }

    /// Adds one aircraft of a model, flown by a plan or (`None`) holding `controls`.
    pub fn push_flown(&mut self, model: u32, state: State, controls: Controls, plan: Option<u32>) {
        self.states.push(state);
        self.controls.push(controls);
        self.model_refs.push(model);
        if plan.is_some() && self.pilots.is_empty() {
            self.pilots.resize(self.states.len() - 1, None);
        }
        if plan.is_some() || !self.pilots.is_empty() {
            self.pilots.push(plan.map(|plan| (plan, AutopilotMemory::default())));
        }
        self.health.push(Health::default());
    }

    /// One step of every aircraft.
    pub fn step(&mut self) {
        self.run(1);
    }

    /// `steps` steps of every aircraft, with a pool all on its workers (as the engine's
    /// [`crate::Fleet::run`]: the pool is woken once, not at every step).
    pub fn run(&mut self, steps: u64) {
        let pool = self.pool.take();
        match &pool {
            Some(pool) => pool.install(|| (0..steps).for_each(|_| self.tick(true))),
            None => (0..steps).for_each(|_| self.tick(false)),
        }
        self.pool = pool;
    }

    /// One step of every aircraft, in parallel chunks on the current pool or on this thread.
    fn tick(&mut self, parallel: bool) {
        let (models, plans, method, dt) = (&self.models, &self.plans, self.integrator, self.dt_s);
        let time_s = self.step_index as f64 * dt;
        let run = |(states, controls, model_refs, pilots, health): Rows<'_>| {
            let mut pilots = pilots.map(|pilots| pilots.iter_mut());
            let lanes = states.iter_mut().zip(controls).zip(model_refs).zip(health.iter_mut()).map(
                |(((state, controls), model), health)| step::Lane {
                    model: &models[*model as usize],
                    state,
                    controls,
                    pilot: pilots.as_mut().and_then(Iterator::next).and_then(|pilot| pilot.as_mut()).map(|(plan, memory)| Pilot {
                        plan: &plans[*plan as usize],
                        memory,
                    }),
                    health,
                },
            );
            step::advance_all(method, dt, time_s, lanes);
        };
        let chunk = self.chunk_size;
        let held = self.pilots.is_empty();
        match parallel {
            true => {
                let rows = (
                    self.states.par_chunks_mut(chunk),
                    self.controls.par_chunks_mut(chunk),
                    self.model_refs.par_chunks(chunk),
                    self.health.par_chunks_mut(chunk),
                );
                match held {
                    true => rows.into_par_iter().for_each(|(s, c, m, h)| run((s, c, m, None, h))),
                    false => (rows.into_par_iter(), self.pilots.par_chunks_mut(chunk))
                        .into_par_iter()
                        .for_each(|((s, c, m, h), p)| run((s, c, m, Some(p), h))),
                }
            }
            false => {
                let pilots = (!held).then_some(&mut self.pilots[..]);
                run((&mut self.states, &mut self.controls, &self.model_refs, pilots, &mut self.health))
            }
        }
        self.step_index += 1;
    }
}

/// SplitMix64: a tiny counter-based generator, so the bench fleet is the same on every run.
fn splitmix64(index: u64, salt: u64) -> f64 {
    let mut z = index.wrapping_mul(0x9E37_79B9_7F4A_7C15).wrapping_add(salt.wrapping_mul(0xBF58_476D_1CE4_E5B9));
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64
}

/// The benchmark fleet: `count` aircraft about one trimmed cruise state, dispersed in
/// heading (any), altitude (±300 m), airspeed (±2 %), angle of attack (±0.005 rad) and
/// position (a 1 km grid), all flying the trim controls. Deterministic in `count`.
pub fn dispersed_cruise(trim_state: &State, trim_controls: &Controls, count: usize) -> Vec<(State, Controls)> {
    let side = (count as f64).sqrt().ceil() as usize;
    (0..count)
        .map(|index| {
            let draw = |salt| 2.0 * splitmix64(index as u64, salt) - 1.0;
            let state = State {
                heading_rad: std::f64::consts::PI * draw(1),
                altitude_m: trim_state.altitude_m + 300.0 * draw(2),
                airspeed_mps: trim_state.airspeed_mps * (1.0 + 0.02 * draw(3)),
                alpha_rad: trim_state.alpha_rad + 0.005 * draw(4),
                east_m: 1000.0 * (index % side) as f64,
                north_m: 1000.0 * (index / side) as f64,
                ..*trim_state
            };
            (state, *trim_controls)
        })
        .collect()
}
