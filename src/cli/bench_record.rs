//! The logging-cost part of `skyfleet bench --record FILE`: the same fleet and steps as the
//! unrecorded ECS run, recorded at fleet 10 Hz (poses at the default 2 Hz) and watch list
//! (first 16) 50 Hz; the timed span includes finishing the file.

use std::path::Path;
use std::time::Instant;

use super::CliError;
use super::bench_timing::median;
use crate::integrator::Integrator;
use crate::model::{Controls, FlightModel, State};
use crate::record::{self, RecordingConfig, RecordingPlan, RecordingSummary};
use crate::systems::{Fleet, FleetConfig};

/// Fleet-wide and watch-list rates of the logging benchmark, Hz.
pub const BENCH_FLEET_RATE_HZ: f64 = 10.0;
pub const BENCH_WATCH_RATE_HZ: f64 = 50.0;

/// Unrecorded and recorded runs, alternated `REPEATS` times (the machine's load drifts).
pub const REPEATS: usize = 5;

/// The logging benchmark's result: median wall times of both variants.
pub struct RecordedTiming {
    pub unrecorded_s: f64,
    pub recorded_s: f64,
    /// CPU time of the recording's writer thread (encoding, compression, writes).
    pub writer_cpu_s: f64,
    /// CPU time of the whole process (simulation plus writer thread).
    pub unrecorded_process_cpu_s: f64,
    pub recorded_process_cpu_s: f64,
    pub summary: RecordingSummary,
    /// The rate `/fleet/poses` was recorded at, Hz.
    pub pose_rate_hz: f64,
}

/// Wall and process CPU seconds of one timed run (the simulation runs on the fleet's
/// workers, so the calling thread's own CPU says nothing).
#[derive(Clone, Copy)]
struct Cost {
    wall_s: f64,
    process_cpu_s: f64,
}

/// User plus system CPU time of the process, s (Linux `/proc/self/stat`, 100 Hz ticks).
fn process_cpu_s() -> f64 {
    let text = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let after_name = text.rsplit_once(')').map_or("", |(_, rest)| rest);
    let fields: Vec<&str> = after_name.split_whitespace().collect();
    let ticks = |i: usize| fields.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    (ticks(11) + ticks(12)) / 100.0
}

/// Starts measuring; `finish` gives the cost since.
struct Meter {
    start: Instant,
    process_cpu_s: f64,
}

impl Meter {
    fn start() -> Self {
        Meter { start: Instant::now(), process_cpu_s: process_cpu_s() }
    }

    fn finish(&self) -> Cost {
        Cost { wall_s: self.start.elapsed().as_secs_f64(), process_cpu_s: process_cpu_s() - self.process_cpu_s }
    }
}

/// What every timed run flies.
pub struct BenchRun<'a> {
    pub dt_s: f64,
    pub integrator: Integrator,
    pub threads: usize,
    pub steps: u64,
    pub model: FlightModel,
    pub fleet: &'a [(State, Controls)],
}

/// Alternates unrecorded and recorded runs of `steps` steps (after a warm-up of 5 %), the
/// recorded span including `finish`; returns the medians. Each repeat first deletes the
/// file the repeat before it wrote, untimed: replacing it would otherwise put freeing that
/// file's blocks (about 9 ms for 30 MB here) into the next recording's finish.
pub fn time_recorded(run: &BenchRun<'_>, path: &Path) -> Result<RecordedTiming, CliError> {
    let (mut unrecorded, mut recorded, mut writer_cpu_s, mut summary) = (Vec::new(), Vec::new(), Vec::new(), None::<RecordingSummary>);
    for _ in 0..REPEATS {
        if let Some(written) = &summary {
            remove_recording(written)?;
        }
        unrecorded.push(time_one(run, None)?.0);
        let (cost, finished) = time_one(run, Some(path))?;
        recorded.push(cost);
        writer_cpu_s.extend(finished.as_ref().map(|summary| summary.totals.cpu_s));
        summary = finished;
    }
    let summary = summary.ok_or_else(|| CliError::input("no recorded run"))?;
    let pick = |costs: &[Cost], part: fn(&Cost) -> f64| median(&mut costs.iter().map(part).collect::<Vec<_>>());
    Ok(RecordedTiming {
        unrecorded_s: pick(&unrecorded, |c| c.wall_s),
        recorded_s: pick(&recorded, |c| c.wall_s),
        writer_cpu_s: median(&mut writer_cpu_s),
        unrecorded_process_cpu_s: pick(&unrecorded, |c| c.process_cpu_s),
        recorded_process_cpu_s: pick(&recorded, |c| c.process_cpu_s),
        summary,
        pose_rate_hz: bench_plan(run.dt_s)?.pose_rate_hz(run.dt_s),
    })
}

/// Deletes a recording this benchmark wrote, with the viewer files beside it.
fn remove_recording(summary: &RecordingSummary) -> Result<(), CliError> {
    for file in [&summary.path, &summary.layout, &summary.blueprint] {
        std::fs::remove_file(file).map_err(|e| CliError::io(format!("cannot remove {}: {e}", file.display())))?;
    }
    Ok(())
}

/// One timed run, recorded to `path` if given.
fn time_one(run: &BenchRun<'_>, path: Option<&Path>) -> Result<(Cost, Option<RecordingSummary>), CliError> {
    let input = |e: &dyn std::fmt::Display| CliError::input(e.to_string());
    let plan = bench_plan(run.dt_s)?;
    let unobserved = FleetConfig { dt_s: run.dt_s, integrator: run.integrator, threads: run.threads, ..FleetConfig::default() };
    let config = if path.is_some() { plan.observing(unobserved) } else { unobserved };
    let mut engine = Fleet::new(config).map_err(|e| input(&e))?;
    let model_ref = engine.add_model(run.model);
    engine.spawn(run.fleet.iter().map(|(state, controls)| (model_ref, *state, *controls)));
    let warmup = (run.steps / 20).max(2);
    let Some(path) = path else {
        engine.run(warmup);
        let meter = Meter::start();
        engine.run(run.steps);
        return Ok((meter.finish(), None));
    };
    let mut recording = RecordingConfig::new(path);
    recording.fleet_rate_hz = BENCH_FLEET_RATE_HZ;
    recording.watch_rate_hz = BENCH_WATCH_RATE_HZ;
    recording.watch_list = record::default_watch_list(run.fleet.len());
    recording.metadata.insert("scene".into(), "bench (dispersed cruise)".into());
    recording.metadata.insert("threads".into(), run.threads.to_string());
    let handle = record::install(&mut engine, &recording).map_err(|e| input(&e))?;
    engine.run(warmup);
    let meter = Meter::start();
    engine.run(run.steps);
    let summary = handle.finish().map_err(|e| input(&e))?;
    Ok((meter.finish(), Some(summary)))
}

/// The benchmark's recording plan (poses at their default rate).
fn bench_plan(dt_s: f64) -> Result<RecordingPlan, CliError> {
    RecordingPlan::new(dt_s, BENCH_FLEET_RATE_HZ, BENCH_WATCH_RATE_HZ, 1.0).map_err(|e| CliError::input(e.to_string()))
}

/// Prints the recorded runs beside the unrecorded ones.
pub fn report(recorded: &RecordedTiming, aircraft: usize, steps: u64, json: bool) {
    let (unrecorded_s, recorded_s) = (recorded.unrecorded_s, recorded.recorded_s);
    let overhead_percent = 100.0 * (recorded_s / unrecorded_s - 1.0);
    let process_cpu_percent = 100.0 * (recorded.recorded_process_cpu_s / recorded.unrecorded_process_cpu_s - 1.0);
    let aircraft_steps = aircraft as f64 * steps as f64;
    let summary = &recorded.summary;
    if json {
        let value = serde_json::json!({
            "recording": summary.path.display().to_string(),
            "unrecorded_s": unrecorded_s,
            "recorded_s": recorded_s,
            "repeats": REPEATS,
            "writer_thread_cpu_s": recorded.writer_cpu_s,
            "process_cpu_s": [recorded.unrecorded_process_cpu_s, recorded.recorded_process_cpu_s],
            "process_cpu_overhead_percent": process_cpu_percent,
            "overhead_percent": overhead_percent,
            "pose_rate_hz": recorded.pose_rate_hz,
            "bytes": summary.bytes,
            "messages": summary.totals.messages,
            "aircraft_samples": summary.totals.aircraft_samples,
            "bytes_per_aircraft_sample": summary.bytes_per_aircraft_sample(),
        });
        println!("{value}");
        return;
    }
    println!(
        "recorded   : {:>7.2} M aircraft-steps/s  fleet {BENCH_FLEET_RATE_HZ} Hz (poses {} Hz), watch {BENCH_WATCH_RATE_HZ} Hz → {}",
        aircraft_steps / recorded_s / 1e6,
        recorded.pose_rate_hz,
        summary.path.display()
    );
    println!(
        "logging    : {unrecorded_s:.3} s without, {recorded_s:.3} s with recording (medians of {REPEATS} alternated runs): overhead {overhead_percent:+.1} %"
    );
    println!(
        "CPU        : process {:.2} → {:.2} s ({process_cpu_percent:+.1} %), of which the writer thread {:.3} s",
        recorded.unrecorded_process_cpu_s, recorded.recorded_process_cpu_s, recorded.writer_cpu_s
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
