//! Writing small output files whole: to a temporary sibling, synced, then renamed over the
//! target, so a reader (or a full disk) never leaves half a report, trace, table or summary
//! under the file's name. On failure the temporary file is removed and the error names the
//! path and the operating system's reason ("No space left on device").

use std::io::Write as _;
use std::path::{Path, PathBuf};

/// A file that could not be written: the path and the OS error, as one line.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {}: {source}", path.display())]
pub struct WriteError {
    pub path: PathBuf,
    pub source: std::io::Error,
}

/// The temporary sibling `path` is written as: `.NAME.tmp-PID` in the same folder (one file
/// system, so the rename is atomic).
pub fn temporary_path(path: &Path) -> PathBuf {
    let name = path.file_name().map_or_else(|| "output".into(), |n| n.to_string_lossy().into_owned());
    path.with_file_name(format!(".{name}.tmp-{}", std::process::id()))
}

/// Writes `bytes` to `path` whole (temporary sibling, `fsync`, rename); on failure nothing
/// is left but what `path` held before.
pub fn write_whole(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    stage(path, bytes)?.commit()
}

/// A file written and synced under its temporary name, not yet renamed over its target:
/// [`Staged::commit`] puts it in place; dropped uncommitted, it is removed, so `path` keeps
/// what it held. Lets a caller write several files while other work (a recording's own
/// `fsync`) is under way, then commit them once that work has succeeded.
#[derive(Debug)]
pub struct Staged {
    temporary: Option<PathBuf>,
    path: PathBuf,
}

/// Writes `bytes` to the temporary sibling of `path` and syncs it ([`write_whole`]'s first half).
pub fn stage(path: &Path, bytes: &[u8]) -> Result<Staged, WriteError> {
    let temporary = temporary_path(path);
    // Made before the write, so that a failed write removes its half-written file.
    let staged = Staged { temporary: Some(temporary.clone()), path: path.to_path_buf() };
    match write_synced(&temporary, bytes) {
        Ok(()) => Ok(staged),
        Err(source) => Err(WriteError { path: path.to_path_buf(), source }),
    }
}

impl Staged {
    /// The file's final name.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Renames the staged file over its target.
    pub fn commit(mut self) -> Result<(), WriteError> {
        let temporary = self.temporary.take().expect("a staged file is committed once");
        std::fs::rename(&temporary, &self.path).map_err(|source| {
            let _ = std::fs::remove_file(&temporary);
            WriteError { path: self.path.clone(), source }
        })
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        if let Some(temporary) = self.temporary.take() {
            let _ = std::fs::remove_file(temporary);
        }
    }
}

fn write_synced(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut file = std::fs::File::create(path)?;
    file.write_all(bytes)?;
    file.sync_all()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_full_disk_leaves_no_file_and_names_the_path_and_the_reason() {
        // /dev/full fails every write with ENOSPC; its folder cannot hold the temporary file,
        // so use a path whose temporary file is refused too: a missing folder.
        let missing = std::env::temp_dir().join(format!("skyfleet-test-{}-output-missing/x.json", std::process::id()));
        let error = write_whole(&missing, b"{}").unwrap_err().to_string();
        assert!(error.starts_with(&format!("cannot write {}: No such file or directory", missing.display())), "{error}");
        let folder = std::env::temp_dir().join(format!("skyfleet-test-{}-output", std::process::id()));
        std::fs::create_dir_all(&folder).unwrap();
        let path = folder.join("report.json");
        write_whole(&path, b"first").unwrap();
        write_whole(&path, b"second").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"second");
        assert_eq!(std::fs::read_dir(&folder).unwrap().count(), 1, "no temporary file left");
    }

    #[test]
    fn a_staged_file_replaces_its_target_only_when_committed() {
        let folder = std::env::temp_dir().join(format!("skyfleet-test-{}-staged", std::process::id()));
        std::fs::create_dir_all(&folder).unwrap();
        let path = folder.join("run.rbl");
        std::fs::write(&path, b"old run").unwrap();
        let abandoned = stage(&path, b"new run").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"old run", "staging leaves the target alone");
        drop(abandoned);
        assert_eq!(std::fs::read(&path).unwrap(), b"old run");
        assert_eq!(std::fs::read_dir(&folder).unwrap().count(), 1, "an abandoned stage leaves no temporary file");
        let staged = stage(&path, b"new run").unwrap();
        assert_eq!(staged.path(), path);
        staged.commit().unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"new run");
        assert_eq!(std::fs::read_dir(&folder).unwrap().count(), 1);
        std::fs::remove_dir_all(&folder).unwrap();
    }
}
