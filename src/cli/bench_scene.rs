//! `skyfleet bench --scene SCENE`: the engine's throughput on a scene's own fleet, with its
//! control plans and autopilots (e.g. `scenes/studies/climb_10km_fleet.toml`, the nominal
//! flight of the climb study, against which the study's own throughput is compared), and,
//! in the same run, the plain hand-written loop flying the same aircraft and plans.

use std::path::Path;

use super::CliError;
use super::bench_timing::{Flown, TimingOptions, alternate, report, resident_bytes, time_steps};
use crate::scene;
use crate::systems::spawn;

/// Flies the scene's fleet for a warm-up and then `--steps` timed steps on `--threads`, in
/// the engine and (unless `--no-baseline`) in the plain loop, in alternated rounds.
pub fn run(args: &TimingOptions, path: &Path) -> Result<(), CliError> {
    let input = |e: &dyn std::fmt::Display| CliError::input(e.to_string());
    let mut scene = scene::load(path).map_err(|e| input(&e))?;
    scene.file.simulation.threads = args.threads;
    let groups = scene.groups().map_err(|e| input(&e))?;
    let aircraft: usize = groups.iter().map(|group| group.states.len()).sum();
    if aircraft == 0 {
        return Err(CliError::input(format!("{}: the scene has no aircraft to time", path.display())));
    };
    let engine = || {
        let before = resident_bytes();
        let mut fleet = spawn::scene_fleet(spawn::fleet_config(&scene), &groups).map_err(|e| input(&e))?;
        Ok(time_steps(args, aircraft, before, |steps| fleet.run(steps)))
    };
    let plain = (!args.no_baseline).then_some(|| {
        let before = resident_bytes();
        let mut fleet = spawn::scene_plain_fleet(&scene, &groups);
        time_steps(args, aircraft, before, |steps| fleet.run(steps))
    });
    let (engine, plain) = alternate(engine, plain)?;
    let simulation = &scene.file.simulation;
    let flown = Flown { scene: Some(path), aircraft, integrator: simulation.integrator, dt_s: simulation.dt_s };
    report(args, &flown, &engine, plain.as_ref());
    Ok(())
}
