//! What a recording holds: topics with schemas and message counts, time range, metadata,
//! attachments and the events summary. Reads linearly, so it also works on a `.part` file
//! from an interrupted run (up to its last complete chunk).

use std::collections::{BTreeMap, HashMap};
use std::path::Path;

use mcap::read::{ChunkFlattener, Options};
use mcap::records::Record;
use prost::Message;

use super::schema::Event;
use super::{RecordError, topics};

/// One topic of a recording.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct TopicStats {
    pub topic: String,
    pub schema: String,
    pub encoding: String,
    pub messages: u64,
}

/// Events of one kind.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct EventStats {
    pub count: u64,
    /// The first few aircraft ids, in log order.
    pub first_aircraft: Vec<u32>,
    pub first_time_s: f64,
}

/// Aircraft ids listed per event kind.
const EVENT_IDS_SHOWN: usize = 8;

/// A recording's contents.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Inspection {
    /// The file ends with its summary and footer (finished cleanly).
    pub complete: bool,
    /// Why reading stopped early, for a damaged or truncated file.
    pub stopped_by: Option<String>,
    pub messages: u64,
    pub chunks: u64,
    pub first_log_time_ns: Option<u64>,
    pub last_log_time_ns: Option<u64>,
    pub topics: Vec<TopicStats>,
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// (name, media type, bytes).
    pub attachments: Vec<(String, String, usize)>,
    pub events: BTreeMap<String, EventStats>,
    pub undecodable_events: u64,
}

/// Inspects the file at `path`, read in pieces (`record::stream`): a recording of any size
/// in bounded memory.
pub fn inspect_file(path: &Path) -> Result<Inspection, RecordError> {
    let mut inspection = Inspection { complete: super::stream::has_summary(path), ..Default::default() };
    let (mut schemas, mut channel_topic) = (HashMap::new(), HashMap::new());
    inspection.stopped_by = super::stream::for_each_record(path, |record| {
        inspection.add(record, &mut schemas, &mut channel_topic);
        Ok(())
    })?;
    inspection.chunks = super::stream::count_chunks(path);
    inspection.topics.sort_by(|a, b| a.topic.cmp(&b.topic));
    Ok(inspection)
}

/// Inspects an MCAP file in memory.
pub fn inspect_bytes(bytes: &[u8]) -> Result<Inspection, RecordError> {
    let mut inspection = Inspection { complete: mcap::read::Summary::read(bytes).ok().flatten().is_some(), ..Default::default() };
    let mut schemas: HashMap<u16, String> = HashMap::new();
    let mut channel_topic: HashMap<u16, usize> = HashMap::new();
    let records = ChunkFlattener::new_with_options(bytes, Options::IgnoreEndMagic.into())?;
    for record in records {
        match record {
            Ok(Record::DataEnd(_)) => break,
            Ok(record) => inspection.add(record, &mut schemas, &mut channel_topic),
            Err(error) => {
                inspection.stopped_by = Some(error.to_string());
                break;
            }
        }
    }
    inspection.chunks = count_chunks(bytes);
    inspection.topics.sort_by(|a, b| a.topic.cmp(&b.topic));
    Ok(inspection)
}

impl Inspection {
    fn add(&mut self, record: Record<'_>, schemas: &mut HashMap<u16, String>, channel_topic: &mut HashMap<u16, usize>) {
        match record {
            Record::Schema { header, .. } => {
                schemas.insert(header.id, header.name);
            }
            Record::Channel(channel) => {
                let schema = schemas.get(&channel.schema_id).cloned().unwrap_or_default();
                channel_topic.insert(channel.id, self.topics.len());
                let encoding = channel.message_encoding;
                self.topics.push(TopicStats { topic: channel.topic, schema, encoding, messages: 0 });
            }
            Record::Message { header, data } => {
                let Some(&index) = channel_topic.get(&header.channel_id) else { return };
                self.topics[index].messages += 1;
                self.messages += 1;
                self.first_log_time_ns = Some(self.first_log_time_ns.map_or(header.log_time, |t| t.min(header.log_time)));
                self.last_log_time_ns = Some(self.last_log_time_ns.map_or(header.log_time, |t| t.max(header.log_time)));
                if self.topics[index].topic == topics::EVENTS {
                    self.add_event(&data);
                }
            }
            Record::Metadata(metadata) => {
                self.metadata.insert(metadata.name, metadata.metadata);
            }
            Record::Attachment { header, data, .. } => {
                self.attachments.push((header.name, header.media_type, data.len()));
            }
            _ => {}
        }
    }

    fn add_event(&mut self, data: &[u8]) {
        let Ok(event) = Event::decode(data) else {
            self.undecodable_events += 1;
            return;
        };
        let stats = self.events.entry(event.kind).or_insert_with(|| EventStats { first_time_s: event.time_s, ..Default::default() });
        stats.count += 1;
        if stats.first_aircraft.len() < EVENT_IDS_SHOWN {
            stats.first_aircraft.push(event.id);
        }
    }

    /// Simulated duration covered by the messages, s.
    pub fn duration_s(&self) -> f64 {
        match (self.first_log_time_ns, self.last_log_time_ns) {
            (Some(first), Some(last)) => (last - first) as f64 * 1e-9,
            _ => 0.0,
        }
    }
}

/// Chunk records in the data section (a raw scan; chunks are not decompressed).
fn count_chunks(bytes: &[u8]) -> u64 {
    let Ok(reader) = mcap::read::LinearReader::new_with_options(bytes, Options::IgnoreEndMagic.into()) else { return 0 };
    reader.take_while(Result::is_ok).filter(|r| matches!(r, Ok(Record::Chunk { .. }))).count() as u64
}
