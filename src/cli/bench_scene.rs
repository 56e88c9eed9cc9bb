//! `skyfleet bench --scene SCENE`: the engine's throughput on a scene's own fleet, with its
//! control plans and autopilots (e.g. `scenes/studies/climb_10km_fleet.toml`, the nominal
//! flight of the climb study, against which the study's own throughput is compared), and,
//! in the same run, the plain hand-written loop flying the same aircraft and plans.

use std::collections::BTreeMap;
use std::path::Path;

use super::CliError;
use super::bench::{BenchArgs, Flown, report, resident_bytes, time_steps};
use crate::plain_loop::PlainFleet;
use crate::scene::{self, GroupSetup, Scene};
use crate::systems::FleetConfig;

/// Flies the scene's fleet for a warm-up and then `--steps` timed steps on `--threads`, in
/// the engine and (unless `--no-baseline`) in the plain loop.
pub fn run(args: &BenchArgs, path: &Path) -> Result<(), CliError> {
    let input = |e: &dyn std::fmt::Display| CliError::input(e.to_string());
    let mut scene = scene::load(path).map_err(|e| input(&e))?;
    scene.file.simulation.threads = args.threads;
    let groups = scene.groups().map_err(|e| input(&e))?;
    let aircraft: usize = groups.iter().map(|group| group.states.len()).sum();
    let Some(first) = groups.first().filter(|_| aircraft > 0) else {
        return Err(CliError::input(format!("{}: the scene has no aircraft to time", path.display())));
    };
    let engine = {
        let before = resident_bytes();
        let mut fleet = super::run::build_fleet(&scene, &groups, None)?;
        time_steps(args, aircraft, before, || fleet.step())
    };
    let plain = (!args.no_baseline).then(|| {
        let before = resident_bytes();
        let mut fleet = plain_fleet(&scene, &groups, first, args.threads);
        time_steps(args, aircraft, before, || fleet.step())
    });
    let simulation = &scene.file.simulation;
    let flown = Flown { scene: Some(path), aircraft, integrator: simulation.integrator, dt_s: simulation.dt_s };
    report(args, &flown, &engine, plain.as_ref());
    Ok(())
}

/// The scene's fleet as the plain loop flies it: the same models, plans and aircraft, in
/// the same order, as `run::build_fleet` spawns them.
fn plain_fleet(scene: &Scene, groups: &[GroupSetup], first: &GroupSetup, threads: usize) -> PlainFleet {
    let simulation = &scene.file.simulation;
    let chunk = FleetConfig::default().chunk_size;
    let mut fleet = PlainFleet::new(first.model, simulation.dt_s, simulation.integrator, threads, chunk);
    let mut models = BTreeMap::from([(first.model_name.clone(), 0)]);
    for group in groups {
        let model = *models.entry(group.model_name.clone()).or_insert_with(|| fleet.add_model(group.model));
        let plan = group.plan_entry().map(|entry| fleet.add_plan(entry));
        for state in &group.states {
            fleet.push_flown(model, *state, group.plan.base, plan);
        }
    }
    fleet
}
