//! One fixed step of an aircraft ([`advance`]) or of a slice of aircraft, eight at a time
//! with the stages' transcendental functions in vector lanes ([`advance_all`]): the pilot
//! (if the aircraft has one) sets u_k from x_k, then integrate, then check the model's
//! validity and the ground. Both give the same bits.
//!
//! The kernel shared by the ECS motion system and the plain hand-written loop of the
//! benchmarks, so the two measure the same work. No allocation, no I/O.

use crate::pilot::{self, Pilot};
use crate::integrator::{self, Integrator};
use crate::maths::lanes::{InstructionSet, LANES, LaneKernel, run_on};
use crate::environment;
use crate::validity::{self, DomainExit};
use crate::{Controls, FlightModel, PreparedControls, State, StateTerms};

pub use crate::validity::{MACH_LIMIT, MACH_WARNING};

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
    /// Geopotential altitude above 20 km, where the ISA of eq 1.10 is undefined (SPEC_NOTES
    /// §2.2): frozen at the last state below the ceiling, at the interpolated crossing time.
    AboveCeiling = 4,
    /// V ≤ 0, where eqs 1.7 and 1.63 divide by V: frozen at the last state with V > 0, at
    /// the interpolated time V reached 0.
    AirspeedNotPositive = 5,
}

impl FlightStatus {
    /// The status of an aircraft that left the model's domain at `exit`.
    fn of_exit(exit: DomainExit) -> FlightStatus {
        match exit {
            DomainExit::AboveCeiling => FlightStatus::AboveCeiling,
            DomainExit::AirspeedNotPositive => FlightStatus::AirspeedNotPositive,
        }
    }
}

/// Validity warnings, set once when first seen (bits of [`Health::warnings`]).
/// Bit 0 is no longer used: above the ceiling now stops the aircraft
/// ([`FlightStatus::AboveCeiling`]).
pub mod warning {
    /// Mach above 0.85.
    pub const HIGH_MACH: u8 = 1 << 1;
    /// Engine speed ω below flight idle 0.325 (engine model invalid).
    pub const ENGINE_BELOW_RANGE: u8 = 1 << 2;
    /// |α| above 0.3 rad, the plausible range of the linear lift (the bound trim uses).
    pub const ALPHA_BEYOND_VALIDITY: u8 = 1 << 3;
    /// Every warning bit, in the order the event log reports them.
    pub const EACH: [u8; 3] = [HIGH_MACH, ENGINE_BELOW_RANGE, ALPHA_BEYOND_VALIDITY];
    /// Every warning bit.
    pub const ALL: u8 = HIGH_MACH | ENGINE_BELOW_RANGE | ALPHA_BEYOND_VALIDITY;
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
    finish(&next, state, health, dt_s, time_s)
}

/// One aircraft of a batch, by reference into the caller's storage.
pub struct Lane<'a> {
    pub model: &'a FlightModel,
    pub state: &'a mut State,
    /// u held during the step; a pilot overwrites it with u_k first.
    pub controls: &'a mut Controls,
    /// The plan that flies the aircraft this step, if any (`None`: u is held as given).
    pub pilot: Option<Pilot<'a>>,
    pub health: &'a mut Health,
}

/// [`advance`] of one lane, its pilot (if any) first setting u_k from x_k and the air there.
#[inline]
pub fn advance_lane(integrator: Integrator, dt_s: f64, time_s: f64, lane: Lane<'_>) -> StepChange {
    let Lane { model, state, controls, pilot, health } = lane;
    if health.status != FlightStatus::Flying {
        return StepChange::default();
    }
    if let Some(mut pilot) = pilot {
        *controls = pilot.command(model, time_s, dt_s, state);
    }
    advance(model, integrator, dt_s, time_s, state, controls, health)
}

/// Advances every flying aircraft of `lanes` by `dt_s`, [`LANES`] at a time through the
/// vector kernel (the rest one by one through [`advance_lane`]); returns how many changed
/// status or warnings. Every aircraft gets exactly the bits [`advance_lane`] would give it,
/// whatever the batch it falls in and whatever the CPU's instruction set.
pub fn advance_all<'a>(integrator: Integrator, dt_s: f64, time_s: f64, lanes: impl IntoIterator<Item = Lane<'a>>) -> usize {
    advance_all_on(InstructionSet::detected(), integrator, dt_s, time_s, lanes)
}

/// [`advance_all`] on a given instruction set (one the CPU has: see
/// [`InstructionSet::is_available`]; any other runs the baseline kernel).
pub fn advance_all_on<'a>(
    instruction_set: InstructionSet,
    integrator: Integrator,
    dt_s: f64,
    time_s: f64,
    lanes: impl IntoIterator<Item = Lane<'a>>,
) -> usize {
    let mut flying = lanes.into_iter().filter(|lane| lane.health.status == FlightStatus::Flying).fuse();
    let mut changed = 0;
    loop {
        let batch: [Option<Lane<'a>>; LANES] = std::array::from_fn(|_| flying.next());
        if batch.iter().any(Option::is_none) {
            for lane in batch.into_iter().flatten() {
                changed += usize::from(advance_lane(integrator, dt_s, time_s, lane).any());
            }
            return changed;
        }
        let mut batch = batch.map(|lane| lane.expect("checked: every lane is filled"));
        changed += run_on(instruction_set, StepBatch { integrator, dt_s, time_s, batch: &mut batch });
    }
}

/// One full batch of the step, as a kernel compiled per instruction set.
struct StepBatch<'b, 'a> {
    integrator: Integrator,
    dt_s: f64,
    time_s: f64,
    batch: &'b mut [Lane<'a>; LANES],
}

impl LaneKernel for StepBatch<'_, '_> {
    type Output = usize;
    #[inline(always)]
    fn run(self) -> usize {
        advance_batch_lanes(self.integrator, self.dt_s, self.time_s, self.batch)
    }
}

/// [`LANES`] flying aircraft through one step: the first stage's transcendental terms in
/// lanes ([`StateTerms::for_lanes`]), from which the pilots read the air to set u_k; then
/// every stage's terms in lanes and each aircraft's blocks.
#[inline(always)]
fn advance_batch_lanes(integrator: Integrator, dt_s: f64, time_s: f64, batch: &mut [Lane<'_>; LANES]) -> usize {
    let states: [State; LANES] = std::array::from_fn(|lane| *batch[lane].state);
    let models: [&FlightModel; LANES] = std::array::from_fn(|lane| batch[lane].model);
    let first_stage = StateTerms::for_lanes(&states);
    fly_pilots(time_s, dt_s, batch, &models, &states, &first_stage);
    let prepared = FlightModel::prepare_lanes(models, std::array::from_fn(|lane| &*batch[lane].controls));
    let mut rates = BatchRates { models: &models, prepared: &prepared, first_stage: Some(first_stage) };
    let next = integrator::step_lanes(integrator, &states, dt_s, &mut rates);
    let mut changed = 0;
    for (lane, next) in batch.iter_mut().zip(&next) {
        changed += usize::from(finish(next, lane.state, lane.health, dt_s, time_s).any());
    }
    changed
}

/// The batch's pilots set u_k from x_k, reading the air from the first stage's terms (the
/// environment block's atmosphere, as [`advance_lane`] computes it).
#[inline(always)]
fn fly_pilots(
    time_s: f64,
    dt_s: f64,
    batch: &mut [Lane<'_>; LANES],
    models: &[&FlightModel; LANES],
    states: &[State; LANES],
    terms: &[StateTerms; LANES],
) {
    if batch.iter().all(|lane| lane.pilot.is_none()) {
        return;
    }
    let altitudes = terms.map(|terms| terms.altitude);
    let pilots = batch.each_mut().map(|lane| lane.pilot.as_mut());
    let commands = pilot::command_lanes(time_s, dt_s, pilots, models, states, &altitudes);
    for (lane, command) in batch.iter_mut().zip(commands) {
        if let Some(controls) = command {
            *lane.controls = controls;
        }
    }
}

/// One stage of a batch: the terms in lanes (the first stage's already computed), then
/// each aircraft's blocks.
struct BatchRates<'a> {
    models: &'a [&'a FlightModel; LANES],
    prepared: &'a [PreparedControls; LANES],
    first_stage: Option<[StateTerms; LANES]>,
}

impl integrator::LaneRates<LANES> for BatchRates<'_> {
    #[inline(always)]
    fn rates(&mut self, stage: &[State; LANES]) -> [State; LANES] {
        // Every integrator's first stage is at x itself, where the terms were computed.
        let terms = self.first_stage.take().unwrap_or_else(|| StateTerms::for_lanes(stage));
        let mut rates = *stage;
        for lane in 0..LANES {
            rates[lane] = self.models[lane].derivative_with_terms(&stage[lane], &self.prepared[lane], &terms[lane]);
        }
        rates
    }
}

/// Accepts `next` as the aircraft's state after the step, or stops it: diverged (not finite
/// in every recorded type: [`State::is_recordable`]), limit exceeded (Mach ≥ 1), out of the
/// model's domain ([`validity::domain_exit`]: V ≤ 0 or above the ceiling) or landed
/// (interpolated to h = 0), whichever boundary the step crosses first. Records new warnings.
#[inline(always)]
fn finish(next: &State, state: &mut State, health: &mut Health, dt_s: f64, time_s: f64) -> StepChange {
    let end_time_s = time_s + dt_s;
    let mut change = StepChange::default();
    if !next.is_recordable() {
        return stop(health, FlightStatus::Diverged, end_time_s);
    }
    let geopotential_m = environment::geopotential_from_geometric_m(next.altitude_m);
    let mach = next.airspeed_mps / speed_of_sound_at(geopotential_m);
    if !(mach < MACH_LIMIT) {
        *state = *next;
        return stop(health, FlightStatus::LimitExceeded, end_time_s);
    }
    let ground = (next.altitude_m <= 0.0).then(|| validity::crossing_fraction(state.altitude_m, next.altitude_m, 0.0));
    if let Some((exit, fraction)) = validity::domain_exit(state, next, geopotential_m)
        && ground.is_none_or(|contact| fraction < contact)
    {
        return stop(health, FlightStatus::of_exit(exit), time_s + fraction * dt_s);
    }
    if let Some(contact_fraction) = ground {
        *state = interpolate(state, next, contact_fraction);
        state.altitude_m = 0.0;
        return stop(health, FlightStatus::Landed, time_s + contact_fraction * dt_s);
    }
    *state = *next;
    let warnings = warnings_of(state, mach);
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

/// Warning bits that apply to a state at Mach M ([`validity`]'s accuracy marks).
#[inline]
pub fn warnings_of(state: &State, mach: f64) -> u8 {
    let mut bits = 0;
    if validity::mach_beyond_accuracy(mach) {
        bits |= warning::HIGH_MACH;
    }
    if validity::engine_below_range(state.engine_speed) {
        bits |= warning::ENGINE_BELOW_RANGE;
    }
    if validity::alpha_beyond_validity(state.alpha_rad) {
        bits |= warning::ALPHA_BEYOND_VALIDITY;
    }
    bits
}

/// Linear interpolation between two states.
#[inline]
fn interpolate(from: &State, to: &State, fraction: f64) -> State {
    let (a, b) = (from.to_array(), to.to_array());
    State::from_array(std::array::from_fn(|i| a[i] + fraction * (b[i] - a[i])))
}
