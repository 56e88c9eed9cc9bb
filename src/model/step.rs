//! One fixed step of an aircraft ([`advance`]) or of a slice of aircraft, [`LANES`] at a time
//! with the stages' transcendental functions in vector lanes ([`advance_all`]): the pilot
//! (if the aircraft has one) sets u_k from x_k, then integrate, then check the model's
//! validity and the ground. Both give the same bits.
//!
//! The kernel shared by the ECS motion system and the plain hand-written loop of the
//! benchmarks, so the two measure the same work. No allocation, no I/O.

use crate::pilot::{self, Pilot};
use crate::integrator::{self, Integrator};
use crate::maths::{F64s, Gather, Real};
use crate::maths::lanes::{InstructionSet, LANES, LaneKernel, run_on};
use crate::environment::{self, AltitudeTerms, EnvironmentOptions, MAX_GEOPOTENTIAL_M};
use crate::propulsion::IDLE_SPEED;
use crate::validity::{self, DomainExit, MAX_ALPHA_RAD};
use crate::{Controls, FlightModel, PreparedControls, State, StateTerms};
use crate::batch::BatchModels;
pub use crate::batch::LaneSlot;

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
pub fn advance_lane(integrator: Integrator, dt_s: f64, time_s: f64, mut lane: Lane<'_>) -> StepChange {
    advance_lane_in_place(integrator, dt_s, time_s, &mut lane)
}

/// [`advance_lane`] through a reference to the lane (the batches of [`advance_all`]).
#[inline]
fn advance_lane_in_place(integrator: Integrator, dt_s: f64, time_s: f64, lane: &mut Lane<'_>) -> StepChange {
    if lane.health.status != FlightStatus::Flying {
        return StepChange::default();
    }
    if let Some(pilot) = lane.pilot.as_mut() {
        *lane.controls = pilot.command(lane.model, time_s, dt_s, lane.state);
    }
    advance(lane.model, integrator, dt_s, time_s, lane.state, lane.controls, lane.health)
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
    advance_all_kept(instruction_set, integrator, dt_s, time_s, lanes, &mut [])
}

/// [`advance_all_on`], the constants of the batches that mix models kept in `slots` (batch
/// `k` of the flying lanes in `slots[k]`, while there are slots) for the next tick over the
/// same lanes (see [`LaneSlot`]). The bits do not depend on the slots.
///
/// Windows of the flying lanes are collected into one buffer, then taken LANES at a time by
/// reference: filling a batch array from the iterator and unwrapping it ran out of line and
/// moved every lane twice (about a sixth of the kernel's time in a profile). The buffer
/// stays small whatever the fleet. Each batch goes through [`advance_batch_on`], which is
/// not generic over the iterator: the kernel is compiled once per instruction set in this
/// crate, not again for every caller's iterator type (that had made the engine's crate
/// take several times longer to build).
pub fn advance_all_kept<'a>(
    instruction_set: InstructionSet,
    integrator: Integrator,
    dt_s: f64,
    time_s: f64,
    lanes: impl IntoIterator<Item = Lane<'a>>,
    slots: &mut [LaneSlot],
) -> usize {
    let mut flying = lanes.into_iter().filter(|lane| lane.health.status == FlightStatus::Flying);
    let mut window: Vec<Lane<'a>> = Vec::with_capacity(WINDOW_LANES);
    let mut slots = slots.iter_mut();
    let mut models = BatchModels::default();
    let mut changed = 0;
    loop {
        window.clear();
        window.extend(flying.by_ref().take(WINDOW_LANES));
        let mut batches = window.chunks_exact_mut(LANES);
        for batch in batches.by_ref() {
            let batch: &mut [Lane<'a>; LANES] = batch.try_into().expect("chunks_exact_mut gives whole batches");
            changed += match models.of_kept(slots.next(), std::array::from_fn(|lane| batch[lane].model)) {
                Some(model) => advance_batch_on(instruction_set, model, integrator, dt_s, time_s, batch, LANES),
                None => one_by_one(integrator, dt_s, time_s, batch),
            };
        }
        let rest = batches.into_remainder();
        changed += match rest.len() {
            0 => 0,
            len if len < PADDED_FROM => one_by_one(integrator, dt_s, time_s, rest),
            _ => padded(instruction_set, &mut models, slots.next(), integrator, dt_s, time_s, rest),
        };
        if window.len() < WINDOW_LANES {
            return changed;
        }
    }
}

/// Fewest aircraft left after a run's whole batches that fly as one padded batch
/// ([`padded`]) rather than one by one. In a profile of the 1000-aircraft bench before the
/// padding, the 8 aircraft of the scalar path took 3.3 % of the samples and the 992 in lanes
/// 64 %: about 6.5 lanes per scalar step, so a batch of 16 lanes pays from 3 aircraft on.
const PADDED_FROM: usize = 4;

/// The last `lanes` of a run (fewer than [`LANES`]) as one batch: the empty lanes fly copies
/// of the first aircraft (without its pilot) in spare storage, and their results are thrown
/// away. Each lane's arithmetic is its own, so the real lanes get their bits.
fn padded(
    instruction_set: InstructionSet,
    models: &mut BatchModels,
    slot: Option<&mut LaneSlot>,
    integrator: Integrator,
    dt_s: f64,
    time_s: f64,
    lanes: &mut [Lane<'_>],
) -> usize {
    let real = lanes.len();
    let first_model = lanes[0].model;
    let Some(model) = models.of_kept(slot, std::array::from_fn(|lane| lanes.get(lane).map_or(first_model, |lane| lane.model))) else {
        return one_by_one(integrator, dt_s, time_s, lanes);
    };
    let mut spares = [(*lanes[0].state, *lanes[0].controls, *lanes[0].health); LANES];
    let (mut spares, mut lanes) = (spares.iter_mut(), lanes.iter_mut());
    let mut batch: [Lane<'_>; LANES] = std::array::from_fn(|_| match lanes.next() {
        Some(lane) => Lane {
            model: lane.model,
            state: &mut *lane.state,
            controls: &mut *lane.controls,
            pilot: lane.pilot.as_mut().map(|pilot| Pilot { plan: pilot.plan, memory: &mut *pilot.memory }),
            health: &mut *lane.health,
        },
        None => {
            let (state, controls, health) = spares.next().expect("a spare per empty lane");
            Lane { model: first_model, state, controls, pilot: None, health }
        }
    });
    advance_batch_on(instruction_set, model, integrator, dt_s, time_s, &mut batch, real)
}

/// [`advance_batch`] compiled for `instruction_set`: one kernel per set, whatever the caller.
#[inline(never)]
fn advance_batch_on(
    instruction_set: InstructionSet,
    model: &FlightModel<F64s>,
    integrator: Integrator,
    dt_s: f64,
    time_s: f64,
    batch: &mut [Lane<'_>; LANES],
    real: usize,
) -> usize {
    run_on(instruction_set, BatchStep { model, integrator, dt_s, time_s, batch, real })
}

/// One batch's step as a kernel for [`run_on`].
struct BatchStep<'m, 'b, 'l> {
    model: &'m FlightModel<F64s>,
    integrator: Integrator,
    dt_s: f64,
    time_s: f64,
    batch: &'b mut [Lane<'l>; LANES],
    /// Lanes `..real` are aircraft; the rest pad a run's last batch ([`padded`]).
    real: usize,
}

impl LaneKernel for BatchStep<'_, '_, '_> {
    type Output = usize;
    #[inline(always)]
    fn run(self) -> usize {
        let BatchStep { model, integrator, dt_s, time_s, batch, real } = self;
        advance_batch(model, integrator, dt_s, time_s, batch, real)
    }
}

/// Lanes collected at a time by [`advance_all`] (a whole number of batches).
const WINDOW_LANES: usize = 16 * LANES;

/// [`advance_lane`] of each of `lanes`; how many changed status or warnings.
fn one_by_one(integrator: Integrator, dt_s: f64, time_s: f64, lanes: &mut [Lane<'_>]) -> usize {
    lanes.iter_mut().map(|lane| usize::from(advance_lane_in_place(integrator, dt_s, time_s, lane).any())).sum()
}

/// [`LANES`] flying aircraft through one step in vector lanes: the first stage's
/// transcendental terms, from which the pilots read the air to set u_k; then every stage's
/// blocks; then the validity and ground checks of lanes `..real` (the others pad the batch:
/// their results are dropped).
#[inline(always)]
fn advance_batch(model: &FlightModel<F64s>, integrator: Integrator, dt_s: f64, time_s: f64, batch: &mut [Lane<'_>; LANES], real: usize) -> usize {
    let states = State::gather(std::array::from_fn(|lane| &*batch[lane].state));
    let first_stage = StateTerms::new(&states);
    fly_pilots(time_s, dt_s, batch, &model.environment, &first_stage.altitude);
    let prepared = model.prepare(&Controls::gather(std::array::from_fn(|lane| &*batch[lane].controls)));
    let mut rates = BatchRates { model, prepared: &prepared, first_stage: Some(first_stage) };
    let next = integrator::step_generic(integrator, &states, dt_s, &mut rates);
    let quiet = quiet(&next);
    let mut changed = 0;
    for (index, lane) in batch.iter_mut().enumerate().take(real) {
        if quiet.0[index] {
            *lane.state = next.lane(index);
        } else {
            changed += usize::from(finish(&next.lane(index), lane.state, lane.health, dt_s, time_s).any());
        }
    }
    changed
}

/// Where [`finish`] would accept the state and flag nothing: finite in every recorded type,
/// inside the model's domain ([`validity`]: V > 0, below the ceiling) and its accuracy marks
/// (Mach ≤ 0.85, |α| ≤ 0.3 rad, the engine in its range), above the ground. The checks of a
/// batch in lanes; only the other lanes go through [`finish`] one by one.
#[inline(always)]
pub fn quiet<R: Real>(next: &State<R>) -> R::Mask {
    let geopotential_m = environment::geopotential_from_geometric_m(next.altitude_m);
    let mach = next.airspeed_mps / speed_of_sound_at(geopotential_m);
    next.recordable()
        & R::splat(0.0).lt(next.airspeed_mps)
        & mach.le(R::splat(MACH_WARNING))
        & next.alpha_rad.abs().le(R::splat(MAX_ALPHA_RAD))
        & R::splat(0.0).lt(next.altitude_m)
        & geopotential_m.le(R::splat(MAX_GEOPOTENTIAL_M))
        & R::splat(IDLE_SPEED - 1e-9).le(next.engine_speed)
}

/// The batch's pilots set u_k from x_k, reading the air from the first stage's terms (the
/// environment block's atmosphere, as [`advance_lane`] computes it) under the batch's
/// environment options, which its aircraft share ([`FlightModel::gather`]): a dispersed
/// study's batch would otherwise read 16 models' options, one cache line each, at every step.
#[inline(always)]
fn fly_pilots(time_s: f64, dt_s: f64, batch: &mut [Lane<'_>; LANES], environment: &EnvironmentOptions, altitude: &AltitudeTerms<F64s>) {
    if batch.iter().all(|lane| lane.pilot.is_none()) {
        return;
    }
    let environments = [environment; LANES];
    let states: [State; LANES] = std::array::from_fn(|lane| *batch[lane].state);
    let altitudes = std::array::from_fn(|lane| altitude.lane(lane));
    let pilots = batch.each_mut().map(|lane| lane.pilot.as_mut());
    let commands = pilot::command_lanes(time_s, dt_s, pilots, &environments, &states, &altitudes);
    for (lane, command) in batch.iter_mut().zip(commands) {
        if let Some(controls) = command {
            *lane.controls = controls;
        }
    }
}

/// One stage of a batch in lanes (the first stage's terms already computed).
struct BatchRates<'a> {
    model: &'a FlightModel<F64s>,
    prepared: &'a PreparedControls<F64s>,
    first_stage: Option<StateTerms<F64s>>,
}

impl integrator::Rates<F64s> for BatchRates<'_> {
    #[inline(always)]
    fn rates(&mut self, stage: &State<F64s>) -> State<F64s> {
        // Every integrator's first stage is at x itself, where the terms were computed.
        let terms = self.first_stage.take().unwrap_or_else(|| StateTerms::new(stage));
        self.model.derivative_with_terms(stage, self.prepared, &terms)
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
#[inline(always)]
fn speed_of_sound_at<R: Real>(geopotential_m: R) -> R {
    environment::speed_of_sound_mps(environment::temperature_k(geopotential_m))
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

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// States across and beyond every limit [`finish`] checks.
    fn probes() -> Vec<State> {
        let mut random = rand_chacha::ChaCha8Rng::seed_from_u64(14);
        let specials = [f64::NAN, f64::INFINITY, 1e39, -1e39, 0.0, -0.0];
        (0..20_000)
            .map(|index| {
                let mut x = State {
                    airspeed_mps: random.random_range(-10.0..400.0),
                    alpha_rad: random.random_range(-0.4..0.4),
                    flight_path_rad: random.random_range(-0.5..0.5),
                    altitude_m: random.random_range(-50.0..25_000.0),
                    engine_speed: random.random_range(0.2..1.1),
                    ..State::default()
                };
                if index % 50 == 0 {
                    let mut components = x.to_array();
                    components[index / 50 % 11] = specials[index / 550 % specials.len()];
                    x = State::from_array(components);
                }
                x
            })
            .collect()
    }

    #[test]
    fn quiet_states_are_exactly_those_finish_accepts_without_a_change() {
        let (mut quiet_count, mut flagged_count) = (0, 0);
        for next in probes() {
            let (mut state, mut health) = (State { altitude_m: 100.0, ..State::default() }, Health::default());
            let change = finish(&next, &mut state, &mut health, 0.01, 1.0);
            let accepted = !change.any() && state.to_array().map(f64::to_bits) == next.to_array().map(f64::to_bits);
            assert_eq!(quiet(&next), accepted, "{next:?}: finish changed {change:?}");
            if accepted { quiet_count += 1 } else { flagged_count += 1 }
        }
        assert!(quiet_count > 5_000 && flagged_count > 5_000, "{quiet_count} quiet, {flagged_count} flagged");
    }

    #[test]
    fn quiet_in_lanes_is_quiet_lane_by_lane() {
        for batch in probes().chunks_exact(LANES) {
            let lanes = quiet(&State::<F64s>::gather(std::array::from_fn(|lane| &batch[lane])));
            assert_eq!(lanes.0, std::array::from_fn(|lane| quiet(&batch[lane])));
        }
    }
}
