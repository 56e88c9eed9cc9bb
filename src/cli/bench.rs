//! `skyfleet bench`: throughput of the ECS engine against the plain loop, in the same run.

use std::path::PathBuf;

use super::CliError;
use super::bench_timing::{Flown, Timing, TimingOptions, alternate, report, resident_bytes, time_steps};
use crate::integrator::Integrator;
use crate::model::airspeed::SpeedSpec;
use crate::model::{Controls, FlightModel, State};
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
    steps: u64,
    /// Worker threads (exactly this many).
    #[arg(long, default_value_t = 2)]
    threads: usize,
    #[arg(long, value_enum, default_value_t = Integrator::Rk4)]
    integrator: Integrator,
    /// Fixed step, s.
    #[arg(long, default_value_t = 0.01)]
    dt: f64,
    /// Aircraft to fly: a TOML file or a built-in name (transport, bizjet).
    #[arg(long, default_value = "transport")]
    aircraft_file: PathBuf,
    /// Skip the plain-loop baseline.
    #[arg(long)]
    no_baseline: bool,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
    /// Also time the same run recorded to this MCAP file (fleet 10 Hz, poses 2 Hz, first 16
    /// aircraft at 50 Hz) and report the logging overhead and bytes per aircraft-sample.
    #[arg(long)]
    record: Option<PathBuf>,
    /// Time the engine on this scene's fleet instead: its aircraft, initial conditions,
    /// control plans and autopilots, dt and integrator; the plain loop flies the same.
    #[arg(long, conflicts_with_all = ["aircraft", "aircraft_file", "integrator", "dt", "record"])]
    scene: Option<PathBuf>,
}

impl BenchArgs {
    fn timing(&self) -> TimingOptions {
        TimingOptions { steps: self.steps, threads: self.threads, no_baseline: self.no_baseline, json: self.json }
    }
}

pub fn run(args: &BenchArgs) -> Result<(), CliError> {
    if args.aircraft == 0 || args.steps == 0 || args.threads == 0 {
        return Err(CliError::input("--aircraft, --steps and --threads must be at least 1"));
    }
    if let Some(scene) = &args.scene {
        return super::bench_scene::run(&args.timing(), scene);
    }
    super::memory::check_fleet_fits("--aircraft", args.aircraft as u64)?;
    let definition = super::load_aircraft(&args.aircraft_file)?;
    let model = FlightModel::new(&definition).map_err(|e| CliError::input(e.to_string()))?;
    let trim = closed_form_level_trim(&model, 5000.0, SpeedSpec::Mach(0.6))
        .map_err(|e| CliError::input(format!("cannot trim {} at 5000 m, M 0.6: {e}", definition.name)))?;
    let fleet = dispersed_cruise(&trim.state, &trim.controls, args.aircraft);
    let plain = (!args.no_baseline).then_some(|| time_plain(args, model, &fleet));
    let (ecs, plain) = alternate(|| time_ecs(args, model, &fleet), plain)?;
    let flown = Flown { scene: None, aircraft: args.aircraft, integrator: args.integrator, dt_s: args.dt };
    report(&args.timing(), &flown, &ecs, plain.as_ref());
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

fn time_ecs(args: &BenchArgs, model: FlightModel, fleet: &[(State, Controls)]) -> Result<Timing, CliError> {
    let before = resident_bytes();
    let config = FleetConfig { dt_s: args.dt, integrator: args.integrator, threads: args.threads, ..FleetConfig::default() };
    let mut engine = Fleet::new(config).map_err(|e| CliError::input(e.to_string()))?;
    let model_ref = engine.add_model(model);
    engine.spawn(fleet.iter().map(|(state, controls)| (model_ref, *state, *controls)));
    Ok(time_steps(&args.timing(), fleet.len(), before, |steps| engine.run(steps)))
}

fn time_plain(args: &BenchArgs, model: FlightModel, fleet: &[(State, Controls)]) -> Timing {
    let before = resident_bytes();
    let mut plain = PlainFleet::new(model, args.dt, args.integrator, args.threads, FleetConfig::default().chunk_size);
    for (state, controls) in fleet {
        plain.push(*state, *controls);
    }
    time_steps(&args.timing(), fleet.len(), before, |steps| plain.run(steps))
}
