//! `skyfleet inspect FILE`: what a recording holds (topics, message counts, time range,
//! metadata, attachments, events). Works on finished files and on `.part` files.

use std::path::PathBuf;

use std::fmt::Write as _;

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
        write_stdout(&(text + "\n"));
    } else {
        let mut out = String::new();
        print_text(&mut out, &args.file, &inspection);
        write_stdout(&out);
    }
    Ok(())
}

/// Writes to stdout, ignoring a closed pipe (`skyfleet inspect FILE | head`).
fn write_stdout(text: &str) {
    use std::io::Write;
    let _ = std::io::stdout().lock().write_all(text.as_bytes());
}

fn print_text(out: &mut String, file: &std::path::Path, inspection: &Inspection) {
    let state = if inspection.complete { "complete" } else { "INCOMPLETE (no summary: run `skyfleet recover`)" };
    let _ = writeln!(out, "{}: {state}, {} messages in {} chunks", file.display(), inspection.messages, inspection.chunks);
    if let Some(reason) = &inspection.stopped_by {
        let _ = writeln!(out, "  reading stopped early: {reason}");
    }
    if let (Some(first), Some(last)) = (inspection.first_log_time_ns, inspection.last_log_time_ns) {
        let _ = writeln!(out, "time: {} → {} ({:.3} s)", format_utc(first), format_utc(last), inspection.duration_s());
    }
    print_topics(out, inspection);
    for (name, entries) in &inspection.metadata {
        let _ = writeln!(out, "metadata '{name}':");
        for (key, value) in entries {
            let _ = writeln!(out, "  {key} = {value}");
        }
    }
    for (name, media_type, bytes) in &inspection.attachments {
        let _ = writeln!(out, "attachment: {name} ({media_type}, {bytes} bytes)");
    }
    print_events(out, inspection);
}

fn print_topics(out: &mut String, inspection: &Inspection) {
    let width = inspection.topics.iter().map(|t| t.topic.len()).max().unwrap_or(5).max(5);
    let _ = writeln!(out, "{:<width$}  {:>9}  schema", "topic", "messages");
    for topic in &inspection.topics {
        let _ = writeln!(out, "{:<width$}  {:>9}  {} ({})", topic.topic, topic.messages, topic.schema, topic.encoding);
    }
}

fn print_events(out: &mut String, inspection: &Inspection) {
    if inspection.events.is_empty() {
        let _ = writeln!(out, "events: none");
        return;
    }
    let _ = writeln!(out, "events:");
    for (kind, stats) in &inspection.events {
        let ids: Vec<String> = stats.first_aircraft.iter().map(u32::to_string).collect();
        let more = if stats.count as usize > ids.len() { ", …" } else { "" };
        let _ = writeln!(out, "  {kind}: {} (first at t = {:.3} s; aircraft {}{more})", stats.count, stats.first_time_s, ids.join(", "));
    }
}
