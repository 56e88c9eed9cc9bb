//! `skyfleet bench`: throughput of the ECS engine against the plain loop, in the same run.

use std::path::{Path, PathBuf};
use std::time::Instant;

use super::CliError;
use crate::integrator::Integrator;
use crate::maths::lanes::InstructionSet;
use crate::model::airspeed::SpeedSpec;
use crate::model::{AircraftDefinition, Controls, FlightModel, State};
use crate::plain_loop::{PlainFleet, dispersed_cruise};
use crate::systems::{Fleet, FleetConfig};
use crate::trim::closed_form_level_trim;

#[derive(clap::Args, Debug)]
pub struct BenchArgs {
    /// Number of aircraft.
    #[arg(long, default_value_t = 100_000)]
    aircraft: usize,
    /// Steps to time (after a warm-up of 5 % of them, at least 2).
    #[arg(long, default_value_t = 200)]
    pub(super) steps: u64,
    /// Worker threads (exactly this many).
    #[arg(long, default_value_t = 2)]
    pub(super) threads: usize,
    #[arg(long, value_enum, default_value_t = Integrator::Rk4)]
    integrator: Integrator,
    /// Fixed step, s.
    #[arg(long, default_value_t = 0.01)]
    dt: f64,
    /// Aircraft definition to fly (the §6 transport by default).
    #[arg(long, default_value = "scenes/aircraft/transport.toml")]
    aircraft_file: PathBuf,
    /// Skip the plain-loop baseline.
    #[arg(long)]
    pub(super) no_baseline: bool,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub(super) json: bool,
    /// Also time the same run recorded to this MCAP file (fleet 10 Hz, first 16 aircraft at
    /// 50 Hz) and report the logging overhead and bytes per aircraft-sample.
    #[arg(long)]
    record: Option<PathBuf>,
    /// Time the engine on this scene's fleet instead: its aircraft, initial conditions,
    /// control plans and autopilots, dt and integrator; the plain loop flies the same.
    #[arg(long, conflicts_with_all = ["aircraft", "aircraft_file", "integrator", "dt", "record"])]
    pub(super) scene: Option<PathBuf>,
}

/// One timed run.
pub(super) struct Timing {
    pub(super) aircraft_steps_per_s: f64,
    pub(super) bytes_per_aircraft: f64,
}

/// Runs a warm-up, then times `args.steps` calls of `step` over `aircraft` aircraft; bytes
/// per aircraft are the resident-set growth since `before` (read before the fleet was built).
pub(super) fn time_steps(args: &BenchArgs, aircraft: usize, before: usize, mut step: impl FnMut()) -> Timing {
    (0..warmup_steps(args)).for_each(|_| step());
    let start = Instant::now();
    (0..args.steps).for_each(|_| step());
    let seconds = start.elapsed().as_secs_f64();
    let bytes = resident_bytes().saturating_sub(before) as f64;
    Timing { aircraft_steps_per_s: (aircraft as f64 * args.steps as f64) / seconds, bytes_per_aircraft: bytes / aircraft.max(1) as f64 }
}

/// One line of the text report.
pub(super) fn print_timing(label: &str, timing: &Timing) {
    println!(
        "{label:<11}: {:>7.2} M aircraft-steps/s  {:>7.1} ns/aircraft-step  {:>6.0} bytes/aircraft",
        timing.aircraft_steps_per_s / 1e6,
        1e9 / timing.aircraft_steps_per_s,
        timing.bytes_per_aircraft
    );
}

pub fn run(args: &BenchArgs) -> Result<(), CliError> {
    if args.aircraft == 0 || args.steps == 0 || args.threads == 0 {
        return Err(CliError::input("--aircraft, --steps and --threads must be at least 1"));
    }
    if let Some(scene) = &args.scene {
        return super::bench_scene::run(args, scene);
    }
    let definition = AircraftDefinition::from_file(&args.aircraft_file).map_err(|e| CliError::input(e.to_string()))?;
    let model = FlightModel::new(&definition).map_err(|e| CliError::input(e.to_string()))?;
    let trim = closed_form_level_trim(&model, 5000.0, SpeedSpec::Mach(0.6))
        .map_err(|e| CliError::input(format!("cannot trim {} at 5000 m, M 0.6: {e}", definition.name)))?;
    let fleet = dispersed_cruise(&trim.state, &trim.controls, args.aircraft);
    let ecs = time_ecs(args, model, &fleet)?;
    let plain = (!args.no_baseline).then(|| time_plain(args, model, &fleet));
    let flown = Flown { scene: None, aircraft: args.aircraft, integrator: args.integrator, dt_s: args.dt };
    report(args, &flown, &ecs, plain.as_ref());
    if let Some(path) = &args.record {
        let run = super::bench_record::BenchRun {
            dt_s: args.dt,
            integrator: args.integrator,
            threads: args.threads,
            steps: args.steps,
            model,
            fleet: &fleet,
        };
        let recorded = super::bench_record::time_recorded(&run, path)?;
        super::bench_record::report(&recorded, args.aircraft, args.steps, args.json);
    }
    Ok(())
}

fn warmup_steps(args: &BenchArgs) -> u64 {
    (args.steps / 20).max(2)
}

fn time_ecs(args: &BenchArgs, model: FlightModel, fleet: &[(State, Controls)]) -> Result<Timing, CliError> {
    let before = resident_bytes();
    let config = FleetConfig { dt_s: args.dt, integrator: args.integrator, threads: args.threads, ..FleetConfig::default() };
    let mut engine = Fleet::new(config).map_err(|e| CliError::input(e.to_string()))?;
    let model_ref = engine.add_model(model);
    engine.spawn(fleet.iter().map(|(state, controls)| (model_ref, *state, *controls)));
    Ok(time_steps(args, fleet.len(), before, || engine.step()))
}

fn time_plain(args: &BenchArgs, model: FlightModel, fleet: &[(State, Controls)]) -> Timing {
    let before = resident_bytes();
    let mut plain = PlainFleet::new(model, args.dt, args.integrator, args.threads, FleetConfig::default().chunk_size);
    for (state, controls) in fleet {
        plain.push(*state, *controls);
    }
    time_steps(args, fleet.len(), before, || plain.step())
}

/// What a timed run flew, for its report.
pub(super) struct Flown<'a> {
    /// The scene whose fleet it was (`bench --scene`), if any.
    pub(super) scene: Option<&'a Path>,
    pub(super) aircraft: usize,
    pub(super) integrator: Integrator,
    pub(super) dt_s: f64,
}

/// The engine's timing and the plain loop's (if timed), as text or one JSON object.
pub(super) fn report(args: &BenchArgs, flown: &Flown<'_>, ecs: &Timing, plain: Option<&Timing>) {
    let ratio = plain.map(|p| ecs.aircraft_steps_per_s / p.aircraft_steps_per_s);
    let integrator = format!("{:?}", flown.integrator).to_lowercase();
    let kernel = InstructionSet::detected().name();
    if args.json {
        let value = serde_json::json!({
            "scene": flown.scene.map(|path| path.display().to_string()),
            "aircraft": flown.aircraft,
            "steps": args.steps,
            "threads": args.threads,
            "integrator": integrator,
            "dt_s": flown.dt_s,
            "instruction_set": kernel,
            "aircraft_steps_per_s": ecs.aircraft_steps_per_s,
            "ns_per_aircraft_step": 1e9 / ecs.aircraft_steps_per_s,
            "bytes_per_aircraft": ecs.bytes_per_aircraft,
            "plain_aircraft_steps_per_s": plain.map(|p| p.aircraft_steps_per_s),
            "plain_bytes_per_aircraft": plain.map(|p| p.bytes_per_aircraft),
            "ecs_over_plain": ratio,
        });
        println!("{value}");
        return;
    }
    let scene = flown.scene.map(|path| format!("{}: ", path.display())).unwrap_or_default();
    println!(
        "{scene}{} aircraft × {} steps, {} thread(s), {integrator}, dt {} s, {kernel} kernel",
        flown.aircraft, args.steps, args.threads, flown.dt_s
    );
    print_timing("ECS engine", ecs);
    if let (Some(plain), Some(ratio)) = (plain, ratio) {
        print_timing("plain loop", plain);
        println!("ECS / plain: {ratio:.3}");
    }
}

/// Resident set size of this process, bytes (Linux /proc; 0 where unavailable).
pub(super) fn resident_bytes() -> usize {
    let statm = std::fs::read_to_string("/proc/self/statm").unwrap_or_default();
    let pages: usize = statm.split_whitespace().nth(1).and_then(|v| v.parse().ok()).unwrap_or(0);
    pages * 4096
}
