//! The logging-cost part of `skyfleet bench --record FILE`: the same fleet and steps as the
//! unrecorded ECS run, recorded at fleet 10 Hz and watch list (first 16) 50 Hz; the timed
//! span includes finishing the file.

use std::path::Path;
use std::time::Instant;

use super::CliError;
use crate::integrator::Integrator;
use crate::model::{Controls, FlightModel, State};
use crate::record::{self, RecordingConfig, RecordingPlan, RecordingSummary};
use crate::systems::{Fleet, FleetConfig};

/// Fleet-wide and watch-list rates of the logging benchmark, Hz.
pub const BENCH_FLEET_RATE_HZ: f64 = 10.0;
pub const BENCH_WATCH_RATE_HZ: f64 = 50.0;

/// One recorded, timed run.
pub struct RecordedTiming {
    pub aircraft_steps_per_s: f64,
    pub seconds: f64,
    pub summary: RecordingSummary,
}

/// Times `steps` recorded steps (after the same warm-up as the unrecorded run) plus `finish`.
pub fn time_recorded(
    dt_s: f64,
    integrator: Integrator,
    threads: usize,
    steps: u64,
    model: FlightModel,
    fleet: &[(State, Controls)],
    path: &Path,
) -> Result<RecordedTiming, CliError> {
    let input = |e: &dyn std::fmt::Display| CliError::input(e.to_string());
    let plan = RecordingPlan::new(dt_s, BENCH_FLEET_RATE_HZ, BENCH_WATCH_RATE_HZ, 1.0).map_err(|e| input(&e))?;
    let config = FleetConfig { dt_s, integrator, threads, observe_every: plan.observe_every(), ..FleetConfig::default() };
    let mut engine = Fleet::new(config).map_err(|e| input(&e))?;
    let model_ref = engine.add_model(model);
    engine.spawn(fleet.iter().map(|(state, controls)| (model_ref, *state, *controls)));
    let mut recording = RecordingConfig::new(path);
    recording.fleet_rate_hz = BENCH_FLEET_RATE_HZ;
    recording.watch_rate_hz = BENCH_WATCH_RATE_HZ;
    recording.watch_list = record::default_watch_list(fleet.len());
    recording.metadata.insert("scene".into(), "bench (dispersed cruise)".into());
    recording.metadata.insert("threads".into(), threads.to_string());
    let handle = record::install(&mut engine, &recording).map_err(|e| input(&e))?;
    engine.run((steps / 20).max(2));
    let start = Instant::now();
    engine.run(steps);
    let summary = handle.finish().map_err(|e| input(&e))?;
    let seconds = start.elapsed().as_secs_f64();
    Ok(RecordedTiming { aircraft_steps_per_s: fleet.len() as f64 * steps as f64 / seconds, seconds, summary })
}

/// Prints the recorded run beside the unrecorded one.
pub fn report(recorded: &RecordedTiming, aircraft: usize, steps: u64, json: bool, unrecorded_aircraft_steps_per_s: f64) {
    let unrecorded_s = aircraft as f64 * steps as f64 / unrecorded_aircraft_steps_per_s;
    let overhead_percent = 100.0 * (recorded.seconds / unrecorded_s - 1.0);
    let summary = &recorded.summary;
    if json {
        let value = serde_json::json!({
            "recording": summary.path.display().to_string(),
            "unrecorded_s": unrecorded_s,
            "recorded_s": recorded.seconds,
            "overhead_percent": overhead_percent,
            "bytes": summary.bytes,
            "messages": summary.totals.messages,
            "aircraft_samples": summary.totals.aircraft_samples,
            "bytes_per_aircraft_sample": summary.bytes_per_aircraft_sample(),
        });
        println!("{value}");
        return;
    }
    println!(
        "recorded   : {:>7.2} M aircraft-steps/s  fleet {BENCH_FLEET_RATE_HZ} Hz, watch {BENCH_WATCH_RATE_HZ} Hz → {}",
        recorded.aircraft_steps_per_s / 1e6,
        summary.path.display()
    );
    println!(
        "logging    : {:.3} s without, {:.3} s with recording: overhead {overhead_percent:+.1} %",
        unrecorded_s, recorded.seconds
    );
    println!(
        "file       : {} bytes, {} messages, {} aircraft-samples ({} fleet entries + {} watch), {:.1} bytes/aircraft-sample",
        summary.bytes,
        summary.totals.messages,
        summary.totals.aircraft_samples,
        summary.totals.aircraft_samples - summary.totals.watch_samples,
        summary.totals.watch_samples,
        summary.bytes_per_aircraft_sample()
    );
}
