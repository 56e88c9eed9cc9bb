//! `skyfleet inspect FILE`: what a recording holds (topics, message counts, time range,
//! metadata, attachments, events). Works on finished files and on `.part` files.

use std::path::PathBuf;

use super::CliError;
use crate::record::epoch::format_utc;
use crate::record::inspect::{Inspection, inspect_file};

#[derive(clap::Args, Debug)]
pub struct InspectArgs {
    /// The recording (.mcap, or .mcap.part of an interrupted run).
    file: PathBuf,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
}

pub fn run(args: &InspectArgs) -> Result<(), CliError> {
    let inspection = inspect_file(&args.file).map_err(|e| CliError::input(e.to_string()))?;
    if args.json {
        let text = serde_json::to_string_pretty(&inspection).map_err(|e| CliError::input(e.to_string()))?;
        println!("{text}");
    } else {
        print_text(&args.file, &inspection);
    }
    Ok(())
}

fn print_text(file: &std::path::Path, inspection: &Inspection) {
    let state = if inspection.complete { "complete" } else { "INCOMPLETE (no summary: run `skyfleet recover`)" };
    println!("{}: {state}, {} messages in {} chunks", file.display(), inspection.messages, inspection.chunks);
    if let Some(reason) = &inspection.stopped_by {
        println!("  reading stopped early: {reason}");
    }
    if let (Some(first), Some(last)) = (inspection.first_log_time_ns, inspection.last_log_time_ns) {
        println!("time: {} → {} ({:.3} s)", format_utc(first), format_utc(last), inspection.duration_s());
    }
    print_topics(inspection);
    for (name, entries) in &inspection.metadata {
        println!("metadata '{name}':");
        for (key, value) in entries {
            println!("  {key} = {value}");
        }
    }
    for (name, media_type, bytes) in &inspection.attachments {
        println!("attachment: {name} ({media_type}, {bytes} bytes)");
    }
    print_events(inspection);
}

fn print_topics(inspection: &Inspection) {
    let width = inspection.topics.iter().map(|t| t.topic.len()).max().unwrap_or(5).max(5);
    println!("{:<width$}  {:>9}  schema", "topic", "messages");
    for topic in &inspection.topics {
        println!("{:<width$}  {:>9}  {} ({})", topic.topic, topic.messages, topic.schema, topic.encoding);
    }
}

fn print_events(inspection: &Inspection) {
    if inspection.events.is_empty() {
        println!("events: none");
        return;
    }
    println!("events:");
    for (kind, stats) in &inspection.events {
        let ids: Vec<String> = stats.first_aircraft.iter().map(u32::to_string).collect();
        let more = if stats.count as usize > ids.len() { ", …" } else { "" };
        println!("  {kind}: {} (first at t = {:.3} s; aircraft {}{more})", stats.count, stats.first_time_s, ids.join(", "));
    }
}
