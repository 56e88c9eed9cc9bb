//! A study: the nominal scene with its `[monte_carlo]` section, checked and resolved; each
//! sample built (dispersed aircraft, initial condition, control plan); the whole set flown
//! as one fleet, one entity per sample, with an outcome tracker on each.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Instant;

use rayon::prelude::*;

use super::analysis::Analysis;
use super::dispersion::{Distribution, Sampler, cholesky};
use super::fan::Fan;
use super::outcomes::OutcomeSet;
use super::paths::{self, Target};
use super::sampling::SamplingPlan;
use super::spec::{DispersionSpec, DistributionKind, MonteCarloSection};
use super::{MonteCarloError, Shard};
use crate::pilot::autopilot::ControlScaling;
use crate::pilot::ControlPlan;
use crate::model::{AircraftDefinition, FlightModel, State};
use crate::record::{self, RecordingConfig, interrupt::InterruptFlag};
use crate::scene::format::{FleetGroup, Output, SceneFile};
use crate::scene::{GroupSetup, KeyPath, Scene, SceneError, build, validate};
use crate::step::FlightStatus;
use super::tracker::{FanRecorder, MonteCarloPlugin, OutcomeTracker, TrackerSettings};
use crate::systems::{Aircraft, Fleet, FleetConfig, FleetEvent, spawn};

/// Most samples one study may fly.
pub const MAX_SAMPLES: u64 = 100_000_000;

/// One resolved dispersion.
#[derive(Clone, Debug)]
pub struct Dispersion {
    pub path: String,
    pub target: Target,
    pub nominal: f64,
}

/// A checked study, ready to fly.
#[derive(Clone, Debug)]
pub struct Study {
    pub scene: Scene,
    pub section: MonteCarloSection,
    pub dispersions: Vec<Dispersion>,
    pub sampler: Sampler,
    pub outcomes: OutcomeSet,
    /// Sampling plan, requirements and main outcomes.
    pub analysis: Analysis,
    group: FleetGroup,
    aircraft_name: String,
}

/// What to fly of a study and how.
#[derive(Clone, Debug)]
pub struct RunOptions {
    pub threads: usize,
    pub shard: Shard,
    /// MCAP file for the watch list (samples of `[monte_carlo] watch` in this shard).
    pub record: Option<PathBuf>,
    /// Fewest samples for which stepping goes parallel, and samples per task (the engine's
    /// defaults when `None`; tests lower them to exercise the parallel path on small studies).
    pub parallel: Option<(usize, usize)>,
    /// Polled between steps: once set, the study stops and finishes its recording.
    pub interrupt: Option<InterruptFlag>,
}

impl RunOptions {
    /// The whole study on `threads` threads, unrecorded, not interruptible.
    pub fn new(threads: usize) -> Self {
        RunOptions { threads, shard: super::Shard::WHOLE, record: None, parallel: None, interrupt: None }
    }
}

/// One sample's row of the outcome table.
#[derive(Clone, Debug, PartialEq)]
pub struct SampleRow {
    pub index: u64,
    /// `flying`, `landed`, `limit_exceeded`, `diverged`, `above_ceiling`,
    /// `airspeed_not_positive` (flown) or `invalid`, `trim_failed`.
    pub status: String,
    pub inputs: Vec<f64>,
    pub outcomes: Vec<f64>,
}

/// What flying a study (or one shard of it) gave.
#[derive(Clone, Debug)]
pub struct StudyResults {
    pub samples: u64,
    pub seed: u64,
    pub shard: Shard,
    pub input_names: Vec<String>,
    pub outcome_names: Vec<String>,
    pub rows: Vec<SampleRow>,
    pub analysis: Analysis,
    pub fan: Fan,
    /// First rejection messages (invalid sample or failed trim), with their sample index.
    pub rejections: Vec<(u64, String)>,
    pub timing: Timing,
    pub recording: Option<record::RecordingSummary>,
}

/// Wall-clock costs of a run.
#[derive(Clone, Copy, Debug, Default)]
pub struct Timing {
    pub build_s: f64,
    pub fly_s: f64,
    pub aircraft: usize,
    pub steps: u64,
}

impl Timing {
    /// Aircraft-steps per wall second of the flying phase.
    pub fn aircraft_steps_per_s(&self) -> f64 {
        self.aircraft as f64 * self.steps as f64 / self.fly_s.max(1e-9)
    }
}

/// A sample's drawn inputs and what building it gave (or its status and why not).
type Setup = (Vec<f64>, Result<Built, (String, String)>);

/// A sample ready to spawn.
struct Built {
    model: Option<FlightModel>,
    state: State,
    plan: ControlPlan,
    scaling: ControlScaling,
}

impl Study {
    /// Checks the scene's `[monte_carlo]` section; errors are positioned in the scene file.
    pub fn from_scene(scene: Scene) -> Result<Self, SceneError> {
        let root = KeyPath::root().key("monte_carlo");
        let table = scene.file.monte_carlo.clone().ok_or_else(|| {
            scene.error_at(&KeyPath::root(), "the scene has no [monte_carlo] section: nothing to disperse (see docs/montecarlo.md)".into())
        })?;
        let section: MonteCarloSection = serde_path_to_error::deserialize(toml::Value::Table(table)).map_err(|error| {
            let at = KeyPath(root.0.iter().cloned().chain(KeyPath::parse(&error.path().to_string()).0).collect());
            let message = error.inner().message().lines().next().unwrap_or_default().to_string();
            scene.error_at(&at, format!("{at}: {message}"))
        })?;
        let error = |at: &KeyPath, message: String| scene.error_at(at, format!("{at}: {message}"));
        if scene.file.fleet.len() != 1 {
            return Err(error(&KeyPath::root().key("fleet"), format!("a study has exactly one [[fleet]] group (the nominal flight); this scene has {}", scene.file.fleet.len())));
        }
        check_section(&section, scene.file.simulation.dt_s).map_err(|(key, message)| error(&root.key(&key), message))?;
        let group = scene.file.fleet[0].clone();
        let aircraft_name = group.aircraft.clone().unwrap_or_else(|| scene.aircraft.keys().next().cloned().unwrap_or_default());
        let mut dispersions = Vec::new();
        let mut distributions = Vec::new();
        for (k, spec) in section.dispersion.iter().enumerate() {
            let at = root.key("dispersion").index(k);
            let (target, nominal) = paths::resolve(&spec.path, &group, &scene.aircraft).map_err(|m| error(&at.key("path"), m))?;
            if let Target::Aircraft { name, .. } = &target
                && *name != aircraft_name
            {
                return Err(error(&at.key("path"), format!("aircraft type `{name}` is not flown by fleet[0] (it flies `{aircraft_name}`)")));
            }
            if dispersions.iter().any(|d: &Dispersion| d.path == spec.path) {
                return Err(error(&at.key("path"), format!("`{}` is dispersed twice", spec.path)));
            }
            distributions.push(distribution(spec, nominal).map_err(|(key, m)| error(&at.key(key), m))?);
            dispersions.push(Dispersion { path: spec.path.clone(), target, nominal });
        }
        let cholesky = correlation(&section, &dispersions).map_err(|(k, m)| error(&root.key("correlation").index(k), m))?;
        let outcomes = OutcomeSet::new(section.outcomes.as_deref(), &section.outcome).map_err(|(key, m)| {
            let at = KeyPath::parse(&format!("monte_carlo.{key}"));
            error(&at, m)
        })?;
        let analysis = Analysis::resolve(&section, &outcomes.names()).map_err(|(at, message)| scene.error_at(&at, message))?;
        let sampler = Sampler { seed: section.seed, distributions, cholesky, plan: section.sampling, samples: section.samples };
        Ok(Study { scene, section, dispersions, sampler, outcomes, analysis, group, aircraft_name })
    }

    /// Replaces the number of samples and the seed (command-line overrides).
    pub fn override_run(&mut self, samples: Option<u64>, seed: Option<u64>) -> Result<(), MonteCarloError> {
        if let Some(samples) = samples {
            if !(1..=MAX_SAMPLES).contains(&samples) {
                return Err(MonteCarloError::Input(format!("--samples {samples} is outside [1, {MAX_SAMPLES}]")));
            }
            self.section.samples = samples;
            self.sampler.samples = samples;
        }
        if let Some(seed) = seed {
            self.section.seed = seed;
            self.sampler.seed = seed;
        }
        Ok(())
    }

    /// Replaces the sampling plan (`--sampling`).
    pub fn override_sampling(&mut self, plan: SamplingPlan) -> Result<(), MonteCarloError> {
        plan.check_dimensions(self.dispersions.len()).map_err(|m| MonteCarloError::Input(format!("--sampling {} {m}", plan.name())))?;
        (self.section.sampling, self.sampler.plan, self.analysis.sampling) = (plan, plan, plan);
        Ok(())
    }

    /// The column names of the dispersed inputs (their paths).
    pub fn input_names(&self) -> Vec<String> {
        self.dispersions.iter().map(|d| d.path.clone()).collect()
    }

    fn nominal_definition(&self) -> &AircraftDefinition {
        &self.scene.aircraft[&self.aircraft_name]
    }

    /// Builds sample `index` from its draw: `Ok(None)` model means the nominal model.
    fn build_sample(&self, values: &[f64], nominal: &FlightModel) -> Result<Built, (String, String)> {
        let mut group = self.group.clone();
        let mut aircraft_changes = Vec::new();
        for (dispersion, &value) in self.dispersions.iter().zip(values) {
            match &dispersion.target {
                Target::Aircraft { dotted, .. } => aircraft_changes.push((dotted.as_str(), value)),
                Target::Fleet(segments) => paths::set_fleet_value(&mut group, segments, value).map_err(|m| ("invalid".to_string(), m))?,
            }
        }
        let check = SceneFile {
            simulation: self.scene.file.simulation.clone(),
            aircraft: BTreeMap::new(),
            fleet: vec![group],
            output: Output::default(),
            monte_carlo: None,
            expect: Vec::new(),
        };
        validate::scene(&check).map_err(|(_, m)| ("invalid".to_string(), m))?;
        let group = &check.fleet[0];
        let model = match aircraft_changes.is_empty() {
            true => None,
            false => {
                let definition = paths::with_aircraft_values(self.nominal_definition(), &aircraft_changes)
                    .map_err(|m| ("invalid".to_string(), format!("aircraft.{}: {m}", self.aircraft_name)))?;
                Some(FlightModel::new(&definition).map_err(|e| ("invalid".to_string(), e.to_string()))?)
            }
        };
        let flown = model.as_ref().unwrap_or(nominal);
        let (state, controls) = build::initial_condition(flown, &group.initial).map_err(|m| ("trim_failed".to_string(), m))?;
        let plan = build::plan(group, controls);
        let scaling = ControlScaling::for_model(flown, &state, &controls);
        Ok(Built { model, state, plan, scaling })
    }

    /// Flies the shard's samples; `progress(done_steps, total_steps)` is called every step.
    pub fn run(&self, options: &RunOptions, progress: &mut (dyn FnMut(u64, u64) + Send)) -> Result<StudyResults, MonteCarloError> {
        let started = Instant::now();
        let range = options.shard.range(self.section.samples);
        let nominal = self.scene.models().map_err(MonteCarloError::Scene)?[&self.aircraft_name];
        let pool = rayon::ThreadPoolBuilder::new().num_threads(options.threads).build().map_err(|e| MonteCarloError::Input(e.to_string()))?;
        let setups: Vec<Setup> = pool.install(|| {
            range.clone().into_par_iter().map(|index| {
                let values = self.sampler.draw(index);
                let built = self.build_sample(&values, &nominal);
                (values, built)
            }).collect()
        });
        let mut fleet = self.fleet(options)?;
        let flown = self.spawn(&mut fleet, &nominal, range.start, &setups)?;
        if flown.is_empty() && options.shard.is_whole() {
            return Err(MonteCarloError::Input(self.nothing_flown(&setups)));
        }
        let recorder = self.install_recording(&mut fleet, options, &flown)?;
        let build_s = started.elapsed().as_secs_f64();
        let steps = self.scene.steps();
        let flying = Instant::now();
        let interrupted = || options.interrupt.as_ref().is_some_and(InterruptFlag::is_set);
        // All the ticks on the fleet's pool: a study of 200 samples steps in microseconds,
        // where waking the pool from outside at every tick would cost as much as the step.
        let flown_steps = fleet.run_while(steps, |done| {
            progress(done, steps);
            !interrupted()
        });
        progress(flown_steps, steps);
        let fly_s = flying.elapsed().as_secs_f64();
        let recording = recorder.map(|r| r.finish()).transpose().map_err(|e| MonteCarloError::Record(e.to_string()))?;
        if flown_steps < steps {
            let recording = recording.map(|r| r.path.display().to_string());
            return Err(MonteCarloError::Interrupted { time_s: fleet.time_s(), duration_s: self.scene.file.simulation.duration_s, recording });
        }
        let timing = Timing { build_s, fly_s, aircraft: flown.len(), steps };
        Ok(self.results(&mut fleet, options.shard, range.start, setups, &flown, timing, recording))
    }

    /// "SCENE: none of the N samples could be flown (sample 0, STATUS: WHY)".
    fn nothing_flown(&self, setups: &[Setup]) -> String {
        let first = setups.iter().enumerate().find_map(|(k, (_, built))| built.as_ref().err().map(|(status, why)| format!("sample {k}, {status}: {why}")));
        let why = first.unwrap_or_else(|| "no samples".into()).replace('\n', " ");
        format!("{}: none of the {} samples could be flown ({why}); no outcomes written", self.scene.path.display(), setups.len())
    }

    fn fleet(&self, options: &RunOptions) -> Result<Fleet, MonteCarloError> {
        let simulation = &self.scene.file.simulation;
        let mut config = FleetConfig { threads: options.threads, ..spawn::fleet_config(&self.scene) };
        if let Some((threshold, chunk)) = options.parallel {
            (config.parallel_threshold, config.chunk_size) = (threshold, chunk);
        }
        let mut fleet = Fleet::followed_by::<OutcomeTracker>(config).map_err(|e| MonteCarloError::Input(e.to_string()))?;
        let fan_every = (1.0 / (self.section.fan_rate_hz * simulation.dt_s)).round().max(1.0) as u64;
        let plugin = MonteCarloPlugin {
            trackers: TrackerSettings { evaluate_every: self.section.evaluate_every },
            fan: FanRecorder { every_steps: fan_every, ..FanRecorder::default() },
        };
        fleet.add_plugin(plugin).map_err(|e| MonteCarloError::Input(e.to_string()))?;
        Ok(fleet)
    }

    /// Spawns the built samples in index order with their trackers; returns the flown sample
    /// indices (fleet id k flies `flown[k]`).
    fn spawn(&self, fleet: &mut Fleet, nominal: &FlightModel, first: u64, setups: &[Setup]) -> Result<Vec<u64>, MonteCarloError> {
        let mut groups = Vec::new();
        let mut trackers = Vec::new();
        let mut flown = Vec::new();
        for (offset, (_, built)) in setups.iter().enumerate() {
            let Ok(built) = built else { continue };
            let index = first + offset as u64;
            let model_name = if built.model.is_some() { format!("sample {index}") } else { String::new() };
            let model = built.model.unwrap_or(*nominal);
            groups.push(GroupSetup { model_name, model, states: vec![built.state], plan: built.plan.clone(), scaling: built.scaling });
            trackers.push(OutcomeTracker::new(&model, &built.state, &built.plan.base, self.outcomes.watches(&built.plan)));
            flown.push(index);
        }
        spawn::spawn_groups(fleet, &groups);
        let world = fleet.world_mut();
        let mut entities: Vec<(u32, bevy_ecs::entity::Entity)> = world.query::<(bevy_ecs::entity::Entity, &Aircraft)>().iter(world).map(|(e, a)| (a.id.0, e)).collect();
        entities.sort_unstable();
        let fan_count = (self.section.fan_samples as usize).min(entities.len());
        world.insert_batch(entities.iter().map(|(_, e)| *e).zip(trackers));
        let mut fan = world.resource_mut::<FanRecorder>();
        fan.entities = entities[..fan_count].iter().map(|(_, e)| *e).collect();
        fan.times_s.push(0.0);
        for (_, built) in setups.iter().filter_map(|(v, b)| b.as_ref().ok().map(|b| (v, b))).take(fan_count) {
            fan.altitude_m.push(built.state.altitude_m as f32);
            fan.airspeed_mps.push(built.state.airspeed_mps as f32);
        }
        Ok(flown)
    }

    /// The watch list's recording: the study's whole watch list under sample indices and the
    /// study's sample count ([`record::RecordedIds`]), so that each shard records its samples
    /// as the one-process run does and `merge` can combine the shards' files into that run's.
    /// None when no watched sample flies in this fleet.
    fn install_recording(&self, fleet: &mut Fleet, options: &RunOptions, flown: &[u64]) -> Result<Option<record::RecordingHandle>, MonteCarloError> {
        let Some(path) = &options.record else { return Ok(None) };
        if !self.section.watch.iter().any(|sample| flown.binary_search(sample).is_ok()) {
            return Ok(None);
        }
        let output = &self.scene.file.output;
        let mut config = RecordingConfig::new(path.clone());
        config.start_epoch_ns = self.scene.start_epoch_ns;
        config.fleet_rate_hz = 0.0;
        config.watch_rate_hz = self.section.watch_rate_hz;
        // Sample indices are below MAX_SAMPLES (10⁸), well within u32. A watched sample beyond
        // the study's count (`--samples` below the scene's) is not part of this study.
        config.watch_list =
            self.section.watch.iter().filter(|&&sample| sample < self.section.samples).map(|&sample| sample as u32).collect();
        config.recorded_ids = Some(record::RecordedIds { of_aircraft: flown.iter().map(|&sample| sample as u32).collect(), count: self.section.samples });
        config.origin_latitude_deg = output.origin_latitude_deg;
        config.origin_longitude_deg = output.origin_longitude_deg;
        config.metadata.insert("scene".into(), self.scene.path.display().to_string());
        config.metadata.insert("monte_carlo_seed".into(), self.section.seed.to_string());
        record::install(fleet, &config).map(Some).map_err(|e| MonteCarloError::Record(e.to_string()))
    }

    #[allow(clippy::too_many_arguments)]
    fn results(
        &self,
        fleet: &mut Fleet,
        shard: Shard,
        first: u64,
        setups: Vec<Setup>,
        flown: &[u64],
        timing: Timing,
        recording: Option<record::RecordingSummary>,
    ) -> StudyResults {
        let mut events: Vec<Vec<FleetEvent>> = vec![Vec::new(); flown.len()];
        for event in fleet.events() {
            events[event.aircraft.0 as usize].push(*event);
        }
        let world = fleet.world_mut();
        let mut tracked: Vec<_> = world
            .query::<(&Aircraft, &crate::systems::FlightState, &crate::systems::Status, &OutcomeTracker)>()
            .iter(world)
            .map(|(a, s, h, t)| (a.id.0, s.0, h.health.status, t.clone()))
            .collect();
        tracked.sort_by_key(|row| row.0);
        let fan_recorder = world.resource::<FanRecorder>().clone();
        let mut tracked = tracked.into_iter();
        let mut rejections = Vec::new();
        let count = self.outcomes.names().len();
        let rows = setups
            .into_iter()
            .enumerate()
            .map(|(offset, (inputs, built))| {
                let index = first + offset as u64;
                let (status, outcomes) = match built {
                    Ok(_) => {
                        let (id, last, status, tracker) = tracked.next().expect("one tracked aircraft per flown sample");
                        (status_name(status).to_string(), self.outcomes.values(&tracker, &last, &events[id as usize]))
                    }
                    Err((status, message)) => {
                        if rejections.len() < 5 {
                            rejections.push((index, message));
                        }
                        (status, vec![f64::NAN; count])
                    }
                };
                SampleRow { index, status, inputs, outcomes }
            })
            .collect();
        let fan = Fan {
            fan_samples: self.section.fan_samples,
            samples: flown[..fan_recorder.entities.len()].to_vec(),
            times_s: fan_recorder.times_s,
            altitude_m: fan_recorder.altitude_m,
            airspeed_mps: fan_recorder.airspeed_mps,
        };
        StudyResults {
            samples: self.section.samples,
            seed: self.section.seed,
            shard,
            input_names: self.input_names(),
            outcome_names: self.outcomes.names(),
            rows,
            analysis: self.analysis.clone(),
            fan,
            rejections,
            timing,
            recording,
        }
    }
}

/// The CSV name of a flight status.
pub fn status_name(status: FlightStatus) -> &'static str {
    match status {
        FlightStatus::Flying => "flying",
        FlightStatus::Landed => "landed",
        FlightStatus::LimitExceeded => "limit_exceeded",
        FlightStatus::Diverged => "diverged",
        FlightStatus::AboveCeiling => "above_ceiling",
        FlightStatus::AirspeedNotPositive => "airspeed_not_positive",
    }
}

/// Every status a row may have, in summary order.
pub const STATUSES: [&str; 8] =
    ["flying", "landed", "limit_exceeded", "diverged", "above_ceiling", "airspeed_not_positive", "invalid", "trim_failed"];

/// The section's own rules, and those the recorder applies to its watch list (rates in whole
/// steps of `dt_s`, each sample once), so that `check` rejects what a run would.
fn check_section(section: &MonteCarloSection, dt_s: f64) -> Result<(), (String, String)> {
    if !(1..=MAX_SAMPLES).contains(&section.samples) {
        return Err(("samples".into(), format!("= {} is outside the allowed range [1, {MAX_SAMPLES}]", section.samples)));
    }
    if section.evaluate_every == 0 {
        return Err(("evaluate_every".into(), "must be at least 1 (steps)".into()));
    }
    for (key, rate) in [("watch_rate_hz", section.watch_rate_hz), ("fan_rate_hz", section.fan_rate_hz)] {
        if !(rate.is_finite() && rate > 0.0) {
            return Err((key.into(), format!("= {rate} must be a positive rate, Hz")));
        }
    }
    if validate::steps_per_sample(section.watch_rate_hz, dt_s).is_none() {
        let steps = 1.0 / (section.watch_rate_hz * dt_s);
        let message = format!("{} Hz is not a whole number of dt_s = {dt_s} s steps (1/rate/dt_s = {steps:.4})", section.watch_rate_hz);
        return Err(("watch_rate_hz".into(), message));
    }
    if let Some(&bad) = section.watch.iter().find(|&&s| s >= section.samples) {
        return Err(("watch".into(), format!("sample {bad} does not exist (samples 0..{})", section.samples)));
    }
    if let Some((index, &twice)) = section.watch.iter().enumerate().find(|(index, sample)| section.watch[..*index].contains(sample)) {
        return Err(("watch".into(), format!("sample {twice} is listed twice (watch[{index}])")));
    }
    Ok(())
}

/// The distribution of one dispersion, its parameters checked; errors name the key.
fn distribution(spec: &DispersionSpec, nominal: f64) -> Result<Distribution, (&'static str, String)> {
    use DistributionKind::*;
    let allowed: &[&str] = match spec.distribution {
        Normal | LogNormal => &["mean", "std"],
        TruncatedNormal => &["mean", "std", "min", "max"],
        Uniform => &["min", "max"],
        Choice => &["values", "weights"],
    };
    let given = [("mean", spec.mean.is_some()), ("std", spec.std.is_some()), ("min", spec.min.is_some()), ("max", spec.max.is_some()), ("values", spec.values.is_some()), ("weights", spec.weights.is_some())];
    if let Some((key, _)) = given.iter().find(|(key, is)| *is && !allowed.contains(key)) {
        return Err((key, format!("is not a parameter of a {:?} distribution (it takes {})", spec.distribution, allowed.join(", ")).to_lowercase()));
    }
    let finite = |value: Option<f64>, key: &'static str| value.filter(|v| v.is_finite()).ok_or((key, format!("a finite `{key}` is required (distributions: {})", DistributionKind::NAMES)));
    let mean = spec.mean.unwrap_or(nominal);
    let positive = |value: f64, key: &'static str| if value > 0.0 { Ok(value) } else { Err((key, format!("= {value} must be > 0"))) };
    let ordered = |min: f64, max: f64| if min < max { Ok(()) } else { Err(("max", format!("= {max} must be greater than min = {min}"))) };
    Ok(match spec.distribution {
        Normal => Distribution::Normal { mean, std: positive(finite(spec.std, "std")?, "std")? },
        TruncatedNormal => {
            let (min, max) = (finite(spec.min, "min")?, finite(spec.max, "max")?);
            ordered(min, max)?;
            Distribution::truncated_normal(mean, positive(finite(spec.std, "std")?, "std")?, min, max)
        }
        Uniform => {
            let (min, max) = (finite(spec.min, "min")?, finite(spec.max, "max")?);
            ordered(min, max)?;
            Distribution::Uniform { min, max }
        }
        LogNormal => Distribution::log_normal(positive(mean, "mean")?, positive(finite(spec.std, "std")?, "std")?),
        Choice => {
            let values = spec.values.clone().filter(|v| !v.is_empty() && v.iter().all(|x| x.is_finite())).ok_or(("values", "a non-empty list of finite numbers is required".to_string()))?;
            if let Some(weights) = &spec.weights
                && (weights.len() != values.len() || weights.iter().any(|w| !(w.is_finite() && *w >= 0.0)) || weights.iter().sum::<f64>() <= 0.0)
            {
                return Err(("weights", format!("needs {} finite weights ≥ 0 (one per value) with a positive sum", values.len())));
            }
            Distribution::choice(values, spec.weights.as_deref())
        }
    })
}

/// The Cholesky factor of the declared correlations (`None` without any).
fn correlation(section: &MonteCarloSection, dispersions: &[Dispersion]) -> Result<Option<Vec<Vec<f64>>>, (usize, String)> {
    if section.correlation.is_empty() {
        return Ok(None);
    }
    let n = dispersions.len();
    let mut matrix: Vec<Vec<f64>> = (0..n).map(|i| (0..n).map(|j| if i == j { 1.0 } else { 0.0 }).collect()).collect();
    let position = |path: &str| dispersions.iter().position(|d| d.path == path);
    for (k, pair) in section.correlation.iter().enumerate() {
        let [a, b] = [&pair.paths[0], &pair.paths[1]].map(|p| position(p).ok_or((k, format!("`{p}` is not a dispersed path"))));
        let (a, b) = (a?, b?);
        if a == b || pair.coefficient.is_nan() || pair.coefficient.abs() >= 1.0 {
            return Err((k, format!("needs two different dispersed paths and a coefficient in (-1, 1), got {}", pair.coefficient)));
        }
        matrix[a][b] = pair.coefficient;
        matrix[b][a] = pair.coefficient;
    }
    cholesky(&matrix).map(Some).ok_or((section.correlation.len() - 1, "the correlation matrix is not positive definite".to_string()))
}
