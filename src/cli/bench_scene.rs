//! `skyfleet bench --scene SCENE`: the engine's throughput on a scene's own fleet, with its
//! control plans and autopilots (e.g. `scenes/studies/climb_10km_fleet.toml`, the nominal
//! flight of the climb study, against which the study's own throughput is compared).

use std::path::Path;

use super::CliError;
use super::bench::{BenchArgs, print_timing, resident_bytes, time_steps};
use crate::maths::lanes::InstructionSet;
use crate::scene;

/// Flies the scene's fleet for a warm-up and then `--steps` timed steps on `--threads`.
pub fn run(args: &BenchArgs, path: &Path) -> Result<(), CliError> {
    let input = |e: &dyn std::fmt::Display| CliError::input(e.to_string());
    let mut scene = scene::load(path).map_err(|e| input(&e))?;
    scene.file.simulation.threads = args.threads;
    let groups = scene.groups().map_err(|e| input(&e))?;
    let before = resident_bytes();
    let mut fleet = super::run::build_fleet(&scene, &groups, None)?;
    let aircraft = fleet.len();
    let timing = time_steps(args, aircraft, before, || fleet.step());
    let rate = timing.aircraft_steps_per_s;
    let simulation = &scene.file.simulation;
    let integrator = format!("{:?}", simulation.integrator).to_lowercase();
    let kernel = InstructionSet::detected().name();
    if args.json {
        let value = serde_json::json!({
            "scene": path.display().to_string(),
            "aircraft": aircraft,
            "steps": args.steps,
            "threads": args.threads,
            "integrator": integrator,
            "dt_s": simulation.dt_s,
            "instruction_set": kernel,
            "aircraft_steps_per_s": rate,
            "ns_per_aircraft_step": 1e9 / rate,
            "bytes_per_aircraft": timing.bytes_per_aircraft,
        });
        println!("{value}");
        return Ok(());
    }
    println!(
        "{}: {aircraft} aircraft × {} steps, {} thread(s), {integrator}, dt {} s, {kernel} kernel",
        path.display(),
        args.steps,
        args.threads,
        simulation.dt_s
    );
    print_timing("ECS engine", &timing);
    Ok(())
}
