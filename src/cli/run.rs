//! `skyfleet run SCENE` and `skyfleet check SCENE...`: validate, spawn, fly, record, report.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

use super::CliError;
use crate::analysis::expectations::{self, Measured, StateSamples};
use crate::outputs::{self, Force};
use crate::montecarlo::Study;
use crate::record::{self, RecordingConfig, RecordingHandle, interrupt::InterruptFlag, scene_recording};
use crate::scene::{self, GroupSetup, Scene};
use crate::systems::{EventKind, Fleet};

/// Exit code of a run ended by SIGINT/SIGTERM (its recording is still complete).
pub const EXIT_INTERRUPTED: i32 = 130;
/// Exit code of `run --fail-on-expect` when a measured quantity missed its expected value.
pub const EXIT_EXPECTATION_MISSED: i32 = 4;

#[derive(clap::Args, Debug)]
pub struct RunArgs {
    /// The scene file (TOML).
    scene: PathBuf,
    /// Record to this MCAP file (overrides `[output] mcap`).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Do not record, even if the scene names a file.
    #[arg(long, conflicts_with = "out")]
    no_record: bool,
    /// Worker threads (overrides `[simulation] threads`).
    #[arg(long)]
    threads: Option<usize>,
    /// Simulated seconds (overrides `[simulation] duration_s`; a whole number of steps).
    #[arg(long, allow_negative_numbers = true)]
    duration: Option<f64>,
    /// Write a JSON report (summary, events, every aircraft's final state) to this file.
    #[arg(long)]
    report: Option<PathBuf>,
    /// Write the time history of the watch list (every step at the watch rate) as CSV.
    #[arg(long)]
    trace: Option<PathBuf>,
    /// No progress output.
    #[arg(long)]
    quiet: bool,
    /// Replace an unrecovered `NAME.mcap.part` left by an interrupted run.
    #[arg(long)]
    force: bool,
    /// Exit with code 4 when a measured `[[expect]]` quantity misses its expected value.
    #[arg(long)]
    fail_on_expect: bool,
}

#[derive(clap::Args, Debug)]
pub struct CheckArgs {
    /// Scene files to validate.
    #[arg(required = true)]
    scenes: Vec<PathBuf>,
}

/// `skyfleet check`: validates (and trims) every scene without flying; a scene with a
/// `[monte_carlo]` section is also validated as a study (dispersion paths, distributions,
/// outcomes), as `skyfleet montecarlo` would before flying.
/// Every file is checked: each bad one gets its error line (on stderr), and the command
/// fails (exit 2) when any is bad.
pub fn check(args: &CheckArgs) -> Result<(), CliError> {
    let mut bad = 0;
    for path in &args.scenes {
        match check_scene(path) {
            Ok(line) => println!("{line}"),
            Err(error) if bad == 0 && args.scenes.len() == 1 => return Err(error),
            Err(error) => {
                eprintln!("error: {}", error.message);
                bad += 1;
            }
        }
    }
    match bad {
        0 => Ok(()),
        _ => Err(CliError::input(format!("{bad} of {} files are bad", args.scenes.len()))),
    }
}

/// Validates one scene (and its study) as `skyfleet check` does; the "PATH: ok (…)" line.
/// Public so tests call the same validation in-process (tests/suite/mutated_inputs.rs).
pub fn check_scene(path: &Path) -> Result<String, CliError> {
    {
        let scene = scene::load(path).map_err(|e| CliError::input(e.to_string()))?;
        let groups = scene.groups().map_err(|e| CliError::input(e.to_string()))?;
        let summary = format!("{} groups, {} aircraft, {} steps of {} s", groups.len(), scene.aircraft_count(), scene.steps(), scene.file.simulation.dt_s);
        let study = if scene.file.monte_carlo.is_some() {
            let study = Study::from_scene(scene).map_err(|e| CliError::input(e.to_string()))?;
            format!("; study: {} samples, {} dispersions", study.section.samples, study.section.dispersion.len())
        } else {
            String::new()
        };
        Ok(format!("{}: ok ({summary}{study})", path.display()))
    }
}

/// `skyfleet run`.
pub fn run(args: &RunArgs) -> Result<(), CliError> {
    let mut scene = scene::load(&args.scene).map_err(|e| CliError::input(e.to_string()))?;
    apply_overrides(&mut scene, args)?;
    super::memory::check_fleet_fits(&scene.path.display().to_string(), scene.aircraft_count() as u64)?;
    let groups = scene.groups().map_err(|e| CliError::input(e.to_string()))?;
    check_outputs(&scene, args)?;
    let recording = recording_config(&scene, args)?;
    let mut fleet = build_fleet(&scene, &groups, recording.as_ref())?;
    let recorder = match &recording {
        Some(config) => Some(record::install(&mut fleet, config).map_err(|e| CliError::input(format!("recording: {e}")))?),
        None => None,
    };
    let interrupt = InterruptFlag::install().map_err(|e| CliError::input(format!("cannot install the signal handler: {e}")))?;
    let mut trace = args.trace.as_ref().map(|_| Trace::new(&scene));
    let mut samples = StateSamples::new(&scene.file.expect);
    let flown = fly(&mut fleet, scene.steps(), &interrupt, args.quiet, &mut |fleet, step| {
        samples.sample(fleet);
        if let Some(trace) = trace.as_mut() {
            trace.sample(fleet, step);
        }
    });
    if let (Some(trace), Some(path)) = (&trace, &args.trace) {
        trace.write(path)?;
    }
    let recorded = finish_recording(recorder)?;
    let measured = expectations::evaluate(&scene.file.expect, &samples, fleet.events(), flown.simulated_s);
    let summary = Summary::new(&scene, &mut fleet, &flown, recorded, measured);
    summary.print();
    if let Some(path) = &args.report {
        summary.write_report(path, &mut fleet)?;
    }
    if flown.interrupted {
        return Err(CliError { message: format!("interrupted at t = {:.3} s; the recording is complete", flown.simulated_s), exit_code: EXIT_INTERRUPTED });
    }
    summary.verdict(args.fail_on_expect)
}

fn apply_overrides(scene: &mut Scene, args: &RunArgs) -> Result<(), CliError> {
    let simulation = &mut scene.file.simulation;
    if let Some(threads) = args.threads {
        simulation.threads = crate::analysis::check_threads("--threads", threads).map_err(CliError::input)?;
    }
    if let Some(duration) = args.duration {
        let steps = duration / simulation.dt_s;
        let whole = (steps - steps.round()).abs() <= 1e-6 * steps.max(1.0);
        if !(duration > 0.0 && duration <= scene::MAX_DURATION_S && steps.round() >= 1.0 && whole) {
            return Err(CliError::input(format!(
                "--duration {duration} s is not a whole number (≥ 1) of steps of dt_s = {} s within (0, {:e}] s",
                simulation.dt_s,
                scene::MAX_DURATION_S
            )));
        }
        simulation.duration_s = duration;
    }
    Ok(())
}

/// Refuses, before flying, outputs that would replace an input, each other, a folder or an
/// unrecovered recording.
fn check_outputs(scene: &Scene, args: &RunArgs) -> Result<(), CliError> {
    let mut outputs = Vec::new();
    let recording = recording_path(scene, args);
    if let Some(path) = &recording {
        let flag = if args.out.is_some() { "--out" } else { "[output] mcap" };
        outputs.push(outputs::Output { flag, path, recording: true });
    }
    for (flag, path) in [("--trace", &args.trace), ("--report", &args.report)] {
        if let Some(path) = path {
            outputs.push(outputs::Output { flag, path, recording: false });
        }
    }
    outputs::check(&outputs::scene_inputs(scene), &outputs, Force { given: args.force, option: Some("--force") }).map_err(CliError::input)
}

/// Where the run records: `--out`, else the scene's `[output] mcap`; none with `--no-record`.
fn recording_path(scene: &Scene, args: &RunArgs) -> Option<PathBuf> {
    match (&args.out, &scene.file.output.mcap, args.no_record) {
        (_, _, true) => None,
        (Some(path), _, _) => Some(path.clone()),
        (None, Some(path), _) => Some(PathBuf::from(path)),
        (None, None, _) => None,
    }
}

/// The recording the scene and the options ask for, if any.
fn recording_config(scene: &Scene, args: &RunArgs) -> Result<Option<RecordingConfig>, CliError> {
    let Some(path) = recording_path(scene, args) else { return Ok(None) };
    scene_recording::scene_recording(scene, path).map(Some).map_err(CliError::input)
}

/// The fleet of the scene, observing as often as the recording needs.
pub fn build_fleet(scene: &Scene, groups: &[GroupSetup], recording: Option<&RecordingConfig>) -> Result<Fleet, CliError> {
    scene_recording::scene_fleet(scene, groups, recording).map_err(CliError::input)
}

/// What flying did.
struct Flown {
    steps: u64,
    simulated_s: f64,
    wall_s: f64,
    interrupted: bool,
}

/// Steps the fleet, with a progress bar on a terminal and plain lines otherwise; `observe`
/// sees the fleet before every step and after the last, with the number of steps done.
fn fly(fleet: &mut Fleet, steps: u64, interrupt: &InterruptFlag, quiet: bool, observe: &mut dyn FnMut(&mut Fleet, u64)) -> Flown {
    let progress = Progress::new(steps, quiet, "");
    let start = Instant::now();
    let mut done = 0;
    while done < steps && !interrupt.is_set() {
        observe(fleet, done);
        fleet.step();
        done += 1;
        progress.update(done, fleet.time_s());
    }
    observe(fleet, done);
    progress.finish();
    Flown { steps: done, simulated_s: fleet.time_s(), wall_s: start.elapsed().as_secs_f64(), interrupted: done < steps }
}

/// Progress: indicatif on a terminal, a line every 10 % with an ETA otherwise (a log file, a
/// batch job), nothing when quiet.
pub(super) struct Progress {
    bar: Option<indicatif::ProgressBar>,
    steps: u64,
    plain: bool,
    /// Said before the simulated time (e.g. how many samples each step flies).
    note: String,
    started: Instant,
}

impl Progress {
    pub(super) fn new(steps: u64, quiet: bool, note: &str) -> Self {
        let terminal = std::io::stderr().is_terminal();
        let bar = (terminal && !quiet).then(|| {
            let bar = indicatif::ProgressBar::new(steps);
            let style = indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} steps  {msg}  ETA {eta}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar());
            bar.set_style(style);
            bar
        });
        Progress { bar, steps, plain: !terminal && !quiet, note: note.to_string(), started: Instant::now() }
    }

    pub(super) fn update(&self, done: u64, time_s: f64) {
        let steps = self.steps.max(1);
        if let Some(bar) = &self.bar {
            if done % 64 == 0 || done == self.steps {
                bar.set_position(done);
                bar.set_message(format!("{}t = {time_s:.1} s", self.note));
            }
        } else if self.plain && done > 0 && (done * 10 / steps) != ((done - 1) * 10 / steps) {
            let remaining_s = self.started.elapsed().as_secs_f64() / done as f64 * (self.steps.saturating_sub(done)) as f64;
            eprintln!("progress: {:>3}% ({done}/{} steps, {}t = {time_s:.2} s, ETA {remaining_s:.0} s)", done * 100 / steps, self.steps, self.note);
        }
    }

    pub(super) fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

fn finish_recording(recorder: Option<RecordingHandle>) -> Result<Option<record::RecordingSummary>, CliError> {
    recorder
        .map(|handle| handle.finish().map_err(|e| CliError { message: format!("recording: {e}"), exit_code: 1 }))
        .transpose()
}

/// The end-of-run summary.
struct Summary {
    scene: String,
    aircraft: usize,
    flown_steps: u64,
    simulated_s: f64,
    wall_s: f64,
    interrupted: bool,
    counts: crate::systems::EventCounts,
    /// The first [`EVENT_TIMES_SHOWN`] events of each kind: (aircraft, time).
    event_times: Vec<(EventKind, Vec<(u32, f64)>)>,
    recording: Option<record::RecordingSummary>,
    measured: Vec<Measured>,
}

/// Events of one kind whose aircraft and time the summary names.
const EVENT_TIMES_SHOWN: usize = 5;

/// The first `shown` events of each kind in the log: (aircraft, time).
fn first_event_times(events: &[crate::systems::FleetEvent], shown: usize) -> Vec<(EventKind, Vec<(u32, f64)>)> {
    let of = |kind| events.iter().filter(|e| e.kind == kind).take(shown).map(|e| (e.aircraft.0, e.time_s)).collect();
    EventKind::ALL.iter().map(|&kind| (kind, of(kind))).collect()
}

impl Summary {
    fn new(scene: &Scene, fleet: &mut Fleet, flown: &Flown, recording: Option<record::RecordingSummary>, measured: Vec<Measured>) -> Self {
        Summary {
            scene: scene.path.display().to_string(),
            aircraft: fleet.len(),
            flown_steps: flown.steps,
            simulated_s: flown.simulated_s,
            wall_s: flown.wall_s,
            interrupted: flown.interrupted,
            counts: fleet.event_counts(EVENT_TIMES_SHOWN),
            event_times: first_event_times(fleet.events(), EVENT_TIMES_SHOWN),
            recording,
            measured,
        }
    }

    fn aircraft_steps_per_s(&self) -> f64 {
        self.aircraft as f64 * self.flown_steps as f64 / self.wall_s.max(1e-9)
    }

    fn print(&self) {
        println!(
            "{}: {} aircraft, {:.2} s simulated in {:.2} s wall ({:.2} M aircraft-steps/s){}",
            self.scene,
            self.aircraft,
            self.simulated_s,
            self.wall_s,
            self.aircraft_steps_per_s() / 1e6,
            if self.interrupted { ", interrupted" } else { "" }
        );
        for ((kind, count, _), (_, first)) in self.counts.counts.iter().zip(&self.event_times) {
            if *count > 0 {
                let times: Vec<String> = first.iter().map(|(id, time_s)| format!("aircraft {id} at {time_s:.2} s")).collect();
                let more = if *count > first.len() { ", …" } else { "" };
                println!("  {:<20} {count:>8}  ({}{more})", kind.name(), times.join(", "));
            }
        }
        if self.counts.counts.iter().all(|(_, count, _)| *count == 0) {
            println!("  no events");
        }
        if !self.measured.is_empty() {
            let passed = self.measured.iter().filter(|m| m.passed).count();
            println!("  measured ({passed} of {} as expected):", self.measured.len());
            for measured in &self.measured {
                println!("    {}", measured.line());
            }
        }
        if let Some(recording) = &self.recording {
            println!(
                "  recorded {} ({} bytes, {:.1} bytes per aircraft-sample)",
                recording.path.display(),
                recording.bytes,
                recording.bytes_per_aircraft_sample()
            );
            println!("  layout for Foxglove: {}; blueprint for Rerun: {}", recording.layout.display(), recording.blueprint.display());
        }
    }

    fn write_report(&self, path: &Path, fleet: &mut Fleet) -> Result<(), CliError> {
        let events: Vec<_> = fleet
            .events()
            .iter()
            .map(|e| serde_json::json!({"aircraft": e.aircraft.0, "kind": e.kind.name(), "time_s": e.time_s, "state": state_json(&e.state)}))
            .collect();
        let aircraft: Vec<_> = fleet
            .states()
            .into_iter()
            .map(|(id, state, health)| {
                serde_json::json!({"id": id.0, "status": health.status, "status_time_s": health.status_time_s, "state": state_json(&state)})
            })
            .collect();
        let counts: serde_json::Map<String, serde_json::Value> =
            EventKind::ALL.iter().map(|&kind| (kind.name().to_string(), serde_json::json!(self.counts.count(kind)))).collect();
        let report = serde_json::json!({
            "scene": self.scene,
            "aircraft": self.aircraft,
            "steps": self.flown_steps,
            "simulated_s": self.simulated_s,
            "wall_s": self.wall_s,
            "aircraft_steps_per_s": self.aircraft_steps_per_s(),
            "interrupted": self.interrupted,
            "event_counts": counts,
            "events": events,
            "expectations": self.measured,
            "final": aircraft,
            "recording": self.recording.as_ref().map(|r| r.path.display().to_string()),
        });
        let text = serde_json::to_string_pretty(&report).unwrap_or_default();
        Ok(crate::whole_file::write_whole(path, text.as_bytes())?)
    }
}

impl Summary {
    /// With `fail`, an error (exit code [`EXIT_EXPECTATION_MISSED`]) naming the missed
    /// expectations.
    fn verdict(&self, fail: bool) -> Result<(), CliError> {
        let missed: Vec<&str> = self.measured.iter().filter(|m| !m.passed).map(|m| m.name.as_str()).collect();
        if !fail || missed.is_empty() {
            return Ok(());
        }
        Err(CliError { message: format!("{} of {} expectations missed: {}", missed.len(), self.measured.len(), missed.join(", ")), exit_code: EXIT_EXPECTATION_MISSED })
    }
}

fn state_json(state: &crate::model::State) -> serde_json::Value {
    let names = crate::model::fields::STATE_FIELDS;
    let values = state.to_array();
    names.iter().zip(values).map(|(name, value)| (name.to_string(), serde_json::json!(value))).collect::<serde_json::Map<_, _>>().into()
}

/// The watch list's time history, kept in memory while flying and written at the end.
struct Trace {
    watch: Vec<u32>,
    every_steps: u64,
    rows: Vec<String>,
}

impl Trace {
    fn new(scene: &Scene) -> Self {
        let output = &scene.file.output;
        let watch = output.watch.clone().unwrap_or_else(|| record::default_watch_list(scene.aircraft_count()));
        let every_steps = ((1.0 / (output.watch_rate_hz * scene.file.simulation.dt_s)).round() as u64).max(1);
        Trace { watch, every_steps, rows: Vec::new() }
    }

    fn sample(&mut self, fleet: &mut Fleet, step: u64) {
        if step % self.every_steps != 0 {
            return;
        }
        let time_s = fleet.time_s();
        for (id, state, health) in fleet.states_of(&self.watch) {
            let values: Vec<String> = state.to_array().iter().map(|v| v.to_string()).collect();
            self.rows.push(format!("{time_s},{},{},{:?}", id.0, values.join(","), health.status).to_lowercase());
        }
    }

    fn write(&self, path: &Path) -> Result<(), CliError> {
        let header = format!("t_s,id,{},status", crate::model::fields::STATE_FIELDS.join(","));
        let text = std::iter::once(header).chain(self.rows.iter().cloned()).collect::<Vec<_>>().join("\n") + "\n";
        Ok(crate::whole_file::write_whole(path, text.as_bytes())?)
    }
}
