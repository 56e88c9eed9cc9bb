//! `skyfleet record-demo` (hidden): flies a trimmed, dispersed cruise fleet and records it,
//! honouring SIGINT/SIGTERM. The recording's end-to-end test bed until scenes drive
//! `skyfleet run`, and the process the kill and interrupt tests signal.

use std::io::Write;
use std::path::PathBuf;

use super::CliError;
use crate::model::airspeed::SpeedSpec;
use crate::model::{Controls, FlightModel, State};
use crate::plain_loop::dispersed_cruise;
use crate::record::interrupt::InterruptFlag;
use crate::record::{self, Attachment, RecordingConfig, RecordingPlan, epoch};
use crate::systems::{Fleet, FleetConfig};
use crate::trim::closed_form_level_trim;

#[derive(clap::Args, Debug)]
pub struct RecordDemoArgs {
    /// Number of aircraft.
    #[arg(long, default_value_t = 100)]
    aircraft: usize,
    /// Simulated duration, s.
    #[arg(long, default_value_t = 10.0)]
    seconds: f64,
    /// Output recording.
    #[arg(long)]
    out: PathBuf,
    /// Fixed step, s.
    #[arg(long, default_value_t = 0.01)]
    dt: f64,
    #[arg(long, default_value_t = 1)]
    threads: usize,
    /// Fleet snapshot (`/fleet/state`), Hz.
    #[arg(long, default_value_t = 10.0)]
    fleet_rate: f64,
    /// Fleet-wide 3D topic (`/fleet/poses`), Hz: the fleet rate divided by a whole number,
    /// or 0 (default: 2 Hz, or the nearest slower such rate).
    #[arg(long)]
    pose_rate: Option<f64>,
    /// Watch-list topics, Hz.
    #[arg(long, default_value_t = 50.0)]
    watch_rate: f64,
    /// Watch the first this many aircraft.
    #[arg(long, default_value_t = 16)]
    watch: u32,
    /// The last this many aircraft start low and descending (they make ground-contact events).
    #[arg(long, default_value_t = 0)]
    descending: usize,
    /// UTC time of t = 0.
    #[arg(long, default_value = "2025-01-01T00:00:00Z")]
    start: String,
    #[arg(long, default_value_t = 46.0, allow_hyphen_values = true)]
    origin_lat: f64,
    #[arg(long, default_value_t = 7.0, allow_hyphen_values = true)]
    origin_lon: f64,
    #[arg(long, default_value = "transport")]
    aircraft_file: PathBuf,
    /// Wall-clock pause after each simulated second, ms (lets tests signal a run mid-flight).
    #[arg(long, default_value_t = 0)]
    pace_ms: u64,
}

pub fn run(args: &RecordDemoArgs) -> Result<(), CliError> {
    let interrupt = InterruptFlag::install().map_err(|e| CliError::input(format!("cannot install signal handlers: {e}")))?;
    let input = |e: &dyn std::fmt::Display| CliError::input(e.to_string());
    let plan = RecordingPlan::new(args.dt, args.fleet_rate, args.watch_rate, 1.0).map_err(|e| input(&e))?;
    let (model, fleet) = demo_fleet(args)?;
    let config = plan.observing(FleetConfig { dt_s: args.dt, threads: args.threads, ..FleetConfig::default() });
    let mut engine = Fleet::new(config).map_err(|e| input(&e))?;
    let model_ref = engine.add_model(model);
    engine.spawn(fleet.iter().map(|(state, controls)| (model_ref, *state, *controls)));
    let recording = recording_config(args)?;
    let handle = record::install(&mut engine, &recording).map_err(|e| input(&e))?;
    println!("recording {} aircraft to {}", args.aircraft, handle.part_path().display());
    let _ = std::io::stdout().flush();
    let steps = (args.seconds / args.dt).round().max(0.0) as u64;
    let steps_per_second = (1.0 / args.dt).round().max(1.0) as u64;
    let mut flown = 0;
    while flown < steps && !interrupt.is_set() {
        engine.step();
        flown += 1;
        if args.pace_ms > 0 && flown.is_multiple_of(steps_per_second) {
            std::thread::sleep(std::time::Duration::from_millis(args.pace_ms));
        }
    }
    let summary = handle.finish().map_err(|e| input(&e))?;
    let how = if flown < steps { "interrupted" } else { "done" };
    println!(
        "{how} at t = {:.2} s: {} ({} bytes, {} messages, {:.1} bytes/aircraft-sample)",
        engine.time_s(),
        summary.path.display(),
        summary.bytes,
        summary.totals.messages,
        summary.bytes_per_aircraft_sample()
    );
    Ok(())
}

/// The aircraft model and the dispersed cruise fleet at the §6 trim (5000 m, M 0.6).
fn demo_fleet(args: &RecordDemoArgs) -> Result<(FlightModel, Vec<(State, Controls)>), CliError> {
    let definition = super::load_aircraft(&args.aircraft_file)?;
    let model = FlightModel::new(&definition).map_err(|e| CliError::input(e.to_string()))?;
    let trim = closed_form_level_trim(&model, 5000.0, SpeedSpec::Mach(0.6)).map_err(|e| CliError::input(e.to_string()))?;
    let mut fleet = dispersed_cruise(&trim.state, &trim.controls, args.aircraft);
    let first_descending = fleet.len().saturating_sub(args.descending);
    for (state, _) in &mut fleet[first_descending..] {
        state.altitude_m = 150.0;
        state.flight_path_rad = -0.3;
    }
    Ok((model, fleet))
}

fn recording_config(args: &RecordDemoArgs) -> Result<RecordingConfig, CliError> {
    let mut config = RecordingConfig::new(&args.out);
    config.start_epoch_ns = epoch::parse_utc_ns(&args.start).map_err(CliError::input)?;
    config.fleet_rate_hz = args.fleet_rate;
    config.watch_rate_hz = args.watch_rate;
    config.pose_rate_hz = args.pose_rate;
    config.watch_list = (0..args.watch.min(args.aircraft as u32)).collect();
    config.origin_latitude_deg = args.origin_lat;
    config.origin_longitude_deg = args.origin_lon;
    config.metadata.insert("scene".into(), "record-demo (dispersed cruise, §6 trim)".into());
    config.metadata.insert("seed".into(), "0".into());
    config.metadata.insert("threads".into(), args.threads.to_string());
    let scene = format!(
        "# record-demo\naircraft = {}\nseconds = {}\ndt_s = {}\ndescending = {}\n",
        args.aircraft, args.seconds, args.dt, args.descending
    );
    config.attachments.push(Attachment { name: "scene.toml".into(), media_type: "application/toml".into(), data: scene.into_bytes() });
    Ok(config)
}
