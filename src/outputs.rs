//! Checks on a run's output paths, made before any work, by the command line (`run`,
//! `merge`) and the Python bindings (`Fleet.from_scene(record=…)`) alike: an output is never
//! one of the run's inputs, never another of its outputs, never a folder, and never an
//! unrecovered `.part` recording of a killed run (unless forced). Errors are one line.

use std::path::{Path, PathBuf};

use crate::record;
use crate::scene::Scene;

/// One output of a run: the option (or keyword) that named it and the path.
pub struct Output<'a> {
    pub flag: &'a str,
    pub path: &'a Path,
    /// An MCAP recording: it is written as `path.part` first and leaves sibling files.
    pub recording: bool,
}

/// Whether an unrecovered `.part` may be replaced, and the option that says so (named in the
/// refusal; `None` where the caller has no such option).
#[derive(Clone, Copy, Debug)]
pub struct Force<'a> {
    pub given: bool,
    pub option: Option<&'a str>,
}

impl Force<'_> {
    /// No way to force: an unrecovered `.part` is always refused.
    pub const NEVER: Force<'static> = Force { given: false, option: None };
}

/// The scene file and its aircraft files: what no output of a run of it may replace.
pub fn scene_inputs(scene: &Scene) -> Vec<PathBuf> {
    let folder = scene.path.parent().unwrap_or(Path::new("."));
    let aircraft = scene.file.aircraft.values().filter_map(|source| source.file.as_ref()).map(|file| folder.join(file));
    std::iter::once(scene.path.clone()).chain(aircraft).collect()
}

/// Refuses outputs that would replace an input, another output or a folder, or an
/// unrecovered `.part` file (unless forced). Call before flying.
pub fn check(inputs: &[PathBuf], outputs: &[Output<'_>], force: Force<'_>) -> Result<(), String> {
    let inputs: Vec<PathBuf> = inputs.iter().map(|p| identity(p)).collect();
    let mut taken: Vec<(PathBuf, &str)> = Vec::new();
    for output in outputs {
        if output.path.is_dir() {
            return Err(format!("{} {} is a folder: name a file", output.flag, output.path.display()));
        }
        if output.recording {
            check_part(output, force)?;
        }
        for written in written_files(output) {
            let written = identity(&written);
            if inputs.contains(&written) {
                return Err(format!(
                    "{} {} would replace an input of this run ({}): choose another path",
                    output.flag,
                    output.path.display(),
                    written.display()
                ));
            }
            if let Some((_, other)) = taken.iter().find(|(path, _)| *path == written) {
                return Err(format!(
                    "{} {} names the same file as {other} ({}): give each output its own path",
                    output.flag,
                    output.path.display(),
                    written.display()
                ));
            }
            taken.push((written, output.flag));
        }
    }
    Ok(())
}

/// An unrecovered `.part` of an earlier, killed run is data: never replaced silently.
fn check_part(output: &Output<'_>, force: Force<'_>) -> Result<(), String> {
    let part = record::part_path(output.path);
    if part.exists() && !force.given {
        let other_way = force.option.map_or("remove it to replace it".to_string(), |option| format!("{option} replaces it"));
        return Err(format!(
            "{} is an unfinished recording of an interrupted run: `skyfleet recover {}` rescues it, or {other_way}",
            part.display(),
            part.display()
        ));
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
