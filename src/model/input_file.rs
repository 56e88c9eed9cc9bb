//! Reading an input file (scene, study, aircraft, a study's outcomes) whole, bounded in size
//! and time: only regular files are opened (a FIFO would block the open until a writer
//! comes, `/dev/zero` never ends), and a file over its limit is refused before it is read.

use std::io::{Error, ErrorKind, Read};
use std::path::Path;

/// Largest scene, study or aircraft file read: 4 MiB (the shipped ones are under 8 KiB).
pub const MAX_SCENE_BYTES: u64 = 4 << 20;

/// Largest file of a study folder read back (`outcomes.csv`, `summary.json`, `fan.json`, the
/// manifest): 4 GiB, ten times a 10⁷-sample study's outcome table.
pub const MAX_STUDY_FILE_BYTES: u64 = 4 << 30;

/// Largest shard recording `merge` reads whole: 64 GiB.
pub const MAX_RECORDING_BYTES: u64 = 64 << 30;

/// Reads a regular file of at most `max_bytes` as UTF-8 text. Errors display on one line
/// (`not a regular file (a FIFO); …`, `5000000 bytes, over the 4194304-byte limit …`,
/// or the OS error), for the caller to prefix with the path.
pub fn read_text(path: &Path, max_bytes: u64) -> Result<String, Error> {
    String::from_utf8(read_bytes(path, max_bytes)?).map_err(|_| Error::new(ErrorKind::InvalidData, "stream did not contain valid UTF-8"))
}

/// Reads a regular file of at most `max_bytes` whole, as [`read_text`] does.
pub fn read_bytes(path: &Path, max_bytes: u64) -> Result<Vec<u8>, Error> {
    let metadata = std::fs::metadata(path)?;
    if !metadata.is_file() {
        let kind = file_kind(&metadata.file_type());
        return Err(Error::new(ErrorKind::InvalidInput, format!("not a regular file ({kind}); give the path of a file")));
    }
    let file = std::fs::File::open(path)?;
    let mut bytes = Vec::new();
    // `take` bounds the read even if the file grows after the size check.
    file.take(max_bytes + 1).read_to_end(&mut bytes)?;
    let size = metadata.len().max(bytes.len() as u64);
    if size > max_bytes {
        return Err(too_large(size, max_bytes));
    }
    Ok(bytes)
}

fn too_large(size: u64, max_bytes: u64) -> Error {
    Error::new(ErrorKind::InvalidData, format!("{size} bytes, over the {max_bytes}-byte limit for this input ({} MiB)", max_bytes >> 20))
}

/// What a non-regular file is, for the error.
fn file_kind(kind: &std::fs::FileType) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    match kind {
        k if k.is_dir() => "a folder",
        k if k.is_fifo() => "a named pipe",
        k if k.is_char_device() => "a character device",
        k if k.is_block_device() => "a block device",
        k if k.is_socket() => "a socket",
        _ => "not a file",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_device_a_folder_and_an_oversized_file_are_refused_before_reading() {
        assert_eq!(read_text(Path::new("/dev/zero"), 16).unwrap_err().to_string(), "not a regular file (a character device); give the path of a file");
        assert_eq!(read_text(Path::new("/"), 16).unwrap_err().to_string(), "not a regular file (a folder); give the path of a file");
        let path = std::env::temp_dir().join(format!("skyfleet-test-{}-input-file", std::process::id()));
        std::fs::write(&path, vec![b'#'; 3 << 20]).unwrap();
        assert_eq!(read_text(&path, 1 << 20).unwrap_err().to_string(), "3145728 bytes, over the 1048576-byte limit for this input (1 MiB)");
        assert_eq!(read_text(&path, 3 << 20).unwrap().len(), 3 << 20);
        std::fs::remove_file(&path).unwrap();
    }
}
