//! `skyfleet bench --scene SCENE`: the engine's throughput on a scene's own fleet, with its
//! control plans and autopilots (e.g. `scenes/studies/climb_10km_fleet.toml`, the nominal
//! flight of the climb study, against which the study's own throughput is compared).

use std::path::Path;
use std::time::Instant;

use super::CliError;
use super::bench::{BenchArgs, resident_bytes, warmup_steps};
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
    fleet.run(warmup_steps(args));
    let start = Instant::now();
    fleet.run(args.steps);
    let seconds = start.elapsed().as_secs_f64();
    let aircraft = fleet.len();
    let rate = aircraft as f64 * args.steps as f64 / seconds;
    let bytes = resident_bytes().saturating_sub(before) as f64 / aircraft.max(1) as f64;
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
            "bytes_per_aircraft": bytes,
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
    println!("ECS engine : {:>7.2} M aircraft-steps/s  {:>7.1} ns/aircraft-step  {bytes:>6.0} bytes/aircraft", rate / 1e6, 1e9 / rate);
    Ok(())
}
