//! A scene's fleet: the one place where a scene's groups (or a study's samples) become
//! aircraft, in the ECS engine ([`Fleet`]) or the plain loop ([`PlainFleet`]) alike, so
//! that `run`, `bench --scene` and Monte Carlo fly the same aircraft in the same order.

use std::collections::BTreeMap;

use skyfleet_model::pilot::PlanEntry;
use skyfleet_model::scene::{GroupSetup, Scene};
use skyfleet_model::{Controls, FlightModel, State};

use crate::components::ModelRef;
use crate::fleet::{Fleet, FleetConfig, FleetError};
use crate::plain_loop::PlainFleet;

/// Where aircraft are spawned: models and plans are tables, aircraft index them.
pub trait FleetBuilder {
    /// Adds a model; returns its index.
    fn add_model(&mut self, model: FlightModel) -> u32;
    /// Adds a control plan; returns its index.
    fn add_plan(&mut self, entry: PlanEntry) -> u32;
    /// Adds aircraft (model index, x0, u0, plan index or `None` to hold u0); ids follow
    /// the order given.
    fn spawn(&mut self, aircraft: Vec<(u32, State, Controls, Option<u32>)>);
}

impl FleetBuilder for Fleet {
    fn add_model(&mut self, model: FlightModel) -> u32 {
        Fleet::add_model(self, model).0
    }
    fn add_plan(&mut self, entry: PlanEntry) -> u32 {
        Fleet::add_plan(self, entry)
    }
    fn spawn(&mut self, aircraft: Vec<(u32, State, Controls, Option<u32>)>) {
        self.spawn_planned(aircraft.into_iter().map(|(model, state, controls, plan)| (ModelRef(model), state, controls, plan)));
    }
}

impl FleetBuilder for PlainFleet {
    fn add_model(&mut self, model: FlightModel) -> u32 {
        PlainFleet::add_model(self, model)
    }
    fn add_plan(&mut self, entry: PlanEntry) -> u32 {
        PlainFleet::add_plan(self, entry)
    }
    fn spawn(&mut self, aircraft: Vec<(u32, State, Controls, Option<u32>)>) {
        for (model, state, controls, plan) in aircraft {
            self.push_flown(model, state, controls, plan);
        }
    }
}

/// Spawns `groups` in order: each model name's model once, each flown group's plan once,
/// every aircraft of a group with the group's base controls (ids follow group order).
pub fn spawn_groups(builder: &mut impl FleetBuilder, groups: &[GroupSetup]) {
    let mut models = BTreeMap::new();
    let mut aircraft = Vec::with_capacity(groups.iter().map(|group| group.states.len()).sum());
    for group in groups {
        let model = *models.entry(group.model_name.as_str()).or_insert_with(|| builder.add_model(group.model));
        let plan = group.plan_entry().map(|entry| builder.add_plan(entry));
        aircraft.extend(group.states.iter().map(|state| (model, *state, group.plan.base, plan)));
    }
    builder.spawn(aircraft);
}

/// How a scene's fleet steps: its `[simulation]` section, observing nothing (a recorder
/// adds what it reads: `RecordingPlan::observing`).
pub fn fleet_config(scene: &Scene) -> FleetConfig {
    let simulation = &scene.file.simulation;
    FleetConfig { dt_s: simulation.dt_s, integrator: simulation.integrator, threads: simulation.threads, ..FleetConfig::default() }
}

/// The scene's fleet in the engine with `config` (the scene's [`fleet_config`], perhaps
/// changed by its user), then [`spawn_groups`].
pub fn scene_fleet(config: FleetConfig, groups: &[GroupSetup]) -> Result<Fleet, FleetError> {
    let mut fleet = Fleet::new(config)?;
    spawn_groups(&mut fleet, groups);
    Ok(fleet)
}

/// The scene's fleet in the plain loop: the same aircraft, plans and order as
/// [`scene_fleet`].
pub fn scene_plain_fleet(scene: &Scene, groups: &[GroupSetup]) -> PlainFleet {
    let config = fleet_config(scene);
    let mut fleet = PlainFleet::empty(config.dt_s, config.integrator, config.threads, config.chunk_size);
    spawn_groups(&mut fleet, groups);
    fleet
}
