//! Recording a run to MCAP for Foxglove and Rerun (protobuf, zstd chunks).
//!
//! The simulation side ([`recorder`], an engine plugin) copies each logged instant into a recycled
//! [`Frame`] and hands it over a bounded channel (back-pressure: memory stays bounded) to one
//! writer thread that encodes, compresses and writes; the writer is woken only for frames
//! worth a system call (`handover.rs`). Log time is the scene's start epoch plus
//! simulated time, so the same run gives the same file.
//!
//! Topics (their number does not depend on the fleet size):
//!
//! | topic | schema | rate |
//! |---|---|---|
//! | `/fleet/state` | `skyfleet.FleetState` (struct of arrays, all aircraft) | fleet rate |
//! | `/fleet/poses` | `foxglove.PosesInFrame` (all aircraft, frame `enu`) | fleet rate |
//! | `/aircraft/NNNN/fix` | `foxglove.LocationFix` (with colour) | watch rate |
//! | `/aircraft/NNNN/transform` | `foxglove.FrameTransform` (`enu` → `aircraft_NNNN`) | watch rate |
//! | `/aircraft/NNNN/state` | `skyfleet.AircraftState` (x, u, Table 1.2 outputs) | watch rate |
//! | `/events` | `skyfleet.Event` | as they happen |
//! | `/log` | `foxglove.Log` (a first line saying what was flown, then the events as text) | as they happen |
//!
//! Beside `NAME.mcap`, a finished recording leaves `NAME.foxglove-layout.json`
//! ([`layout::foxglove_layout`]: Foxglove's panels for exactly the topics the file holds) and
//! `NAME.rbl` ([`blueprint`]: the Rerun blueprint of the same views).
//!
//! Use: build the fleet with [`RecordingPlan::observing`] and spawn its aircraft, [`install`]
//! the recorder, step, then
//! [`RecordingHandle::finish`]. The file is written as `NAME.mcap.part` and renamed when
//! complete; after a crash, [`recover::recover`] rebuilds a valid file from what was flushed.

pub mod blueprint;
pub mod epoch;
pub mod geo;
pub(crate) mod handover;
pub mod inspect;
pub mod interrupt;
pub mod layout;
pub mod merge;
pub mod recorder;
pub mod recover;
pub mod scene_recording;
pub mod schema;
pub mod snapshot;
pub mod stream;
pub mod wire;
pub mod writer;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::thread::JoinHandle;

use bevy_ecs::prelude::*;

pub use snapshot::{Frame, RecordingPlan, WatchSample, steps_per_sample};
pub use writer::WriterTotals;

use crate::systems::{Aircraft, Fleet, SimClock};
use crate::whole_file::Staged;
use recorder::{Recorder, RecorderPlugin};
use handover::{FrameSender, ToWriter};

/// Topic, frame and record names of a recording.
pub mod topics {
    pub const FLEET_STATE: &str = "/fleet/state";
    pub const FLEET_POSES: &str = "/fleet/poses";
    pub const EVENTS: &str = "/events";
    pub const LOG: &str = "/log";
    /// Leaf names of the per-aircraft topics `/aircraft/NNNN/LEAF`.
    pub const FIX: &str = "fix";
    pub const TRANSFORM: &str = "transform";
    pub const STATE: &str = "state";
    /// The local East-North-Up frame about the scene origin (x East, y North, z up, m).
    pub const LOCAL_FRAME: &str = "enu";
    /// Name of the metadata record.
    pub const METADATA_NAME: &str = "skyfleet";

    /// `/aircraft/NNNN/LEAF` for a watched aircraft.
    pub fn watch(id: u32, leaf: &str) -> String {
        format!("/aircraft/{id:04}/{leaf}")
    }

    /// The body frame name of an aircraft, `aircraft_NNNN`.
    pub fn aircraft_frame(id: u32) -> String {
        format!("aircraft_{id:04}")
    }
}

/// Most watched aircraft (three channels each; channel ids are u16).
pub const MAX_WATCH_LIST: usize = 4096;
/// Watched aircraft when a scene names none: the first this many.
pub const DEFAULT_WATCH_COUNT: u32 = 16;
/// Frames that may wait for the writer before the simulation blocks (back-pressure).
pub const FRAME_QUEUE: usize = 8;

/// A file stored in the recording (e.g. the scene).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Attachment {
    pub name: String,
    pub media_type: String,
    pub data: Vec<u8>,
}

/// What to record and where.
#[derive(Clone, Debug, PartialEq)]
pub struct RecordingConfig {
    /// Final file name (written as `path` + `.part` until finished).
    pub path: PathBuf,
    /// UTC instant of t = 0, ns since 1970 (see [`epoch::parse_utc_ns`]); at least 1980.
    pub start_epoch_ns: u64,
    /// Fleet-wide topics, Hz (0: off). 1/rate must be a whole number of steps.
    pub fleet_rate_hz: f64,
    /// Watch-list topics, Hz (0: off). 1/rate must be a whole number of steps.
    pub watch_rate_hz: f64,
    /// The fleet-wide 3D topic `/fleet/poses`, Hz (0: off): the fleet rate divided by a whole
    /// number. `None`: [`snapshot::DEFAULT_POSE_RATE_HZ`] or the nearest slower such rate.
    pub pose_rate_hz: Option<f64>,
    /// Aircraft ids with their own map, 3D and state topics.
    pub watch_list: Vec<u32>,
    /// Scene origin (e = n = 0) on WGS-84, degrees.
    pub origin_latitude_deg: f64,
    pub origin_longitude_deg: f64,
    /// Close the chunk and flush at least this often, simulated s (default 1).
    pub flush_interval_s: f64,
    /// Extra metadata (the run command puts `scene`, `seed`, `threads` here).
    pub metadata: BTreeMap<String, String>,
    pub attachments: Vec<Attachment>,
    /// The ids the fleet's aircraft are recorded under, when not their fleet ids (a study's
    /// sample indices: see [`RecordedIds`]).
    pub recorded_ids: Option<RecordedIds>,
}

/// Names the fleet's aircraft in the recording by other ids: a study's sample indices, so
/// that every shard of a study records a sample as the one-process run does and
/// [`merge::merge_recordings`] can combine the shards' files into that run's file.
///
/// With it, the watch list holds recorded ids below `count`; a watched id that no aircraft of
/// this fleet has (a sample of another shard, or one that was not flown) gets its channels but
/// no messages; only the watched aircraft's events are recorded (under their recorded ids);
/// the `aircraft` metadata is `count`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RecordedIds {
    /// The recorded id of fleet aircraft k (entry k), increasing.
    pub of_aircraft: Vec<u32>,
    /// How many aircraft the recording describes (a study's samples).
    pub count: u64,
}

impl RecordingConfig {
    /// Defaults: start 2025-01-01T00:00:00Z, fleet 10 Hz (poses 2 Hz), watch 50 Hz, empty
    /// watch list, origin (0°, 0°), flush every simulated second.
    pub fn new(path: impl Into<PathBuf>) -> Self {
        RecordingConfig {
            path: path.into(),
            start_epoch_ns: epoch::DEFAULT_START_NS,
            fleet_rate_hz: 10.0,
            watch_rate_hz: 50.0,
            pose_rate_hz: None,
            watch_list: Vec::new(),
            origin_latitude_deg: 0.0,
            origin_longitude_deg: 0.0,
            flush_interval_s: 1.0,
            metadata: BTreeMap::new(),
            attachments: Vec::new(),
            recorded_ids: None,
        }
    }

    /// The ticks this recording logs at, for a fleet stepping at `dt_s`.
    pub fn plan(&self, dt_s: f64) -> Result<RecordingPlan, RecordError> {
        RecordingPlan::new(dt_s, self.fleet_rate_hz, self.watch_rate_hz, self.flush_interval_s)?.with_pose_rate(self.pose_rate_hz, dt_s)
    }
}

/// The default watch list of a fleet of `fleet_size`: ids 0..min(16, N).
pub fn default_watch_list(fleet_size: usize) -> Vec<u32> {
    (0..DEFAULT_WATCH_COUNT.min(fleet_size as u32)).collect()
}

/// Why recording failed.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    #[error("{context}: {source}")]
    Io { context: String, source: std::io::Error },
    #[error("MCAP: {0}")]
    Mcap(#[from] mcap::McapError),
    #[error("the {topic} rate {rate_hz} Hz is not a whole number of {dt_s} s steps (1/rate/dt must be an integer ≥ 1)")]
    Rate { topic: String, rate_hz: f64, dt_s: f64 },
    #[error("{0}")]
    Config(String),
    #[error("the recording writer thread panicked")]
    WriterPanicked,
}

impl RecordError {
    pub(crate) fn io(context: impl Into<String>, source: std::io::Error) -> Self {
        RecordError::Io { context: context.into(), source }
    }
}

impl From<crate::whole_file::WriteError> for RecordError {
    /// "cannot write PATH: REASON", as for every other file of a recording.
    fn from(error: crate::whole_file::WriteError) -> Self {
        RecordError::io(format!("cannot write {}", error.path.display()), error.source)
    }
}

/// What a finished recording holds.
#[derive(Clone, Debug, PartialEq)]
pub struct RecordingSummary {
    pub path: PathBuf,
    pub bytes: u64,
    pub totals: WriterTotals,
    /// The Foxglove layout written beside it.
    pub layout: PathBuf,
    /// The Rerun blueprint written beside it.
    pub blueprint: PathBuf,
}

impl RecordingSummary {
    /// File bytes per aircraft-sample (fleet snapshot entries plus watch-list samples).
    pub fn bytes_per_aircraft_sample(&self) -> f64 {
        self.bytes as f64 / self.totals.aircraft_samples.max(1) as f64
    }
}

/// The running recording: finish it to get a complete file.
pub struct RecordingHandle {
    sender: FrameSender,
    thread: Option<JoinHandle<Result<WriterTotals, RecordError>>>,
    part_path: PathBuf,
    path: PathBuf,
    plan: RecordingPlan,
    /// The recorded topics, but for whether events came (known at the end).
    topics: layout::RecordedTopics,
    /// `Finish` has been sent to the writer.
    finish_requested: bool,
}

/// `NAME.mcap` → `NAME.foxglove-layout.json` (any other name gets the suffix appended).
pub fn layout_path(path: &Path) -> PathBuf {
    sibling(path, ".foxglove-layout.json")
}

/// The files a finished recording `NAME.mcap` leaves beside itself.
pub fn sibling_files(path: &Path) -> Vec<PathBuf> {
    vec![layout_path(path), blueprint::blueprint_path_for(path)]
}

/// `NAME.mcap` → `NAME` + `suffix`, beside it.
fn sibling(path: &Path, suffix: &str) -> PathBuf {
    let text = path.as_os_str().to_string_lossy();
    let stem = text.strip_suffix(".mcap").unwrap_or(&text);
    PathBuf::from(format!("{stem}{suffix}"))
}

/// `NAME.mcap` → `NAME.mcap.part`.
pub fn part_path(path: &Path) -> PathBuf {
    let mut name = path.as_os_str().to_owned();
    name.push(".part");
    PathBuf::from(name)
}

/// Installs the recorder into a fleet whose aircraft are spawned: checks the config against
/// the fleet (rates in whole steps, `observe_every`, watch list), opens `path.part`, writes the
/// header, schemas, channels, metadata and attachments, starts the writer thread and adds the
/// output systems to the fleet's schedule.
pub fn install(fleet: &mut Fleet, config: &RecordingConfig) -> Result<RecordingHandle, RecordError> {
    let clock = *fleet.world_mut().resource::<SimClock>();
    let plan = config.plan(clock.dt_s)?;
    check_config(&plan, &clock, config, fleet.len())?;
    let recorded_count = config.recorded_ids.as_ref().map_or(fleet.len() as u64, |ids| ids.count);
    let origin = geo::GeoOrigin::new(config.origin_latitude_deg, config.origin_longitude_deg).ok_or_else(|| {
        RecordError::Config(format!(
            "origin ({}, {}) is not a latitude in (-90, 90) and longitude in [-180, 180] degrees",
            config.origin_latitude_deg, config.origin_longitude_deg
        ))
    })?;
    let watched = watched_aircraft(fleet, config)?;
    let event_ids = config.recorded_ids.as_ref().map(|_| watched.iter().map(|w| (w.fleet_id, w.id)).collect());
    let part = part_path(&config.path);
    let file = std::fs::File::create(&part).map_err(|e| RecordError::io(format!("cannot create {}", part.display()), e))?;
    let metadata = recording_metadata(config, &clock, &plan, recorded_count);
    let writer = writer::open(file, config, origin, metadata)?;
    let (make_sender, frames) = handover::frame_queue(FRAME_QUEUE, handover::WRITER_NAP);
    let (recycle, free) = mpsc::sync_channel(FRAME_QUEUE + 2);
    let thread = std::thread::Builder::new()
        .name("skyfleet-recorder".into())
        .spawn(move || writer::run(writer, frames, recycle))
        .map_err(|e| RecordError::io("cannot start the writer thread", e))?;
    let sender = make_sender(thread.thread().clone());
    let recorder = Recorder::new(plan, sender.clone(), free, watched, event_ids, fleet.len());
    fleet.add_plugin(RecorderPlugin(recorder)).map_err(|e| RecordError::Config(e.to_string()))?;
    let topics = layout::RecordedTopics {
        watched: if config.watch_rate_hz > 0.0 { config.watch_list.clone() } else { Vec::new() },
        fleet: config.fleet_rate_hz > 0.0,
        fleet_size: recorded_count as usize,
        events: false,
    };
    Ok(RecordingHandle { sender, thread: Some(thread), part_path: part, path: config.path.clone(), plan, topics, finish_requested: false })
}

fn check_config(plan: &RecordingPlan, clock: &SimClock, config: &RecordingConfig, fleet_size: usize) -> Result<(), RecordError> {
    if !plan.accepts_observe_every(clock.observe_every) {
        return Err(RecordError::Config(format!(
            "the fleet observes every {} steps but the fleet topic needs every {} (use observe_every = {})",
            clock.observe_every,
            plan.fleet_every_steps,
            plan.observe_every()
        )));
    }
    if config.start_epoch_ns < epoch::EARLIEST_START_NS {
        return Err(RecordError::Config(format!(
            "start epoch {} is before 1980: viewers need a real UTC time",
            epoch::format_utc(config.start_epoch_ns)
        )));
    }
    if config.watch_list.len() > MAX_WATCH_LIST {
        return Err(RecordError::Config(format!("watch list of {} aircraft: at most {MAX_WATCH_LIST}", config.watch_list.len())));
    }
    let count = match &config.recorded_ids {
        Some(ids) if ids.of_aircraft.len() != fleet_size || !ids.of_aircraft.is_sorted_by(|a, b| a < b) || ids.of_aircraft.last().is_some_and(|&id| u64::from(id) >= ids.count) => {
            return Err(RecordError::Config(format!("recorded ids: {} increasing ids below {} for a fleet of {fleet_size}", ids.of_aircraft.len(), ids.count)));
        }
        Some(ids) => ids.count,
        None => fleet_size as u64,
    };
    let mut seen = std::collections::BTreeSet::new();
    for &id in &config.watch_list {
        if u64::from(id) >= count || !seen.insert(id) {
            return Err(RecordError::Config(format!(
                "watch list: aircraft {id} is duplicated or not in the fleet of {count} (spawn before installing)"
            )));
        }
    }
    Ok(())
}

/// The watched aircraft of this fleet, in watch-list order: their slots, recorded ids and
/// entities (with recorded ids, a watched id no aircraft here has is left out).
fn watched_aircraft(fleet: &mut Fleet, config: &RecordingConfig) -> Result<Vec<recorder::Watched>, RecordError> {
    let world = fleet.world_mut();
    let mut by_id = std::collections::HashMap::new();
    for (entity, aircraft) in world.query::<(Entity, &Aircraft)>().iter(world) {
        by_id.insert(aircraft.id.0, entity);
    }
    let mut watched = Vec::with_capacity(config.watch_list.len());
    for (slot, &id) in config.watch_list.iter().enumerate() {
        let fleet_id = match &config.recorded_ids {
            None => Some(id),
            Some(ids) => ids.of_aircraft.binary_search(&id).ok().map(|k| k as u32),
        };
        match fleet_id.and_then(|k| by_id.get(&k).map(|&entity| (k, entity))) {
            Some((fleet_id, entity)) => watched.push(recorder::Watched { slot: slot as u32, id, fleet_id, entity }),
            None if config.recorded_ids.is_some() => {}
            None => return Err(RecordError::Config(format!("watch list: no aircraft {id}"))),
        }
    }
    Ok(watched)
}

/// The metadata record: the caller's entries plus what the recorder knows (`aircraft`: the
/// number of aircraft the recording describes).
fn recording_metadata(config: &RecordingConfig, clock: &SimClock, plan: &RecordingPlan, aircraft: u64) -> BTreeMap<String, String> {
    let mut metadata = config.metadata.clone();
    let watch: Vec<String> = config.watch_list.iter().map(u32::to_string).collect();
    let facts = [
        ("skyfleet_version", env!("CARGO_PKG_VERSION").to_string()),
        ("aircraft", aircraft.to_string()),
        ("dt_s", clock.dt_s.to_string()),
        ("integrator", format!("{:?}", clock.integrator).to_lowercase()),
        ("start_epoch", epoch::format_utc(config.start_epoch_ns)),
        ("fleet_rate_hz", config.fleet_rate_hz.to_string()),
        ("watch_rate_hz", config.watch_rate_hz.to_string()),
        ("pose_rate_hz", plan.pose_rate_hz(clock.dt_s).to_string()),
        ("flush_interval_s", config.flush_interval_s.to_string()),
        ("watch_list", watch.join(",")),
        ("origin_latitude_deg", config.origin_latitude_deg.to_string()),
        ("origin_longitude_deg", config.origin_longitude_deg.to_string()),
        ("local_frame", topics::LOCAL_FRAME.to_string()),
    ];
    for (key, value) in facts {
        metadata.insert(key.to_string(), value);
    }
    metadata
}

impl RecordingHandle {
    /// Where the finished file goes.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Where the file is while recording.
    pub fn part_path(&self) -> &Path {
        &self.part_path
    }

    pub fn plan(&self) -> RecordingPlan {
        self.plan
    }

    /// Writes what the simulation has handed over, finishes the file (summary and footer),
    /// renames `NAME.part` to `NAME`, then puts the viewers' layout and blueprint beside it.
    /// Call between steps, after the last one.
    ///
    /// The writer thread drains, finishes and syncs the file while this thread encodes the
    /// Rerun blueprint (it depends on the watch list alone): the encoding overlaps the
    /// recording's last writes and `fsync`. The viewer files are written only once the
    /// recording is complete (so they never take the disk space its last writes need), then
    /// renamed into place, so a failed recording leaves the files of an earlier one as they
    /// were (and a failed viewer file, a complete recording).
    pub fn finish(mut self) -> Result<RecordingSummary, RecordError> {
        self.request_finish();
        let blueprint = blueprint_bytes(&self.path, &self.topics.watched);
        let totals = self.join().map_err(|e| self.write_failed(e))?;
        std::fs::rename(&self.part_path, &self.path).map_err(|e| {
            RecordError::io(format!("cannot rename {} to {}", self.part_path.display(), self.path.display()), e)
        })?;
        let bytes = std::fs::metadata(&self.path).map(|m| m.len()).unwrap_or(0);
        let layout = stage_layout(&self.path, &layout::RecordedTopics { events: totals.events > 0, ..self.topics.clone() })?;
        let (layout, blueprint) = commit_viewer_files(layout, stage_blueprint(&self.path, &blueprint)?)?;
        Ok(RecordingSummary { path: self.path.clone(), bytes, totals, layout, blueprint })
    }

    /// A writer that failed (a full disk): one line naming the `.part`, the OS error, and
    /// how to rescue what was flushed before it.
    fn write_failed(&self, error: RecordError) -> RecordError {
        let reason = match &error {
            RecordError::Mcap(mcap::McapError::Io(source)) | RecordError::Io { source, .. } => source.to_string(),
            other => other.to_string(),
        };
        let part = self.part_path.display();
        RecordError::Config(format!("cannot write {part}: {reason}; it holds the flight up to its last flush: `skyfleet recover {part}` rescues it"))
    }

    /// Tells the writer that no frame follows: it writes what is queued, finishes the file
    /// and syncs it.
    fn request_finish(&mut self) {
        if !self.finish_requested {
            // A failed send means the writer already stopped: its result says why.
            let _ = self.sender.send(ToWriter::Finish, true);
            self.finish_requested = true;
        }
    }

    fn join(&mut self) -> Result<WriterTotals, RecordError> {
        self.request_finish();
        match self.thread.take() {
            Some(thread) => thread.join().map_err(|_| RecordError::WriterPanicked)?,
            None => Err(RecordError::Config("the recording is already finished".into())),
        }
    }
}

impl Drop for RecordingHandle {
    /// A handle dropped without `finish` still completes the file, but leaves it as `.part`.
    fn drop(&mut self) {
        if self.thread.is_some() {
            let _ = self.join();
        }
    }
}

/// Writes the Foxglove layout and the Rerun blueprint of the finished recording `path`
/// holding `topics` beside it; returns their paths.
fn write_viewer_files(path: &Path, topics: &layout::RecordedTopics) -> Result<(PathBuf, PathBuf), RecordError> {
    let layout = stage_layout(path, topics)?;
    commit_viewer_files(layout, stage_blueprint(path, &blueprint_bytes(path, &topics.watched))?)
}

/// The Foxglove layout of recording `path` holding `topics`, staged beside it.
fn stage_layout(path: &Path, topics: &layout::RecordedTopics) -> Result<Staged, RecordError> {
    let layout = layout_path(path);
    let text = serde_json::to_string_pretty(&layout::foxglove_layout(topics)).map_err(|e| RecordError::Config(format!("{}: {e}", layout.display())))?;
    stage(&layout, (text + "\n").as_bytes())
}

/// The Rerun blueprint of recording `path` watching `watched`.
fn blueprint_bytes(path: &Path, watched: &[u32]) -> Vec<u8> {
    blueprint::encode_blueprint(&blueprint::application_id_for(path), watched, &blueprint::BlueprintOptions::default())
}

/// The blueprint `bytes` of recording `path`, staged beside it.
fn stage_blueprint(path: &Path, bytes: &[u8]) -> Result<Staged, RecordError> {
    stage(&blueprint::blueprint_path_for(path), bytes)
}

/// Renames the staged layout and blueprint into place; returns their paths.
fn commit_viewer_files(layout: Staged, blueprint: Staged) -> Result<(PathBuf, PathBuf), RecordError> {
    let paths = (layout.path().to_path_buf(), blueprint.path().to_path_buf());
    for staged in [layout, blueprint] {
        staged.commit()?;
    }
    Ok(paths)
}

/// `bytes` written and synced under the temporary name of `path` ([`crate::whole_file::stage`]).
fn stage(path: &Path, bytes: &[u8]) -> Result<Staged, RecordError> {
    Ok(crate::whole_file::stage(path, bytes)?)
}

/// Writes a small file whole ([`crate::whole_file::write_whole`]: a temporary sibling,
/// synced, then renamed over `path`), so a reader never sees half of it.
pub(crate) fn write_whole(path: &Path, bytes: &[u8]) -> Result<(), RecordError> {
    Ok(crate::whole_file::write_whole(path, bytes)?)
}

/// Refuses bytes that do not start with MCAP's magic: what `inspect` and `recover` are given
/// must be a recording, even a damaged one, not any file.
pub(crate) fn check_is_mcap(path: &Path, bytes: &[u8]) -> Result<(), RecordError> {
    if bytes.starts_with(mcap::MAGIC) {
        Ok(())
    } else {
        Err(RecordError::Config(format!("{}: not an MCAP file (it does not start with the MCAP magic bytes)", path.display())))
    }
}
