//! Reading a recording from disk in pieces, never whole: `inspect` and `recover` of a
//! recording far larger than memory (a crashed long run on a smaller machine than the one
//! that wrote it). Records come from mcap's sans-IO `LinearReader` fed [`READ_BYTES`] at a
//! time (chunks decompressed one at a time), the footer from a seek to the file's end, and
//! the chunk count from a scan of the top-level record headers (seeking over their bodies).

use std::io::{Read, Seek, SeekFrom};
use std::path::Path;

use mcap::records::Record;
use mcap::sans_io::linear_reader::{LinearReadEvent, LinearReader, LinearReaderOptions};

use super::RecordError;

/// Bytes read from the file at a time.
pub const READ_BYTES: usize = 1 << 20;

/// The largest record accepted (a damaged length field must not ask for terabytes).
const RECORD_LIMIT_BYTES: usize = 1 << 30;

/// MCAP's chunk opcode.
const CHUNK_OPCODE: u8 = 0x06;

/// Opens `path`, refusing a file that does not start with MCAP's magic.
pub fn open(path: &Path) -> Result<std::fs::File, RecordError> {
    let mut file = std::fs::File::open(path).map_err(|e| RecordError::io(format!("cannot read {}", path.display()), e))?;
    let mut magic = [0u8; 8];
    let read = read_up_to(&mut file, &mut magic).map_err(|e| RecordError::io(format!("cannot read {}", path.display()), e))?;
    super::check_is_mcap(path, &magic[..read])?;
    file.rewind().map_err(|e| RecordError::io(format!("cannot read {}", path.display()), e))?;
    Ok(file)
}

/// Calls `each` with every record of the data section in file order, chunks flattened,
/// until the data end record; returns why the scan stopped before it (a damaged or
/// truncated file), `None` when it reached it. An error of `each` ends the scan with it.
pub fn for_each_record(path: &Path, mut each: impl FnMut(Record<'_>) -> Result<(), RecordError>) -> Result<Option<String>, RecordError> {
    let mut file = open(path)?;
    let options = LinearReaderOptions::default().with_skip_end_magic(true).with_record_length_limit(RECORD_LIMIT_BYTES);
    let mut reader = LinearReader::new_with_options(options);
    while let Some(event) = reader.next_event() {
        match event {
            Err(error) => return Ok(Some(error.to_string())),
            Ok(LinearReadEvent::ReadRequest(wanted)) => {
                let buffer = reader.insert(wanted.clamp(1, READ_BYTES));
                let read = file.read(buffer).map_err(|e| RecordError::io(format!("cannot read {}", path.display()), e))?;
                reader.notify_read(read);
            }
            Ok(LinearReadEvent::Record { opcode, data }) => match mcap::parse_record(opcode, data) {
                Err(error) => return Ok(Some(error.to_string())),
                Ok(Record::DataEnd(_)) => return Ok(None),
                Ok(record) => each(record)?,
            },
        }
    }
    Ok(Some("the file ends before its data end record".into()))
}

/// True when `path` ends with a footer that points at a summary section (finished cleanly).
pub fn has_summary(path: &Path) -> bool {
    footer(path).is_some_and(|footer| footer.summary_start > 0)
}

/// The footer at the end of `path`, if it has one.
pub fn footer(path: &Path) -> Option<mcap::records::Footer> {
    const TAIL_BYTES: u64 = 1 + 8 + 20 + 8;
    let mut file = std::fs::File::open(path).ok()?;
    let length = file.metadata().ok()?.len();
    file.seek(SeekFrom::Start(length.checked_sub(TAIL_BYTES)?)).ok()?;
    let mut tail = mcap::MAGIC.to_vec();
    file.read_to_end(&mut tail).ok()?;
    mcap::read::footer(&tail).ok()
}

/// Chunk records in the data section: the top-level records' headers, their bodies skipped.
pub fn count_chunks(path: &Path) -> u64 {
    let Ok(mut file) = std::fs::File::open(path) else { return 0 };
    let length = file.metadata().map_or(0, |m| m.len());
    let mut position = mcap::MAGIC.len() as u64;
    let mut chunks = 0;
    let mut header = [0u8; 9];
    while position + 9 <= length && file.seek(SeekFrom::Start(position)).is_ok() && file.read_exact(&mut header).is_ok() {
        let body = u64::from_le_bytes(header[1..].try_into().expect("8 bytes"));
        position = match position.checked_add(9).and_then(|p| p.checked_add(body)) {
            Some(end) if end <= length => end,
            _ => break,
        };
        chunks += u64::from(header[0] == CHUNK_OPCODE);
        if header[0] == 0x0F {
            break; // the data end record
        }
    }
    chunks
}

/// Reads until `buffer` is full or the file ends; returns the bytes read.
fn read_up_to(file: &mut std::fs::File, buffer: &mut [u8]) -> std::io::Result<usize> {
    let mut filled = 0;
    while filled < buffer.len() {
        match file.read(&mut buffer[filled..])? {
            0 => break,
            read => filled += read,
        }
    }
    Ok(filled)
}
