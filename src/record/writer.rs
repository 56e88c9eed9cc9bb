//! The writer thread: turns [`Frame`]s into protobuf messages on MCAP channels, with zstd
//! chunks, and flushes when the simulation says so. All the recording's I/O and compression
//! happen here, never on simulation threads.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::sync::mpsc::SyncSender;

use foxglove::Encode;
use foxglove::messages::{
    Color, FrameTransform, LocationFix, Log, PosesInFrame, Quaternion, Timestamp, Vector3, log::Level,
};
use mcap::records::MessageHeader;
use mcap::{Compression, WriteOptions};

use super::geo::{GeoOrigin, attitude_enu, velocity_enu_mps};
use super::handover::{FrameReceiver, ToWriter};
use super::schema::{AircraftState, Event, FleetState, SkyfleetMessage};
use super::snapshot::{Frame, WatchSample};
use super::{RecordError, RecordingConfig, topics, wire};
use crate::systems::{EventKind, FleetEvent};

/// Target uncompressed chunk size (chunks also close at every flush).
pub const CHUNK_SIZE_BYTES: u64 = 2 * 1024 * 1024;
/// zstd level, chosen by measurement (`bench --aircraft 1000 --steps 3000 --record F
/// --threads 2`, 11 interleaved rounds, docs/recording.md): a negative ("fast") level -3
/// takes a quarter less writer CPU than level 1 (0.085 against 0.116 s) for 12 % more bytes
/// (80.5 against 71.6 per aircraft-sample); -5 saved no more bytes or CPU, and level 3 (the
/// codec's default) costs about twice the CPU of level 1 for a few percent of size.
pub const ZSTD_LEVEL: i32 = -3;

pub(crate) type McapFile = mcap::Writer<BufWriter<File>>;

/// The three channels of one watched aircraft, with its reused foxglove messages.
struct WatchChannels {
    fix: u16,
    transform: u16,
    state: u16,
    fix_message: LocationFix,
    transform_message: FrameTransform,
}

/// Channel ids of a recording; their number does not depend on the fleet size.
struct Channels {
    fleet_state: u16,
    fleet_poses: u16,
    events: u16,
    log: u16,
    watch: Vec<WatchChannels>,
    /// Every channel's id by topic.
    by_topic: BTreeMap<String, u16>,
}

/// Counts the writer keeps for the summary.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WriterTotals {
    pub messages: u64,
    pub fleet_samples: u64,
    /// Aircraft entries in fleet snapshots plus watch-list samples.
    pub aircraft_samples: u64,
    pub watch_samples: u64,
    pub events: u64,
    pub flushes: u64,
    pub first_log_time_ns: Option<u64>,
    pub last_log_time_ns: Option<u64>,
    /// CPU time of the writer thread until the file was finished, s (Linux; 0 elsewhere).
    pub cpu_s: f64,
}

/// CPU time of the calling thread so far, s (Linux `/proc/thread-self/schedstat`; 0 elsewhere).
pub fn thread_cpu_s() -> f64 {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").unwrap_or_default();
    text.split_whitespace().next().and_then(|ns| ns.parse::<f64>().ok()).map_or(0.0, |ns| ns * 1e-9)
}

/// The open file, with what every message write needs.
struct Sink {
    mcap: McapFile,
    /// Next sequence number per channel id.
    sequences: Vec<u32>,
    /// Reused encoding buffer.
    buffer: Vec<u8>,
    totals: WriterTotals,
    /// The file again (a second descriptor), to start writing each flushed part to disk.
    writeback: Option<File>,
}

/// The open recording and the reusable messages of the writer thread.
pub(crate) struct RecordWriter {
    sink: Sink,
    channels: Channels,
    start_epoch_ns: u64,
    origin: GeoOrigin,
}

/// Opens the MCAP writer on `file`: header, the metadata record and the attachments (before
/// the first chunk, so a truncated file keeps them), then the schemas and channels, which
/// open the first chunk. In that order every chunk holds messages: a metadata record written
/// after the channels would close a chunk of schemas and channels alone, which Foxglove's
/// indexed reader refuses ("Chunks without message indexes") and reads as starting at 1970.
pub(crate) fn open(
    file: File,
    config: &RecordingConfig,
    origin: GeoOrigin,
    metadata: BTreeMap<String, String>,
) -> Result<RecordWriter, RecordError> {
    let options = WriteOptions::new()
        .compression(Some(Compression::Zstd))
        .chunk_size(Some(CHUNK_SIZE_BYTES))
        .compression_level(zstd_level_option(ZSTD_LEVEL))
        .compression_threads(0);
    let writeback = file.try_clone().ok();
    let mut mcap = options.create(BufWriter::with_capacity(1 << 20, file))?;
    // The rate the poses are drawn at (absent in files of older versions, which `merge` reads).
    let pose_rate_hz = metadata.get("pose_rate_hz").cloned();
    mcap.write_metadata(&mcap::records::Metadata { name: topics::METADATA_NAME.to_string(), metadata })?;
    for attachment in &config.attachments {
        mcap.attach(&mcap::Attachment {
            log_time: config.start_epoch_ns,
            create_time: config.start_epoch_ns,
            name: attachment.name.clone(),
            media_type: attachment.media_type.clone(),
            data: std::borrow::Cow::Borrowed(&attachment.data),
        })?;
    }
    let channels = add_channels(&mut mcap, &config.watch_list)?;
    let max_channel = channels.watch.iter().map(|w| w.state.max(w.fix).max(w.transform)).max().unwrap_or(channels.log);
    let mut sink = Sink {
        mcap,
        sequences: vec![0; max_channel as usize + 1],
        buffer: Vec::with_capacity(1 << 16),
        totals: WriterTotals::default(),
        writeback,
    };
    sink.write(channels.log, config.start_epoch_ns, config.start_epoch_ns, &opening_log(config, pose_rate_hz))?;
    Ok(RecordWriter {
        sink,
        channels,
        start_epoch_ns: config.start_epoch_ns,
        origin,
    })
}

fn add_channels(mcap: &mut McapFile, watch_list: &[u32]) -> Result<Channels, RecordError> {
    let fleet_state = add_skyfleet_channel::<FleetState>(mcap, topics::FLEET_STATE)?;
    let fleet_poses = add_foxglove_channel::<PosesInFrame>(mcap, topics::FLEET_POSES)?;
    let events = add_skyfleet_channel::<Event>(mcap, topics::EVENTS)?;
    let log = add_foxglove_channel::<Log>(mcap, topics::LOG)?;
    let mut watch: Vec<WatchChannels> = Vec::with_capacity(watch_list.len());
    for (slot, &id) in watch_list.iter().enumerate() {
        let fix_message = LocationFix {
            frame_id: topics::aircraft_frame(id),
            color: Some(palette_color(slot)),
            ..Default::default()
        };
        let transform_message = FrameTransform {
            parent_frame_id: topics::LOCAL_FRAME.to_string(),
            child_frame_id: topics::aircraft_frame(id),
            ..Default::default()
        };
        watch.push(WatchChannels {
            fix: add_foxglove_channel::<LocationFix>(mcap, &topics::watch(id, topics::FIX))?,
            transform: add_foxglove_channel::<FrameTransform>(mcap, &topics::watch(id, topics::TRANSFORM))?,
            state: add_skyfleet_channel::<AircraftState>(mcap, &topics::watch(id, topics::STATE))?,
            fix_message,
            transform_message,
        });
    }
    let mut by_topic: BTreeMap<String, u16> = [(topics::FLEET_STATE, fleet_state), (topics::FLEET_POSES, fleet_poses), (topics::EVENTS, events), (topics::LOG, log)]
        .map(|(topic, id)| (topic.to_string(), id))
        .into();
    for (channels, &id) in watch.iter().zip(watch_list) {
        for (leaf, channel) in [(topics::FIX, channels.fix), (topics::TRANSFORM, channels.transform), (topics::STATE, channels.state)] {
            by_topic.insert(topics::watch(id, leaf), channel);
        }
    }
    Ok(Channels { fleet_state, fleet_poses, events, log, watch, by_topic })
}

fn add_skyfleet_channel<M: SkyfleetMessage>(mcap: &mut McapFile, topic: &str) -> Result<u16, RecordError> {
    let schema = mcap.add_schema(&M::full_name(), "protobuf", &M::descriptor_set())?;
    Ok(mcap.add_channel(schema, topic, "protobuf", &BTreeMap::new())?)
}

fn add_foxglove_channel<M: Encode>(mcap: &mut McapFile, topic: &str) -> Result<u16, RecordError> {
    let schema = M::get_schema().ok_or_else(|| RecordError::Config(format!("no schema for {topic}")))?;
    let schema_id = mcap.add_schema(&schema.name, &schema.encoding, &schema.data)?;
    Ok(mcap.add_channel(schema_id, topic, &M::get_message_encoding(), &BTreeMap::new())?)
}

/// The recording's first message, on `/log` at t = 0: what was flown, so the log is never
/// empty and a viewer's log panel says what the file is (and why the fleet's 3D view
/// moves less often than its snapshot).
fn opening_log(config: &RecordingConfig, pose_rate_hz: Option<String>) -> Log {
    let scene = config.metadata.get("scene").map_or(String::new(), |scene| format!(" of {scene}"));
    let poses = match pose_rate_hz.as_deref() {
        _ if config.fleet_rate_hz <= 0.0 => String::new(),
        Some("0") => " (not drawn in 3D)".to_string(),
        Some(rate) => format!(" (in 3D at {rate} Hz)"),
        None => String::new(),
    };
    let message = format!(
        "skyfleet {} recording{scene}: watch list of {} aircraft at {} Hz, fleet at {} Hz{poses}",
        env!("CARGO_PKG_VERSION"),
        config.watch_list.len(),
        config.watch_rate_hz,
        config.fleet_rate_hz
    );
    Log {
        timestamp: Some(timestamp(config.start_epoch_ns)),
        level: Level::Info as i32,
        message,
        name: topics::METADATA_NAME.to_string(),
        file: String::new(),
        line: 0,
    }
}

/// Distinct colours for the watch list (Okabe–Ito palette, colour-blind safe), cycling.
fn palette_color(slot: usize) -> Color {
    const PALETTE: [[f64; 3]; 8] = [
        [0.902, 0.624, 0.0],
        [0.337, 0.706, 0.914],
        [0.0, 0.620, 0.451],
        [0.941, 0.894, 0.259],
        [0.0, 0.447, 0.698],
        [0.835, 0.369, 0.0],
        [0.800, 0.475, 0.655],
        [0.6, 0.6, 0.6],
    ];
    let [r, g, b] = PALETTE[slot % PALETTE.len()];
    Color { r, g, b, a: 1.0 }
}

/// The writer thread's loop: writes frames until `Finish` (or every sender is gone), sending
/// each frame back for reuse, then finishes the file. Returns the totals.
pub(crate) fn run(
    mut writer: RecordWriter,
    frames: FrameReceiver,
    recycle: SyncSender<Box<Frame>>,
) -> Result<WriterTotals, RecordError> {
    for message in frames {
        match message {
            ToWriter::Frame(frame) => {
                writer.write_frame(&frame)?;
                // Full or gone: the simulation allocates a fresh frame instead.
                let _ = recycle.try_send(frame);
            }
            ToWriter::Finish => break,
        }
    }
    let mut totals = writer.finish()?;
    totals.cpu_s = thread_cpu_s();
    Ok(totals)
}

impl RecordWriter {
    /// Writes a frame's messages, each with the publish time of its tick t_k (an event's log
    /// time is when it happened, within the step from t_k): [`super::merge`] tells the
    /// frames of a recording apart by it.
    fn write_frame(&mut self, frame: &Frame) -> Result<(), RecordError> {
        let log_time_ns = self.log_time_ns(frame.time_s);
        if frame.has_fleet {
            self.write_fleet(&frame.fleet, frame.has_poses, log_time_ns)?;
        }
        for sample in &frame.watch {
            self.write_watch(sample, log_time_ns)?;
        }
        for event in &frame.events {
            self.write_event(event, log_time_ns)?;
        }
        if frame.flush {
            self.sink.flush()?;
        }
        Ok(())
    }

    /// The channel of `topic`, if the recording has it.
    pub(crate) fn channel(&self, topic: &str) -> Option<u16> {
        self.channels.by_topic.get(topic).copied()
    }

    /// Writes an encoded message as it is (merging recordings).
    pub(crate) fn write_encoded(&mut self, channel: u16, log_time_ns: u64, publish_time_ns: u64, data: &[u8]) -> Result<(), RecordError> {
        self.sink.write_bytes(channel, log_time_ns, publish_time_ns, data)
    }

    /// Closes the open chunk and flushes, as at a flush tick.
    pub(crate) fn flush(&mut self) -> Result<(), RecordError> {
        self.sink.flush()
    }

    /// Log time of simulated instant t: the start epoch plus t, ns.
    fn log_time_ns(&self, time_s: f64) -> u64 {
        self.start_epoch_ns.saturating_add((time_s.max(0.0) * 1e9).round() as u64)
    }

    /// The fleet snapshot on `/fleet/state`, and drawn on `/fleet/poses` if `with_poses`.
    fn write_fleet(&mut self, fleet: &FleetState, with_poses: bool, log_time_ns: u64) -> Result<(), RecordError> {
        self.sink.write_with(self.channels.fleet_state, log_time_ns, log_time_ns, |buffer| wire::put_fleet_state(buffer, fleet))?;
        if with_poses {
            let stamp = timestamp(log_time_ns);
            let stamp = (stamp.sec(), stamp.nsec());
            self.sink.write_with(self.channels.fleet_poses, log_time_ns, log_time_ns, |buffer| {
                wire::put_fleet_poses(buffer, fleet, stamp, topics::LOCAL_FRAME)
            })?;
        }
        self.sink.totals.fleet_samples += 1;
        self.sink.totals.aircraft_samples += fleet.len() as u64;
        Ok(())
    }

    fn write_watch(&mut self, sample: &WatchSample, log_time_ns: u64) -> Result<(), RecordError> {
        let Some(channels) = self.channels.watch.get_mut(sample.slot as usize) else {
            return Ok(());
        };
        let stamp = timestamp(log_time_ns);
        update_location_fix(&mut channels.fix_message, &sample.state, &self.origin, stamp);
        update_frame_transform(&mut channels.transform_message, &sample.state, stamp);
        self.sink.write(channels.fix, log_time_ns, log_time_ns, &channels.fix_message)?;
        self.sink.write(channels.transform, log_time_ns, log_time_ns, &channels.transform_message)?;
        self.sink.write(channels.state, log_time_ns, log_time_ns, &sample.state)?;
        self.sink.totals.watch_samples += 1;
        self.sink.totals.aircraft_samples += 1;
        Ok(())
    }

    fn write_event(&mut self, event: &FleetEvent, publish_time_ns: u64) -> Result<(), RecordError> {
        let log_time_ns = self.log_time_ns(event.time_s);
        let message = event_message(event);
        let log = Log {
            timestamp: Some(timestamp(log_time_ns)),
            level: event_level(event.kind) as i32,
            message: describe_event(event),
            name: topics::aircraft_frame(event.aircraft.0),
            file: String::new(),
            line: 0,
        };
        self.sink.write(self.channels.events, log_time_ns, publish_time_ns, &message)?;
        self.sink.write(self.channels.log, log_time_ns, publish_time_ns, &log)?;
        self.sink.totals.events += 1;
        Ok(())
    }

    /// Summary section and footer, then the OS buffers to disk.
    pub(crate) fn finish(self) -> Result<WriterTotals, RecordError> {
        self.sink.finish()
    }
}

impl Sink {
    /// Encodes `message` into the reused buffer and writes it on `channel`.
    fn write<M: prost::Message>(&mut self, channel: u16, log_time_ns: u64, publish_time_ns: u64, message: &M) -> Result<(), RecordError> {
        let mut buffer = std::mem::take(&mut self.buffer);
        buffer.clear();
        message.encode(&mut buffer).map_err(|e| RecordError::Config(format!("protobuf encoding: {e}")))?;
        let written = self.write_bytes(channel, log_time_ns, publish_time_ns, &buffer);
        self.buffer = buffer;
        written
    }

    /// Writes the message that `encode` appends to the (cleared) reused buffer on `channel`.
    fn write_with(&mut self, channel: u16, log_time_ns: u64, publish_time_ns: u64, encode: impl FnOnce(&mut Vec<u8>)) -> Result<(), RecordError> {
        let mut buffer = std::mem::take(&mut self.buffer);
        buffer.clear();
        encode(&mut buffer);
        let written = self.write_bytes(channel, log_time_ns, publish_time_ns, &buffer);
        self.buffer = buffer;
        written
    }

    /// Writes encoded bytes on `channel` with its next sequence number.
    fn write_bytes(&mut self, channel: u16, log_time_ns: u64, publish_time_ns: u64, data: &[u8]) -> Result<(), RecordError> {
        let sequence = self.sequences.get_mut(channel as usize).ok_or_else(|| RecordError::Config(format!("no channel {channel}")))?;
        let header = MessageHeader { channel_id: channel, sequence: *sequence, log_time: log_time_ns, publish_time: publish_time_ns };
        *sequence = sequence.wrapping_add(1);
        self.mcap.write_to_known_channel(&header, data)?;
        self.totals.messages += 1;
        self.totals.first_log_time_ns.get_or_insert(log_time_ns);
        self.totals.last_log_time_ns = Some(self.totals.last_log_time_ns.map_or(log_time_ns, |t| t.max(log_time_ns)));
        Ok(())
    }

    /// Closes the open chunk, hands the file's bytes to the OS and starts writing them to disk.
    fn flush(&mut self) -> Result<(), RecordError> {
        self.mcap.flush()?;
        self.totals.flushes += 1;
        if let Some(file) = &self.writeback {
            start_writeback(file);
        }
        Ok(())
    }

    fn finish(mut self) -> Result<WriterTotals, RecordError> {
        self.mcap.finish()?;
        let file = self.mcap.into_inner().into_inner().map_err(|e| RecordError::io("flushing the recording", e.into_error()))?;
        file.sync_all().map_err(|e| RecordError::io("syncing the recording", e))?;
        Ok(self.totals)
    }
}

/// Starts writing the file's dirty pages to disk without waiting for them (Linux
/// `sync_file_range(SYNC_FILE_RANGE_WRITE)`; elsewhere nothing): called at every flush, it
/// leaves the final `fsync` little to write (8-10 ms -> about 1 ms for the 24 MB of
/// `bench --record` here), and the disk holds the flight up to its last flush sooner.
/// Advisory: an error leaves the pages to the final `fsync`, which reports it.
fn start_writeback(file: &File) {
    #[cfg(target_os = "linux")]
    {
        use std::os::fd::AsRawFd;
        // SAFETY: the descriptor stays open for the call, which only reads it; offset 0 and
        // length 0 mean the whole file.
        unsafe { libc::sync_file_range(file.as_raw_fd(), 0, 0, libc::SYNC_FILE_RANGE_WRITE) };
    }
    #[cfg(not(target_os = "linux"))]
    let _ = file;
}

/// `WriteOptions::compression_level` takes a `u32` and hands zstd `level as i32`, so a
/// negative level goes through as its two's complement.
fn zstd_level_option(level: i32) -> u32 {
    level as u32
}

/// foxglove timestamp of a log time (saturating past 2106).
fn timestamp(log_time_ns: u64) -> Timestamp {
    let sec = u32::try_from(log_time_ns / 1_000_000_000).unwrap_or(u32::MAX);
    Timestamp::new_checked(sec, (log_time_ns % 1_000_000_000) as u32).unwrap_or(Timestamp::MAX)
}

/// The aircraft's position on the map (latitude/longitude about the scene origin, WGS-84
/// height taken as h), heading clockwise from North (γ3) and ENU velocity.
fn update_location_fix(fix: &mut LocationFix, state: &AircraftState, origin: &GeoOrigin, stamp: Timestamp) {
    let (latitude, longitude) = origin.latitude_longitude_deg(state.east_m, state.north_m);
    let [x, y, z] = velocity_enu_mps(state.airspeed_mps, state.flight_path_rad, state.heading_rad);
    fix.timestamp = Some(stamp);
    fix.latitude = latitude;
    fix.longitude = longitude;
    fix.altitude = state.altitude_m;
    fix.heading = Some(state.heading_rad);
    fix.velocity = Some(Vector3 { x, y, z });
}

/// The aircraft's body frame in the local ENU frame (translation (e, n, h)).
fn update_frame_transform(transform: &mut FrameTransform, state: &AircraftState, stamp: Timestamp) {
    let [x, y, z, w] = attitude_enu(state.heading_rad, state.flight_path_rad, state.bank_rad, state.alpha_rad);
    transform.timestamp = Some(stamp);
    transform.translation = Some(Vector3 { x: state.east_m, y: state.north_m, z: state.altitude_m });
    transform.rotation = Some(Quaternion { x, y, z, w });
}

fn event_message(event: &FleetEvent) -> Event {
    Event {
        time_s: event.time_s,
        id: event.aircraft.0,
        kind: event.kind.name().to_string(),
        stops_aircraft: event.kind.stops_aircraft(),
        east_m: event.state.east_m,
        north_m: event.state.north_m,
        altitude_m: event.state.altitude_m,
        airspeed_mps: event.state.airspeed_mps,
    }
}

fn event_level(kind: EventKind) -> Level {
    match kind {
        EventKind::Diverged => Level::Error,
        EventKind::GroundContact | EventKind::LimitExceeded | EventKind::AboveCeiling | EventKind::AirspeedNotPositive => Level::Warning,
        _ => Level::Info,
    }
}

fn describe_event(event: &FleetEvent) -> String {
    format!(
        "aircraft {} {} at t = {:.3} s (e {:.0} m, n {:.0} m, h {:.0} m, V {:.1} m/s)",
        event.aircraft.0,
        event.kind.name(),
        event.time_s,
        event.state.east_m,
        event.state.north_m,
        event.state.altitude_m,
        event.state.airspeed_mps
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_opening_line_says_how_often_the_fleet_is_drawn() {
        let mut config = RecordingConfig::new("x.mcap");
        config.watch_list = vec![0, 1];
        let line = |config: &RecordingConfig, rate: Option<&str>| opening_log(config, rate.map(str::to_string)).message;
        assert!(line(&config, Some("2")).ends_with("watch list of 2 aircraft at 50 Hz, fleet at 10 Hz (in 3D at 2 Hz)"));
        assert!(line(&config, Some("0")).ends_with("fleet at 10 Hz (not drawn in 3D)"));
        assert!(line(&config, None).ends_with("fleet at 10 Hz"), "a file of an older version");
        config.fleet_rate_hz = 0.0;
        assert!(line(&config, Some("0")).ends_with("fleet at 0 Hz"), "a study's file: no fleet topic");
    }
}
