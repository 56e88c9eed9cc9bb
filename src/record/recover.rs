//! Recovering an interrupted recording: a killed writer loses its open chunk, but every chunk
//! flushed before is intact. A linear (non-seeking) scan reads the records in file order,
//! stops at the first damaged or missing record, and the records read are written to a new,
//! complete file (summary, indexes and footer) with the same schemas, channels, messages,
//! metadata and attachments.

use std::collections::HashMap;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use mcap::records::{MessageHeader, Record};
use mcap::{Compression, WriteOptions};

use super::RecordError;
use super::writer::CHUNK_SIZE_BYTES;

/// What a recovery found and wrote.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RecoveryReport {
    pub output: PathBuf,
    pub messages: u64,
    pub schemas: usize,
    pub channels: usize,
    pub metadata: usize,
    pub attachments: usize,
    pub first_log_time_ns: Option<u64>,
    pub last_log_time_ns: Option<u64>,
    /// Why the scan stopped before the end of a complete file (`None`: the input was complete).
    pub stopped_by: Option<String>,
}

/// Where `recover` writes by default: `NAME.mcap.part` → `NAME.mcap`, otherwise
/// `NAME.recovered.mcap`.
pub fn default_output(input: &Path) -> PathBuf {
    let text = input.to_string_lossy();
    match text.strip_suffix(".part") {
        Some(stem) => PathBuf::from(stem),
        None => input.with_extension("recovered.mcap"),
    }
}

/// Recovers `input` into `output` (written as `output.part`, then renamed).
pub fn recover(input: &Path, output: &Path) -> Result<RecoveryReport, RecordError> {
    if input == output {
        return Err(RecordError::Config("recover: the output must differ from the input".into()));
    }
    super::stream::open(input)?;
    // Not `output.part`: for `NAME.mcap.part` that is the input itself, read while writing.
    let part = crate::whole_file::temporary_path(output);
    let file = std::fs::File::create(&part).map_err(|e| RecordError::io(format!("cannot create {}", part.display()), e))?;
    let options =
        WriteOptions::new().compression(Some(Compression::Zstd)).chunk_size(Some(CHUNK_SIZE_BYTES)).compression_threads(0);
    let mut writer = options.create(BufWriter::new(file))?;
    let mut report = copy_records(input, &mut writer).map_err(|e| written_error(&part, e))?;
    writer.finish().map_err(|e| written_error(&part, e.into()))?;
    let file = writer.into_inner().into_inner().map_err(|e| RecordError::io(format!("cannot write {}", part.display()), e.into_error()))?;
    file.sync_all().map_err(|e| RecordError::io(format!("cannot write {}", part.display()), e))?;
    std::fs::rename(&part, output)
        .map_err(|e| RecordError::io(format!("cannot rename {} to {}", part.display(), output.display()), e))?;
    report.output = output.to_path_buf();
    Ok(report)
}

/// A failure while writing the recovered file: its path and the OS error (a full disk).
fn written_error(part: &Path, error: RecordError) -> RecordError {
    match error {
        RecordError::Mcap(mcap::McapError::Io(source)) => RecordError::io(format!("cannot write {}", part.display()), source),
        other => other,
    }
}

/// Old → new ids while copying.
#[derive(Default)]
struct IdMap {
    schemas: HashMap<u16, u16>,
    channels: HashMap<u16, u16>,
}

/// Copies every readable record of `bytes` into `writer`, up to the first error, in two
/// passes: the metadata and attachments first, then the schemas, channels and messages. A
/// metadata record or attachment closes the open chunk, so written in file order after the
/// channels of an older recording it would leave a chunk without messages, which strict
/// readers (Foxglove) refuse.
fn copy_records<W: std::io::Write + std::io::Seek>(input: &Path, writer: &mut mcap::Writer<W>) -> Result<RecoveryReport, RecordError> {
    let mut report = RecoveryReport::default();
    let mut ids = IdMap::default();
    for pass in [Pass::OutsideChunks, Pass::Chunked] {
        // The scan ends at the data end: the summary section repeats schemas and channels.
        let stopped_by = super::stream::for_each_record(input, |record| match pass.copies(&record) {
            true => copy_record(record, writer, &mut ids, &mut report),
            false => Ok(()),
        })?;
        report.stopped_by = stopped_by;
    }
    if report.stopped_by.is_none() && super::stream::footer(input).is_none() {
        report.stopped_by = Some("the file ends without a footer".into());
    }
    Ok(report)
}

/// Which records a pass of [`copy_records`] copies.
#[derive(Clone, Copy)]
enum Pass {
    /// Metadata and attachments: records written outside chunks.
    OutsideChunks,
    /// Everything else: schemas, channels and messages.
    Chunked,
}

impl Pass {
    fn copies(self, record: &Record<'_>) -> bool {
        let outside = matches!(record, Record::Metadata(_) | Record::Attachment { .. });
        outside == matches!(self, Pass::OutsideChunks)
    }
}

fn copy_record<W: std::io::Write + std::io::Seek>(
    record: Record<'_>,
    writer: &mut mcap::Writer<W>,
    ids: &mut IdMap,
    report: &mut RecoveryReport,
) -> Result<(), RecordError> {
    match record {
        Record::Schema { header, data } => {
            let id = writer.add_schema(&header.name, &header.encoding, &data)?;
            ids.schemas.insert(header.id, id);
            report.schemas += 1;
        }
        Record::Channel(channel) => {
            // Schema id 0 means "no schema"; an unknown one cannot be linked, so neither.
            let schema = ids.schemas.get(&channel.schema_id).copied().unwrap_or(0);
            let id = writer.add_channel(schema, &channel.topic, &channel.message_encoding, &channel.metadata)?;
            ids.channels.insert(channel.id, id);
            report.channels += 1;
        }
        Record::Message { header, data } => {
            let Some(&channel_id) = ids.channels.get(&header.channel_id) else { return Ok(()) };
            writer.write_to_known_channel(&MessageHeader { channel_id, ..header }, &data)?;
            report.messages += 1;
            report.first_log_time_ns.get_or_insert(header.log_time);
            report.last_log_time_ns = Some(report.last_log_time_ns.map_or(header.log_time, |t| t.max(header.log_time)));
        }
        Record::Metadata(metadata) => {
            writer.write_metadata(&metadata)?;
            report.metadata += 1;
        }
        Record::Attachment { header, data, .. } => {
            writer.attach(&mcap::Attachment {
                log_time: header.log_time,
                create_time: header.create_time,
                name: header.name,
                media_type: header.media_type,
                data,
            })?;
            report.attachments += 1;
        }
        _ => {}
    }
    Ok(())
}
