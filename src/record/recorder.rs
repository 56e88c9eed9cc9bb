//! The recorder as an engine plugin ([`RecorderPlugin`]): its systems copy the logged
//! instant into a recycled [`Frame`] and hand it to the writer thread over a bounded
//! channel; they never do I/O, and after warm-up they allocate only the watch tick's two
//! short lists of references (one entry per watched aircraft).
//!
//! - [`sample_watch`] (Observe set, on watch ticks): the watch list's full state at t_k
//!   with its Table 1.2 outputs, computed in lanes for these few aircraft only
//!   (`systems::observe::listed_block_outputs`: the bits of the engine's block bridges), so
//!   the fleet need not observe at the watch rate.
//! - [`record_output`] (Output set, before `advance_clock`, every tick): the fleet-wide
//!   snapshot from the observed outputs on fleet ticks (marked to be drawn on pose ticks), the
//!   tick's new events, the flush flag; sends the frame.

use std::collections::HashMap;
use std::sync::Mutex;
use std::sync::mpsc::{Receiver, TryRecvError};

use bevy_ecs::prelude::*;

use super::schema::{AircraftState, FleetState};
use super::handover::{FrameSender, ToWriter};
use super::{Frame, RecordingPlan, WatchSample};
use crate::model::{Controls, FlightModel, State};
use crate::step::Health;
use crate::systems::observe::{BlockOutputs, block_outputs, listed_block_outputs};
use crate::systems::pilots::EarlyControlReads;
use crate::systems::schedule::advance_clock;
use crate::systems::*;

/// One watched aircraft of the fleet.
#[derive(Clone, Copy, Debug)]
pub struct Watched {
    /// Its position in the watch list (selects its channels).
    pub slot: u32,
    /// The id it is recorded under (its fleet id unless [`super::RecordedIds`] say otherwise).
    pub id: u32,
    pub fleet_id: u32,
    pub entity: Entity,
}

/// The simulation side of a recording.
#[derive(Resource)]
pub struct Recorder {
    plan: RecordingPlan,
    /// `None` once the writer thread has stopped (finished or failed): nothing more is sent.
    sender: Option<FrameSender>,
    /// Frames the writer has written and sent back (a `Mutex` only to make the resource
    /// `Sync`; always reached through `get_mut`, never locked).
    free: Mutex<Receiver<Box<Frame>>>,
    /// The frame of the current tick, if one was started.
    frame: Option<Box<Frame>>,
    watch: Vec<Watched>,
    /// The watch list's block outputs of the tick (reused).
    watch_outputs: Vec<Option<BlockOutputs>>,
    /// With recorded ids ([`super::RecordedIds`]): fleet id → recorded id of the watched
    /// aircraft, whose events alone are recorded. `None`: every event, by fleet id.
    event_ids: Option<HashMap<u32, u32>>,
    /// Aircraft ids 0..fleet_size index the fleet snapshot's arrays.
    fleet_size: usize,
    /// Frames dropped because the writer had stopped.
    pub dropped_frames: u64,
}

impl Recorder {
    pub(crate) fn new(
        plan: RecordingPlan,
        sender: FrameSender,
        free: Receiver<Box<Frame>>,
        watch: Vec<Watched>,
        event_ids: Option<HashMap<u32, u32>>,
        fleet_size: usize,
    ) -> Self {
        Recorder { plan, sender: Some(sender), free: Mutex::new(free), frame: None, watch, watch_outputs: Vec::new(), event_ids, fleet_size, dropped_frames: 0 }
    }

    /// True while the writer thread accepts frames.
    pub fn is_writing(&self) -> bool {
        self.sender.is_some()
    }

    /// The current tick's frame: reused from the writer's returns, new only while warming up.
    fn frame(&mut self, clock: &SimClock) -> &mut Frame {
        let free = self.free.get_mut().ok();
        let frame = self.frame.get_or_insert_with(|| match free.map(|free| free.try_recv()) {
            Some(Ok(frame)) => frame,
            Some(Err(TryRecvError::Empty | TryRecvError::Disconnected)) | None => Box::default(),
        });
        if frame.step_index != clock.step_index || !frame.is_worth_sending() {
            frame.reset(clock.step_index, clock.time_s());
        }
        frame
    }

    /// Hands the current frame to the writer (blocking while its queue is full), waking it
    /// for a fleet snapshot or a flush; watch samples and events wait in the queue for the
    /// next of those ([`super::handover`]).
    fn send(&mut self) {
        let Some(frame) = self.frame.take() else { return };
        let Some(sender) = &self.sender else {
            self.dropped_frames += 1;
            return;
        };
        let wake = frame.has_fleet || frame.flush;
        if sender.send(ToWriter::Frame(frame), wake).is_err() {
            self.sender = None;
            self.dropped_frames += 1;
        }
    }
}

/// Watch ticks only: samples each watched aircraft at t_k (before the step), its block
/// outputs computed in lanes for the whole watch list.
pub fn sample_watch(
    clock: Res<SimClock>,
    models: Res<ModelTable>,
    mut recorder: ResMut<Recorder>,
    query: Query<(&Aircraft, &FlightState, &ControlInputs, &Status)>,
) {
    if !recorder.plan.is_watch_tick(clock.step_index) || recorder.sender.is_none() {
        return;
    }
    let recorder = &mut *recorder;
    let watch = std::mem::take(&mut recorder.watch);
    let mut outputs = std::mem::take(&mut recorder.watch_outputs);
    let rows: Vec<_> = watch
        .iter()
        .filter_map(|watched| {
            let (aircraft, state, controls, status) = query.get(watched.entity).ok()?;
            let model = models.0.get(aircraft.model.0 as usize)?;
            Some((watched, model, &state.0, &controls.0, &status.health))
        })
        .collect();
    let blocks: Vec<_> = rows.iter().map(|&(_, model, x, u, _)| (model, x, u)).collect();
    listed_block_outputs(&blocks, &mut outputs);
    let frame = recorder.frame(&clock);
    for (&(watched, _, x, u, health), blocks) in rows.iter().zip(&outputs) {
        let Some(blocks) = blocks else { continue };
        let sample = watch_state_of(blocks, &clock, watched.id, x, u, health);
        frame.watch.push(WatchSample { slot: watched.slot, state: sample });
    }
    recorder.watch = watch;
    recorder.watch_outputs = outputs;
}

/// Every tick: adds the fleet snapshot (fleet ticks), the new events and the flush flag to
/// the tick's frame and sends it if it holds anything.
pub fn record_output(
    clock: Res<SimClock>,
    log: Res<EventLog>,
    mut recorder: ResMut<Recorder>,
    query: Query<(&Aircraft, &MotionOutputs, &Status, &EnvironmentOut, &PropulsionOut)>,
) {
    let step = clock.step_index;
    let fleet_tick = recorder.plan.is_fleet_tick(step);
    let flush = recorder.plan.is_flush_tick(step);
    let new_events = log.events.get(log.new_from..).unwrap_or_default();
    let pending_watch = recorder.frame.is_some();
    if recorder.sender.is_none() || !(fleet_tick || flush || pending_watch || !new_events.is_empty()) {
        recorder.frame = None;
        return;
    }
    let (fleet_size, plan) = (recorder.fleet_size, recorder.plan);
    let event_ids = recorder.event_ids.take();
    let frame = recorder.frame(&clock);
    if fleet_tick {
        fill_fleet_state(&mut frame.fleet, fleet_size, &clock, query.iter());
        frame.has_fleet = true;
        frame.has_poses = plan.is_pose_tick(step);
    }
    match &event_ids {
        None => frame.events.extend_from_slice(new_events),
        Some(ids) => frame.events.extend(new_events.iter().filter_map(|event| {
            ids.get(&event.aircraft.0).map(|&id| FleetEvent { aircraft: AircraftId(id), ..*event })
        })),
    }
    frame.flush = flush;
    recorder.event_ids = event_ids;
    recorder.send();
}

type FleetRow<'a> = (&'a Aircraft, &'a MotionOutputs, &'a Status, &'a EnvironmentOut, &'a PropulsionOut);

/// The fleet snapshot in id order (entry i is aircraft i), into the frame's reused arrays.
fn fill_fleet_state<'a>(fleet: &mut FleetState, fleet_size: usize, clock: &SimClock, rows: impl Iterator<Item = FleetRow<'a>>) {
    fleet.time_s = clock.time_s();
    fleet.step_index = clock.step_index;
    resize_columns(fleet, fleet_size);
    for (aircraft, motion, status, environment, propulsion) in rows {
        let i = aircraft.id.0 as usize;
        if i >= fleet.id.len() {
            resize_columns(fleet, i + 1);
        }
        let x = &motion.0;
        fleet.east_m[i] = x.east_m as f32;
        fleet.north_m[i] = x.north_m as f32;
        fleet.altitude_m[i] = x.altitude_m as f32;
        fleet.airspeed_mps[i] = x.airspeed_mps as f32;
        fleet.mach[i] = environment.mach as f32;
        fleet.calibrated_airspeed_mps[i] = environment.calibrated_airspeed_mps as f32;
        fleet.bank_rad[i] = x.bank_rad as f32;
        fleet.flight_path_rad[i] = x.flight_path_rad as f32;
        fleet.heading_rad[i] = x.heading_rad as f32;
        fleet.alpha_rad[i] = x.alpha_rad as f32;
        fleet.roll_rate_radps[i] = x.roll_rate_radps as f32;
        fleet.pitch_rate_radps[i] = x.pitch_rate_radps as f32;
        fleet.engine_speed[i] = x.engine_speed as f32;
        fleet.thrust_n[i] = propulsion.0.thrust_total_n as f32;
        fleet.fuel_flow_kgps[i] = propulsion.0.fuel_flow_total_kgps as f32;
        fleet.status[i] = status.health.status as u32;
    }
}

/// Sets every array to `len` entries (ids 0..len, zeros elsewhere), keeping capacity.
fn resize_columns(fleet: &mut FleetState, len: usize) {
    let old = fleet.id.len() as u32;
    fleet.id.extend(old..len as u32);
    for column in [
        &mut fleet.east_m,
        &mut fleet.north_m,
        &mut fleet.altitude_m,
        &mut fleet.airspeed_mps,
        &mut fleet.mach,
        &mut fleet.calibrated_airspeed_mps,
        &mut fleet.bank_rad,
        &mut fleet.flight_path_rad,
        &mut fleet.heading_rad,
        &mut fleet.alpha_rad,
        &mut fleet.roll_rate_radps,
        &mut fleet.pitch_rate_radps,
        &mut fleet.engine_speed,
        &mut fleet.thrust_n,
        &mut fleet.fuel_flow_kgps,
    ] {
        column.resize(len, 0.0);
    }
    fleet.status.resize(len, 0);
}

/// One aircraft's full record at t_k: x, u, and the Flight Environment (eqs 1.10–1.17 with
/// the air data of 1.75–1.79), Aerodynamics (1.38–1.74) and Propulsion (1.18–1.37) block
/// outputs, computed by the same bridges as the fleet's Observe sets.
pub fn watch_state(model: &FlightModel, clock: &SimClock, id: u32, x: &State, u: &Controls, health: &Health) -> AircraftState {
    watch_state_of(&block_outputs(model, x, u), clock, id, x, u, health)
}

/// [`watch_state`] from the aircraft's block outputs.
fn watch_state_of(blocks: &BlockOutputs, clock: &SimClock, id: u32, x: &State, u: &Controls, health: &Health) -> AircraftState {
    let BlockOutputs { environment, aero, propulsion: PropulsionOut(propulsion) } = *blocks;
    let outputs = environment.to_outputs();
    let atmosphere = &outputs.atmosphere;
    AircraftState {
        time_s: clock.time_s(),
        step_index: clock.step_index,
        id,
        status: health.status as u32,
        warnings: u32::from(health.warnings),
        airspeed_mps: x.airspeed_mps,
        bank_rad: x.bank_rad,
        flight_path_rad: x.flight_path_rad,
        heading_rad: x.heading_rad,
        roll_rate_radps: x.roll_rate_radps,
        pitch_rate_radps: x.pitch_rate_radps,
        alpha_rad: x.alpha_rad,
        east_m: x.east_m,
        north_m: x.north_m,
        altitude_m: x.altitude_m,
        engine_speed: x.engine_speed,
        fuel_demand: u.fuel_demand,
        tail_rad: u.tail_rad,
        aileron_rad: u.aileron_rad,
        flap_rad: u.flap_rad,
        geopotential_altitude_m: atmosphere.geopotential_altitude_m,
        temperature_k: atmosphere.temperature_k,
        pressure_pa: atmosphere.pressure_pa,
        density_kgpm3: atmosphere.density_kgpm3,
        speed_of_sound_mps: atmosphere.speed_of_sound_mps,
        gravity_mps2: outputs.gravity_mps2,
        pressure_ratio: atmosphere.delta_rel,
        temperature_ratio: atmosphere.theta_rel,
        density_ratio: atmosphere.sigma_rel,
        mach: environment.mach,
        dynamic_pressure_pa: environment.dynamic_pressure_pa,
        equivalent_airspeed_mps: environment.equivalent_airspeed_mps,
        calibrated_airspeed_mps: environment.calibrated_airspeed_mps,
        thrust_n: propulsion.thrust_total_n,
        fuel_flow_kgps: propulsion.fuel_flow_total_kgps,
        lift_n: aero.lift_n,
        drag_n: aero.drag_n,
        pitching_moment_nm: aero.pitching_moment_nm,
        rolling_moment_nm: aero.rolling_moment_nm,
        lift_coefficient: aero.lift_coefficient,
        alpha_dot_radps: aero.alpha_dot_radps,
        bank_deg: x.bank_rad.to_degrees(),
        flight_path_deg: x.flight_path_rad.to_degrees(),
        heading_deg: x.heading_rad.to_degrees(),
        alpha_deg: x.alpha_rad.to_degrees(),
        roll_rate_degps: x.roll_rate_radps.to_degrees(),
        pitch_rate_degps: x.pitch_rate_radps.to_degrees(),
        tail_deg: u.tail_rad.to_degrees(),
        aileron_deg: u.aileron_rad.to_degrees(),
        flap_deg: u.flap_rad.to_degrees(),
    }
}

/// The recorder as a plugin: the [`Recorder`] resource (the writer's end of the channel)
/// and its two systems; the watch interval as [`EarlyControlReads`], because the watch
/// samples read u_k before the Step set (the Pilots set flies the pilots on those ticks).
pub struct RecorderPlugin(pub Recorder);

impl FleetPlugin for RecorderPlugin {
    const NAME: &'static str = "recorder";

    fn build(self, world: &mut World, schedule: &mut Schedule) {
        let every_steps = self.0.plan.watch_every_steps;
        world.insert_resource(self.0);
        world.insert_resource(EarlyControlReads { every_steps });
        schedule.add_systems(sample_watch.in_set(FlightSet::Observe));
        schedule.add_systems(record_output.in_set(FlightSet::Output).before(advance_clock));
    }
}
