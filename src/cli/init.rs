//! `skyfleet init DIR`: a folder of example scenes, a Monte Carlo study and the aircraft
//! files they fly, copied from the shipped ones (compiled in), so a user can start anywhere.

use std::path::{Path, PathBuf};

use super::CliError;
use crate::model::scene::builtin::BUILTIN_AIRCRAFT;

#[derive(clap::Args, Debug)]
pub struct InitArgs {
    /// Folder to write (created if missing; must be empty unless --force).
    dir: PathBuf,
    /// Write into a non-empty folder: add the examples it lacks, keep (and list) the files it
    /// already has; nothing is ever overwritten.
    #[arg(long)]
    force: bool,
}

/// The example scenes and the study: file name in DIR and text (shipped paths made local).
fn examples() -> Vec<(String, String)> {
    let scenes = [
        ("quickstart.toml", include_str!("../../scenes/quickstart.toml")),
        ("phugoid.toml", include_str!("../../scenes/phugoid.toml")),
        ("level_turn.toml", include_str!("../../scenes/level_turn.toml")),
        ("glide.toml", include_str!("../../scenes/glide.toml")),
        ("turn_timing_mc.toml", include_str!("../../scenes/studies/turn_timing_mc.toml")),
    ];
    let mut files: Vec<(String, String)> = scenes.iter().map(|(name, text)| (name.to_string(), localised(text))).collect();
    files.extend(BUILTIN_AIRCRAFT.iter().map(|aircraft| (format!("aircraft/{}.toml", aircraft.name), aircraft.text.to_string())));
    files
}

/// A shipped scene's text with its paths relative to the new folder: the study's aircraft
/// files sit in `aircraft/` beside it, and its comments name it without `scenes/studies/`.
fn localised(text: &str) -> String {
    text.replace("\"../aircraft/", "\"aircraft/").replace("scenes/studies/", "").replace("scenes/", "")
}

pub fn run(args: &InitArgs) -> Result<(), CliError> {
    let files = examples();
    let kept = existing(&args.dir, &files)?;
    if !args.force && is_non_empty(&args.dir) {
        return Err(CliError::input(format!(
            "{}: the folder is not empty; use --force to add the examples it lacks (existing files are kept)",
            args.dir.display()
        )));
    }
    let written: Vec<&(String, String)> = files.iter().filter(|(name, _)| !kept.contains(name)).collect();
    for (name, text) in &written {
        write(&args.dir.join(name), text)?;
    }
    println!("wrote {} files to {}:", written.len(), args.dir.display());
    for (name, _) in &written {
        println!("  {name}");
    }
    for name in &kept {
        println!("  {name} (exists: kept, not overwritten)");
    }
    let dir = args.dir.display();
    println!("next: skyfleet check {dir}/*.toml && skyfleet run {dir}/quickstart.toml");
    println!("      skyfleet montecarlo {dir}/turn_timing_mc.toml --samples 64 --out {dir}/out/turn_mc");
    Ok(())
}

/// The example files that already exist in `dir`.
fn existing(dir: &Path, files: &[(String, String)]) -> Result<Vec<String>, CliError> {
    if dir.exists() && !dir.is_dir() {
        return Err(CliError::input(format!("{}: exists and is not a folder", dir.display())));
    }
    Ok(files.iter().filter(|(name, _)| dir.join(name).exists()).map(|(name, _)| name.clone()).collect())
}

fn is_non_empty(dir: &Path) -> bool {
    std::fs::read_dir(dir).is_ok_and(|mut entries| entries.next().is_some())
}

fn write(path: &Path, text: &str) -> Result<(), CliError> {
    let fail = |error: std::io::Error| CliError::input(format!("{}: cannot write: {error}", path.display()));
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent).map_err(fail)?;
    }
    std::fs::write(path, text).map_err(fail)
}
