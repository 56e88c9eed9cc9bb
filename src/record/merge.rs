//! The watch recording of a study flown in shards: the shards' `watch.mcap` files combined
//! into the file one process flying the whole study writes, byte for byte.
//!
//! Every shard records the study's whole watch list under sample indices
//! ([`super::RecordedIds`]), so the shards' files have the same header, metadata,
//! attachments and channels, and each holds its own samples' messages. The writer gives each
//! message the publish time of the engine tick whose frame carried it, so the messages of one
//! tick are told apart; replaying them tick by tick in the order a one-process writer writes
//! them (the watch list's channels in order, then the events by sample) with a flush at the
//! same flush ticks gives the same chunks, sequence numbers, indexes and summary.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use mcap::read::MessageStream;
use prost::Message;

use super::schema::Event;
use super::{Attachment, RecordError, RecordingConfig, RecordingSummary, geo, layout, topics, writer};
use crate::model::input_file::{MAX_RECORDING_BYTES, read_bytes};

/// One message as read from a shard's recording.
struct Read {
    topic: String,
    log_time_ns: u64,
    data: Vec<u8>,
}

/// A tick's messages from every shard: the watch list's, and the events (each its `/events`
/// message and its `/log` line) with the sample they are of.
#[derive(Default)]
struct Tick {
    watch: Vec<(u16, Read)>,
    events: Vec<(u32, Read, Read)>,
}

/// A shard's finished recording, read whole.
struct Part {
    path: PathBuf,
    bytes: Vec<u8>,
    metadata: BTreeMap<String, String>,
}

impl Part {
    fn read(path: &Path) -> Result<Part, RecordError> {
        let bytes = read_bytes(path, MAX_RECORDING_BYTES).map_err(|e| RecordError::io(format!("cannot read {}", path.display()), e))?;
        super::check_is_mcap(path, &bytes)?;
        let unfinished = || RecordError::Config(format!("{}: not a finished recording (no summary): `skyfleet recover` it first", path.display()));
        let summary = mcap::read::Summary::read(&bytes)?.ok_or_else(unfinished)?;
        let index = summary.metadata_indexes.iter().find(|m| m.name == topics::METADATA_NAME).ok_or_else(unfinished)?;
        let metadata = mcap::read::metadata(&bytes, index)?.metadata;
        Ok(Part { path: path.to_path_buf(), bytes, metadata })
    }

    fn value(&self, key: &str) -> Result<&str, RecordError> {
        self.metadata.get(key).map(String::as_str).ok_or_else(|| RecordError::Config(format!("{}: no `{key}` in its metadata: not a skyfleet study recording", self.path.display())))
    }

    fn number(&self, key: &str) -> Result<f64, RecordError> {
        let text = self.value(key)?;
        text.parse().map_err(|_| RecordError::Config(format!("{}: metadata `{key}` = {text:?} is not a number", self.path.display())))
    }

    /// The recording's configuration, as its metadata and first message say.
    fn config(&self, out: &Path) -> Result<RecordingConfig, RecordError> {
        let mut config = RecordingConfig::new(out);
        config.start_epoch_ns = self.start_epoch_ns()?;
        config.fleet_rate_hz = self.number("fleet_rate_hz")?;
        config.watch_rate_hz = self.number("watch_rate_hz")?;
        config.pose_rate_hz = self.metadata.contains_key("pose_rate_hz").then(|| self.number("pose_rate_hz")).transpose()?;
        config.flush_interval_s = self.number("flush_interval_s")?;
        config.origin_latitude_deg = self.number("origin_latitude_deg")?;
        config.origin_longitude_deg = self.number("origin_longitude_deg")?;
        let watch = self.value("watch_list")?;
        config.watch_list = watch.split(',').filter(|id| !id.is_empty()).map(str::parse).collect::<Result<_, _>>().map_err(|_| RecordError::Config(format!("{}: metadata watch_list = {watch:?} is not a list of ids", self.path.display())))?;
        config.metadata = self.metadata.clone();
        let summary = mcap::read::Summary::read(&self.bytes)?.unwrap_or_default();
        for index in &summary.attachment_indexes {
            let attachment = mcap::read::attachment(&self.bytes, index)?;
            config.attachments.push(Attachment { name: attachment.name, media_type: attachment.media_type, data: attachment.data.into_owned() });
        }
        Ok(config)
    }

    /// The log time of the opening `/log` line: the start epoch, to the nanosecond (the
    /// metadata's `start_epoch` is rounded to milliseconds).
    fn start_epoch_ns(&self) -> Result<u64, RecordError> {
        for message in MessageStream::new(&self.bytes)? {
            let message = message?;
            if message.channel.topic == topics::LOG && message.sequence == 0 {
                return Ok(message.log_time);
            }
        }
        Err(RecordError::Config(format!("{}: no opening /log line: not a skyfleet recording", self.path.display())))
    }

    /// Every message but the opening `/log` line (the merged writer writes its own), in order.
    fn messages(&self) -> Result<Vec<(u64, Read)>, RecordError> {
        let mut messages = Vec::new();
        for message in MessageStream::new(&self.bytes)? {
            let message = message?;
            if message.channel.topic == topics::LOG && message.sequence == 0 {
                continue;
            }
            messages.push((message.publish_time, Read { topic: message.channel.topic.clone(), log_time_ns: message.log_time, data: message.data.into_owned() }));
        }
        Ok(messages)
    }
}

/// Combines the watch recordings of a study's shards (`parts`, each a finished
/// `watch.mcap` written with [`super::RecordedIds`]) into `out` (written as `out.part`, then
/// renamed, with the viewers' files beside it): the file one process flying the whole study
/// writes. The parts must be one study's: their metadata must be equal.
pub fn merge_recordings(parts: &[PathBuf], out: &Path) -> Result<RecordingSummary, RecordError> {
    let parts = parts.iter().map(|path| Part::read(path)).collect::<Result<Vec<_>, _>>()?;
    let first = parts.first().ok_or_else(|| RecordError::Config("no recording to merge".into()))?;
    if let Some(other) = parts.iter().find(|part| part.metadata != first.metadata) {
        let key = first.metadata.keys().chain(other.metadata.keys()).find(|key| first.metadata.get(*key) != other.metadata.get(*key)).cloned().unwrap_or_default();
        return Err(RecordError::Config(format!(
            "{} and {} are not recordings of one study (their metadata `{key}` differ)",
            first.path.display(),
            other.path.display()
        )));
    }
    let config = first.config(out)?;
    let plan = config.plan(first.number("dt_s")?)?;
    let dt_ns = first.number("dt_s")? * 1e9;
    let origin = geo::GeoOrigin::new(config.origin_latitude_deg, config.origin_longitude_deg)
        .ok_or_else(|| RecordError::Config(format!("{}: origin out of range", first.path.display())))?;
    let part_path = super::part_path(out);
    let file = std::fs::File::create(&part_path).map_err(|e| RecordError::io(format!("cannot create {}", part_path.display()), e))?;
    let mut writer = writer::open(file, &config, origin, config.metadata.clone())?;
    let ticks = ticks(&parts, &writer)?;
    // The opening line is written before tick 0: a flush tick between the last tick written
    // and the next closes the chunk, as it did in the one-process run.
    let mut last_step = 0;
    let mut events = false;
    for (publish_time_ns, tick) in ticks {
        let step = ((publish_time_ns.saturating_sub(config.start_epoch_ns)) as f64 / dt_ns).round() as u64;
        if (last_step..step).any(|k| plan.is_flush_tick(k)) {
            writer.flush()?;
        }
        for (channel, message) in tick.watch {
            writer.write_encoded(channel, message.log_time_ns, publish_time_ns, &message.data)?;
        }
        for (_, event, line) in tick.events {
            for message in [event, line] {
                let channel = channel(&writer, &message.topic)?;
                writer.write_encoded(channel, message.log_time_ns, publish_time_ns, &message.data)?;
            }
            events = true;
        }
        last_step = step;
    }
    let totals = writer.finish()?;
    std::fs::rename(&part_path, out).map_err(|e| RecordError::io(format!("cannot rename {} to {}", part_path.display(), out.display()), e))?;
    let bytes = std::fs::metadata(out).map(|m| m.len()).unwrap_or(0);
    let aircraft = first.number("aircraft")? as usize;
    let watched = if config.watch_rate_hz > 0.0 { config.watch_list.clone() } else { Vec::new() };
    let topics = layout::RecordedTopics { watched, fleet: config.fleet_rate_hz > 0.0, fleet_size: aircraft, events };
    let (layout, blueprint) = super::write_viewer_files(out, &topics)?;
    Ok(RecordingSummary { path: out.to_path_buf(), bytes, totals, layout, blueprint })
}

/// The merged writer's channel of `topic`.
fn channel(writer: &writer::RecordWriter, topic: &str) -> Result<u16, RecordError> {
    writer.channel(topic).ok_or_else(|| RecordError::Config(format!("topic {topic} is not one of the study recording's channels")))
}

/// Every part's messages by tick (publish time), in the one-process writer's order: the watch
/// list's messages by channel (slot, then fix, transform, state), then the events by sample.
fn ticks(parts: &[Part], writer: &writer::RecordWriter) -> Result<BTreeMap<u64, Tick>, RecordError> {
    let mut ticks: BTreeMap<u64, Tick> = BTreeMap::new();
    for part in parts {
        let mut messages = part.messages()?.into_iter();
        while let Some((publish_time_ns, message)) = messages.next() {
            let tick = ticks.entry(publish_time_ns).or_default();
            if message.topic == topics::EVENTS {
                let sample = Event::decode(message.data.as_slice()).map_err(|e| RecordError::Config(format!("{}: an undecodable event: {e}", part.path.display())))?.id;
                let line = match messages.next() {
                    Some((_, line)) if line.topic == topics::LOG => line,
                    _ => return Err(RecordError::Config(format!("{}: an event without its /log line", part.path.display()))),
                };
                tick.events.push((sample, message, line));
            } else if message.topic.starts_with("/aircraft/") {
                tick.watch.push((channel(writer, &message.topic)?, message));
            } else {
                return Err(RecordError::Config(format!("{}: a message on {}, which a study recording does not have", part.path.display(), message.topic)));
            }
        }
    }
    for tick in ticks.values_mut() {
        tick.watch.sort_by_key(|(channel, _)| *channel);
        tick.events.sort_by_key(|(sample, ..)| *sample);
    }
    Ok(ticks)
}
