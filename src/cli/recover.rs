//! `skyfleet recover FILE`: a valid, complete MCAP file from an interrupted recording
//! (everything up to the writer's last flush).

use std::path::PathBuf;

use super::CliError;
use crate::record::epoch::format_utc;
use crate::record::RecordError;
use crate::record::recover::{default_output, recover};

#[derive(clap::Args, Debug)]
pub struct RecoverArgs {
    /// The damaged recording, typically NAME.mcap.part.
    file: PathBuf,
    /// Output file (default: NAME.mcap for NAME.mcap.part, else NAME.recovered.mcap).
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Overwrite the output if it exists.
    #[arg(long)]
    force: bool,
}

pub fn run(args: &RecoverArgs) -> Result<(), CliError> {
    let output = args.output.clone().unwrap_or_else(|| default_output(&args.file));
    if output.exists() && !args.force {
        return Err(CliError::input(format!("{} exists (use --force to overwrite)", output.display())));
    }
    let report = recover(&args.file, &output).map_err(|e| match &e {
        // Reading the input is the input's fault; writing the output is an I/O failure.
        RecordError::Io { context, .. } if !context.starts_with("cannot read") => CliError::io(e.to_string()),
        _ => CliError::input(e.to_string()),
    })?;
    println!(
        "{}: {} messages on {} channels, {} metadata, {} attachments",
        report.output.display(),
        report.messages,
        report.channels,
        report.metadata,
        report.attachments
    );
    if let (Some(first), Some(last)) = (report.first_log_time_ns, report.last_log_time_ns) {
        println!("time: {} → {} ({:.3} s)", format_utc(first), format_utc(last), (last - first) as f64 * 1e-9);
    }
    match &report.stopped_by {
        Some(reason) => println!("input ended early ({reason}): the data after the last complete chunk is lost"),
        None => println!("input was complete"),
    }
    Ok(())
}
