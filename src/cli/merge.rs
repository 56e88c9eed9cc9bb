//! `skyfleet merge DIR... --out DIR`: the shards of one study combined into the outcome
//! table and statistics a single run gives (byte for byte), with the histograms.

use std::path::PathBuf;

use super::CliError;
use crate::montecarlo::files::{OutcomeTable, summary_table};
use crate::montecarlo::{Shard, plots};

#[derive(clap::Args, Debug)]
pub struct MergeArgs {
    /// Output folders of `skyfleet montecarlo --shard I/K`, one per shard.
    #[arg(required = true)]
    folders: Vec<PathBuf>,
    /// Folder of the merged outcomes.csv, summary.json and plots/.
    #[arg(long)]
    out: PathBuf,
    /// Do not draw the histograms.
    #[arg(long)]
    no_plots: bool,
    /// No table.
    #[arg(long)]
    quiet: bool,
}

pub fn run(args: &MergeArgs) -> Result<(), CliError> {
    let parts = args.folders.iter().map(|folder| OutcomeTable::read(folder)).collect::<Result<Vec<_>, _>>().map_err(|e| CliError::input(e.to_string()))?;
    let merged = OutcomeTable::merge(parts).map_err(|e| CliError::input(e.to_string()))?;
    let summary = merged.write(&args.out, Shard::WHOLE).map_err(|e| CliError { message: e.to_string(), exit_code: 1 })?;
    if !args.no_plots {
        plots::histograms(&merged, &args.out.join("plots")).map_err(|e| CliError { message: e.to_string(), exit_code: 1 })?;
    }
    if !args.quiet {
        print!("{}", summary_table(&summary));
        println!("merged {} folders, {} samples into {}", args.folders.len(), merged.rows.len(), args.out.display());
    }
    Ok(())
}
