//! `skyfleet merge DIR... --out DIR`: the shards of one study combined into the outcome
//! table, statistics and trajectory fan a single run gives (byte for byte), with the plots.
//! Shard folders with manifests must be one study's, each shard once, none missing
//! (`montecarlo::shard_dir::check_set`); the merged files never replace the shards' own.
//! The shards' watch recordings are merged into the one-process run's `watch.mcap`, byte for
//! byte (`record::merge`).

use std::path::{Path, PathBuf};

use super::CliError;
use super::montecarlo::requirements_verdict;
use crate::outputs::{self, Force, Output};
use crate::montecarlo::shard_dir::{self, WATCH_FILE};
use crate::record;
use crate::montecarlo::files::{OutcomeTable, summary_table};
use crate::montecarlo::fan::{FAN_FILE, Fan};
use crate::montecarlo::requirements::requirements_table;
use crate::montecarlo::{MonteCarloError, Shard, analysis_plots, plots};

#[derive(clap::Args, Debug)]
pub struct MergeArgs {
    /// Output folders of `skyfleet montecarlo --shard I/K`, one per shard.
    #[arg(required = true)]
    folders: Vec<PathBuf>,
    /// Folder of the merged outcomes.csv, summary.json and plots/.
    #[arg(long)]
    out: PathBuf,
    /// Do not draw the histograms and fans.
    #[arg(long)]
    no_plots: bool,
    /// No table.
    #[arg(long)]
    quiet: bool,
    /// Exit with code 4 when a requirement is not shown (after writing every file).
    #[arg(long)]
    fail_on_requirement: bool,
}

pub fn run(args: &MergeArgs) -> Result<(), CliError> {
    let input = |e: MonteCarloError| CliError::input(e.to_string());
    let output = |e: MonteCarloError| CliError { message: e.to_string(), exit_code: 1 };
    shard_dir::check_set(&args.folders).map_err(input)?;
    check_outputs(&args.folders, &args.out)?;
    let parts = args.folders.iter().map(|folder| OutcomeTable::read(folder)).collect::<Result<Vec<_>, _>>().map_err(input)?;
    let merged = OutcomeTable::merge(parts).map_err(input)?;
    let fans = args.folders.iter().map(|folder| Fan::read(folder)).collect::<Result<Option<Vec<_>>, _>>().map_err(input)?;
    let fan = fans.map(Fan::merge).transpose().map_err(input)?;
    let summary = merged.write(&args.out, Shard::WHOLE).map_err(output)?;
    shard_dir::write_whole_manifest(&args.folders, &args.out).map_err(output)?;
    if let Some(fan) = &fan {
        fan.write(&args.out).map_err(output)?;
    }
    if !args.no_plots {
        let folder = args.out.join("plots");
        let manifest = crate::montecarlo::shard_dir::Manifest::read(&args.folders[0]).ok().flatten();
        let study = manifest.map_or_else(|| "merged".to_string(), |m| crate::montecarlo::plots::study_name(std::path::Path::new(&m.scene)));
        plots::histograms(&merged, &study, &folder).map_err(output)?;
        analysis_plots::analysis_plots(&merged, &folder).map_err(output)?;
        if let Some(fan) = &fan {
            plots::fans(fan, &folder).map_err(output)?;
        }
    }
    let recordings = shard_dir::watch_recordings(&args.folders);
    if !recordings.is_empty() {
        let parts: Vec<PathBuf> = recordings.iter().map(|folder| folder.join(WATCH_FILE)).collect();
        record::merge::merge_recordings(&parts, &args.out.join(WATCH_FILE)).map_err(|e| CliError::input(format!("merge: {e}")))?;
    }
    if !args.quiet {
        print!("{}{}", summary_table(&summary), requirements_table(&summary.requirements));
        println!("merged {} folders, {} samples into {}", args.folders.len(), merged.rows.len(), args.out.display());
        if fan.is_none() {
            println!("  no trajectory fan: a folder has no {FAN_FILE}");
        }
        if !recordings.is_empty() {
            println!("  {WATCH_FILE}: the watch list's recording, merged from {} shards' recordings", recordings.len());
        }
    }
    requirements_verdict(&summary, args.fail_on_requirement)
}

/// The files merge writes (the watch recording with the files beside it).
const MERGED_FILES: [(&str, bool); 4] = [("outcomes.csv", false), ("summary.json", false), (FAN_FILE, false), (WATCH_FILE, true)];

/// Refuses an `--out` whose merged files would replace a shard's own files.
fn check_outputs(folders: &[PathBuf], out: &Path) -> Result<(), CliError> {
    let inputs: Vec<PathBuf> = folders.iter().flat_map(|folder| MERGED_FILES.map(|(name, _)| folder.join(name))).collect();
    let paths = MERGED_FILES.map(|(name, recording)| (out.join(name), recording));
    let outputs: Vec<Output<'_>> = paths.iter().map(|(path, recording)| Output { flag: "--out", path, recording: *recording }).collect();
    outputs::check(&inputs, &outputs, Force::NEVER).map_err(CliError::input)
}
