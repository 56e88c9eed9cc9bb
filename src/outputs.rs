//! Checks on a command's output paths, made before any work: an output is never one of the
//! command's inputs, never another of its outputs, never a folder, and never an unrecovered
//! `.part` recording of a killed run (unless `--force`).

use std::path::{Path, PathBuf};

use super::CliError;
use crate::record;

/// One output of a command: the option that named it and the path.
pub struct Output<'a> {
    pub flag: &'a str,
    pub path: &'a Path,
    /// An MCAP recording: it is written as `path.part` first and leaves sibling files.
    pub recording: bool,
}

/// Refuses outputs that would replace an input, another output or a folder, or an
/// unrecovered `.part` file (unless `force`). Call before flying.
pub fn check(inputs: &[PathBuf], outputs: &[Output<'_>], force: bool) -> Result<(), CliError> {
    let inputs: Vec<PathBuf> = inputs.iter().map(|p| identity(p)).collect();
    let mut taken: Vec<(PathBuf, &str)> = Vec::new();
    for output in outputs {
        if output.path.is_dir() {
            return Err(CliError::input(format!("{} {} is a folder: name a file", output.flag, output.path.display())));
        }
        if output.recording {
            check_part(output, force)?;
        }
        for written in written_files(output) {
            let written = identity(&written);
            if inputs.contains(&written) {
                return Err(CliError::input(format!(
                    "{} {} would replace an input of this run ({}): choose another path",
                    output.flag,
                    output.path.display(),
                    written.display()
                )));
            }
            if let Some((_, other)) = taken.iter().find(|(path, _)| *path == written) {
                return Err(CliError::input(format!(
                    "{} {} names the same file as {other} ({}): give each output its own path",
                    output.flag,
                    output.path.display(),
                    written.display()
                )));
            }
            taken.push((written, output.flag));
        }
    }
    Ok(())
}

/// An unrecovered `.part` of an earlier, killed run is data: never replaced silently.
fn check_part(output: &Output<'_>, force: bool) -> Result<(), CliError> {
    let part = record::part_path(output.path);
    if part.exists() && !force {
        return Err(CliError::input(format!(
            "{} is an unfinished recording of an interrupted run: `skyfleet recover {}` rescues it, or --force replaces it",
            part.display(),
            part.display()
        )));
    }
    Ok(())
}

/// Every file an output writes: a recording's `.part` and the files beside it too.
fn written_files(output: &Output<'_>) -> Vec<PathBuf> {
    let mut files = vec![output.path.to_path_buf()];
    if output.recording {
        files.push(record::part_path(output.path));
        files.extend(record::sibling_files(output.path));
    }
    files
}

/// The file a path names, whatever its spelling: canonical when it exists, else its
/// canonical folder joined with its name.
fn identity(path: &Path) -> PathBuf {
    if let Ok(canonical) = path.canonicalize() {
        return canonical;
    }
    let absolute = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    match (absolute.parent(), absolute.file_name()) {
        (Some(parent), Some(name)) => parent.canonicalize().map_or(absolute.clone(), |p| p.join(name)),
        _ => absolute,
    }
}
