//! `skyfleet slurm status DIR`: each shard done, running, failed or missing, from the shard
//! folders and what `squeue`/`sacct` know of the jobs, and whether the study is merged.

use std::collections::BTreeMap;

use serde::Serialize;

use super::layout::{Layout, StudyRecord};
use super::scheduler::{self, JobKey};
use crate::montecarlo::Shard;
use crate::montecarlo::shard_dir::Manifest;

/// A shard's state.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum State {
    /// Its folder is complete and holds this study's shard.
    Done,
    /// Its latest task is pending or running.
    Running,
    /// Its latest task ended without a complete shard, or its folder holds something else.
    Failed,
    /// Never submitted, or submitted and never started (and no longer known).
    Missing,
}

/// One shard's line of the report.
#[derive(Clone, Debug, Serialize)]
pub struct ShardStatus {
    pub shard: u64,
    pub state: State,
    pub first_sample: u64,
    pub end_sample: u64,
    /// The latest array task that flew it (`JOB_TASK`).
    pub job: Option<String>,
    /// What the scheduler says of that task.
    pub scheduler_state: Option<String>,
    /// Why it is in that state, in a few words.
    pub detail: String,
    /// Its folder holds another study's shard or other files (resubmitting needs it moved).
    pub blocked: bool,
}

/// The whole report.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    pub study: String,
    pub shards: Vec<ShardStatus>,
    /// `DIR/summary.json` is this study's, merged.
    pub merged: bool,
    /// The latest merge job and what the scheduler says of it.
    pub merge_job: Option<String>,
    pub merge_state: Option<String>,
    /// False when neither squeue nor sacct answered (states from the folders alone).
    pub scheduler: bool,
}

impl Report {
    /// The shards in `state`.
    pub fn in_state(&self, state: State) -> Vec<u64> {
        self.shards.iter().filter(|s| s.state == state).map(|s| s.shard).collect()
    }
}

/// Looks at every shard of the study recorded in `layout`.
pub fn collect(layout: &Layout, record: &StudyRecord) -> Report {
    let states = scheduler::states(&record.jobs());
    let shards = (0..record.shards).map(|index| shard_status(layout, record, index, states.as_ref())).collect();
    let merge_job = record.submissions.last().and_then(|s| s.merge_job.clone());
    let merge_state = merge_job.as_ref().and_then(|job| states.as_ref()?.get(&(job.clone(), None)).cloned());
    Report { study: record.study.clone(), shards, merged: merged(layout, record), merge_job, merge_state, scheduler: states.is_some() }
}

fn shard_status(layout: &Layout, record: &StudyRecord, index: u64, states: Option<&BTreeMap<JobKey, String>>) -> ShardStatus {
    let range = Shard { index, count: record.shards }.range(record.samples);
    let job = record.latest_for(index);
    let scheduler_state = job.and_then(|job| states?.get(&(job.to_string(), Some(index))).cloned());
    let mut status = ShardStatus {
        shard: index,
        state: State::Missing,
        first_sample: range.start,
        end_sample: range.end,
        job: job.map(|job| format!("{job}_{index}")),
        scheduler_state: scheduler_state.clone(),
        detail: String::new(),
        blocked: false,
    };
    let folder = layout.shard(index);
    match Manifest::read(&folder) {
        Ok(Some(manifest)) if manifest.study == record.study && manifest.shard() == (Shard { index, count: record.shards }) => {
            (status.state, status.detail) = (State::Done, format!("{} samples", range.end - range.start));
            return status;
        }
        Ok(Some(manifest)) => {
            (status.state, status.blocked) = (State::Failed, true);
            status.detail = format!("{} holds {}: move it away", folder.display(), manifest.describe());
            return status;
        }
        Ok(None) if folder.exists() => {
            (status.state, status.blocked) = (State::Failed, true);
            status.detail = format!("{} holds no shard.json: not this study's shard; move it away", folder.display());
            return status;
        }
        Ok(None) => {}
        Err(error) => {
            (status.state, status.blocked, status.detail) = (State::Failed, true, error.to_string());
            return status;
        }
    }
    let Some(job) = job else {
        status.detail = "not submitted".into();
        return status;
    };
    let log = layout.shard_log(index, job);
    let ran = log.exists() || !layout.unfinished(index).is_empty();
    (status.state, status.detail) = match (scheduler_state.as_deref(), states.is_some()) {
        (Some(state), _) if !scheduler::ended(state) => (State::Running, format!("job {job}_{index} {state}")),
        (Some(state), _) => (State::Failed, format!("job {job}_{index} {state}, no complete shard{}", last_line(&log))),
        (None, true) if ran => (State::Failed, format!("job {job}_{index} ended (no longer known to Slurm), no complete shard{}", last_line(&log))),
        (None, true) => (State::Missing, format!("job {job}_{index} never started and is no longer known to Slurm")),
        (None, false) if ran => (State::Failed, format!("no complete shard, and no squeue or sacct to tell whether job {job}_{index} still runs{}", last_line(&log))),
        (None, false) => (State::Missing, format!("job {job}_{index} has not started (no squeue or sacct to ask)")),
    };
    status
}

/// `: "LAST LINE"` of a task's log, where it has one.
fn last_line(log: &std::path::Path) -> String {
    let text = std::fs::read_to_string(log).unwrap_or_default();
    match text.lines().rev().map(str::trim).find(|line| !line.is_empty()) {
        Some(line) => format!("; {}: \"{line}\"", log.display()),
        None => String::new(),
    }
}

/// True when `DIR/summary.json` is the merged study's (its samples and seed, no shard).
fn merged(layout: &Layout, record: &StudyRecord) -> bool {
    let Ok(text) = std::fs::read_to_string(layout.out.join("summary.json")) else { return false };
    let Ok(summary) = serde_json::from_str::<serde_json::Value>(&text) else { return false };
    summary["samples"].as_u64() == Some(record.samples) && summary["seed"].as_u64() == Some(record.seed) && summary.get("shard").is_none()
}

/// The report as text: a line per shard, the merge, and what to do next.
pub fn print(layout: &Layout, record: &StudyRecord, report: &Report) {
    println!("{}: {}", layout.out.display(), record.describe());
    for shard in &report.shards {
        let state = format!("{:?}", shard.state).to_lowercase();
        println!("shard {:<5} {state:<8} samples {}..{}: {}", shard.shard, shard.first_sample, shard.end_sample, shard.detail);
    }
    let merge = match (&report.merge_job, &report.merge_state) {
        (Some(job), Some(state)) => format!("job {job} {state}"),
        (Some(job), None) => format!("job {job}"),
        (None, _) => "not submitted".into(),
    };
    println!("merge       {:<8} {merge}", if report.merged { "done" } else { "not yet" });
    let count = |state| report.in_state(state).len();
    let (done, running, failed, missing) = (count(State::Done), count(State::Running), count(State::Failed), count(State::Missing));
    println!("{done} done, {running} running, {failed} failed, {missing} missing of {} shards{}", record.shards, if report.merged { "; merged" } else { "" });
    if !report.scheduler {
        println!("(neither squeue nor sacct answered: states from the shard folders and logs alone)");
    }
    if failed + missing > 0 && running == 0 {
        println!("`skyfleet slurm resubmit {}` flies the failed and missing shards again, then the merge", layout.out.display());
    } else if !report.merged && done as u64 == record.shards && report.merge_state.as_deref().is_none_or(scheduler::ended) {
        println!("every shard is done but the study is not merged: `skyfleet slurm resubmit {}` submits the merge", layout.out.display());
    }
}
