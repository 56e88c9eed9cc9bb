//! `skyfleet merge DIR... --out DIR`: the shards of one study combined into the outcome
//! table, statistics and trajectory fan a single run gives (byte for byte), with the plots.

use std::path::PathBuf;

use super::CliError;
use crate::montecarlo::files::{OutcomeTable, summary_table};
use crate::montecarlo::fan::{FAN_FILE, Fan};
use crate::montecarlo::{MonteCarloError, Shard, plots};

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
}

pub fn run(args: &MergeArgs) -> Result<(), CliError> {
    let input = |e: MonteCarloError| CliError::input(e.to_string());
    let output = |e: MonteCarloError| CliError { message: e.to_string(), exit_code: 1 };
    let parts = args.folders.iter().map(|folder| OutcomeTable::read(folder)).collect::<Result<Vec<_>, _>>().map_err(input)?;
    let merged = OutcomeTable::merge(parts).map_err(input)?;
    let fans = args.folders.iter().map(|folder| Fan::read(folder)).collect::<Result<Option<Vec<_>>, _>>().map_err(input)?;
    let fan = fans.map(Fan::merge).transpose().map_err(input)?;
    let summary = merged.write(&args.out, Shard::WHOLE).map_err(output)?;
    if let Some(fan) = &fan {
        fan.write(&args.out).map_err(output)?;
    }
    if !args.no_plots {
        let folder = args.out.join("plots");
        plots::histograms(&merged, &folder).map_err(output)?;
        if let Some(fan) = &fan {
            plots::fans(fan, &folder).map_err(output)?;
        }
    }
    if !args.quiet {
        print!("{}", summary_table(&summary));
        println!("merged {} folders, {} samples into {}", args.folders.len(), merged.rows.len(), args.out.display());
        if fan.is_none() {
            println!("  no trajectory fan: a folder has no {FAN_FILE}");
        }
    }
    Ok(())
}
