//! The Slurm commands `skyfleet slurm` runs: `sbatch` to submit, `squeue` and `sacct` to
//! ask what became of the jobs, `scancel` to drop a merge whose shards failed. Each is found
//! on PATH; one that is missing or fails gives "no answer" where an answer is optional.

use std::collections::BTreeMap;
use std::io::ErrorKind;
use std::path::Path;
use std::process::Command;

use crate::cli::CliError;

/// A job, or one task of an array job: (job id, array task id).
pub type JobKey = (String, Option<u64>);

/// Fails unless `tool` can be run (before anything is written, so that a submission without
/// Slurm leaves nothing behind).
pub fn require(tool: &str) -> Result<(), CliError> {
    match Command::new(tool).arg("--version").output() {
        Err(error) if error.kind() == ErrorKind::NotFound => Err(CliError::input(format!(
            "no {tool} on PATH: run this on a Slurm login node, or give --dry-run to write the job scripts only"
        ))),
        Err(error) => Err(CliError::input(format!("cannot run {tool}: {error}"))),
        Ok(_) => Ok(()),
    }
}

/// `sbatch --parsable [--dependency=afterok:JOB] SCRIPT`: the new job's id.
pub fn sbatch(script: &Path, after: Option<&str>) -> Result<String, CliError> {
    let mut command = Command::new("sbatch");
    command.arg("--parsable");
    if let Some(job) = after {
        command.arg(format!("--dependency=afterok:{job}"));
    }
    let output = command.arg(script).output().map_err(|e| CliError { message: format!("cannot run sbatch: {e}"), exit_code: 1 })?;
    let stdout = String::from_utf8_lossy(&output.stdout);
    // --parsable prints `JOBID` or `JOBID;CLUSTER`.
    let id = stdout.trim().split(';').next().unwrap_or_default().to_string();
    if !output.status.success() || id.is_empty() || !id.bytes().all(|b| b.is_ascii_digit()) {
        let stderr = String::from_utf8_lossy(&output.stderr);
        let reason = stderr.lines().chain(stdout.lines()).map(str::trim).find(|l| !l.is_empty()).unwrap_or("no output").to_string();
        return Err(CliError { message: format!("sbatch {} failed ({}): {reason}", script.display(), output.status), exit_code: 1 });
    }
    Ok(id)
}

/// `scancel JOB`; false when it could not be run or refused.
pub fn scancel(job: &str) -> bool {
    Command::new("scancel").arg(job).output().is_ok_and(|o| o.status.success())
}

/// What the scheduler knows of `jobs` and their array tasks: `squeue` for the jobs the
/// controller still holds (pending, running, and ended within its MinJobAge), then `sacct`
/// for older ones where accounting is on. States are Slurm's (`RUNNING`, `CANCELLED`, …).
/// `None` when neither command answered.
pub fn states(jobs: &[String]) -> Option<BTreeMap<JobKey, String>> {
    if jobs.is_empty() {
        return Some(BTreeMap::new());
    }
    let list = jobs.join(",");
    let accounted = run(Command::new("sacct").args(["--noheader", "--parsable2", "--allocations", "--format=JobID,State", &format!("--jobs={list}")]));
    let queued = run(Command::new("squeue").args(["--noheader", "--array", "--states=all", "--format=%i|%T", &format!("--jobs={list}")]));
    if accounted.is_none() && queued.is_none() {
        return None;
    }
    let mut states = BTreeMap::new();
    for line in accounted.iter().chain(&queued).flat_map(|text| text.lines()) {
        if let Some((id, state)) = line.split_once('|') {
            // sacct writes `CANCELLED by 0`; squeue's answer, read last, wins.
            let state = state.split_whitespace().next().unwrap_or_default().to_string();
            for key in job_keys(id.trim()) {
                states.insert(key, state.clone());
            }
        }
    }
    Some(states)
}

/// A command's stdout when it ran and succeeded.
fn run(command: &mut Command) -> Option<String> {
    let output = command.output().ok()?;
    output.status.success().then(|| String::from_utf8_lossy(&output.stdout).into_owned())
}

/// `123`, `123_4` or `123_[0-2,5%2]` as the jobs or array tasks it names.
fn job_keys(id: &str) -> Vec<JobKey> {
    let Some((job, tasks)) = id.split_once('_') else { return vec![(id.to_string(), None)] };
    let tasks = tasks.trim_start_matches('[').trim_end_matches(']');
    let tasks = tasks.split('%').next().unwrap_or_default();
    let mut keys = Vec::new();
    for part in tasks.split(',') {
        let (first, last) = part.split_once('-').unwrap_or((part, part));
        if let (Ok(first), Ok(last)) = (first.parse::<u64>(), last.parse::<u64>()) {
            keys.extend((first..=last.min(first.saturating_add(1_000_000))).map(|task| (job.to_string(), Some(task))));
        }
    }
    keys
}

/// True for a state after which the job will not run again by itself.
pub fn ended(state: &str) -> bool {
    const RUNNING: [&str; 10] = ["PENDING", "RUNNING", "CONFIGURING", "COMPLETING", "SUSPENDED", "REQUEUED", "REQUEUE_FED", "REQUEUE_HOLD", "RESIZING", "SIGNALING"];
    !RUNNING.contains(&state) && !state.starts_with("STAGE")
}

/// Slurm's `--array` list of `indices` (ascending): `0-3`, `1,3,5-7`.
pub fn array_list(indices: &[u64]) -> String {
    let mut runs: Vec<(u64, u64)> = Vec::new();
    for &index in indices {
        match runs.last_mut() {
            Some((_, last)) if *last + 1 == index => *last = index,
            _ => runs.push((index, index)),
        }
    }
    runs.iter().map(|&(first, last)| if first == last { first.to_string() } else { format!("{first}-{last}") }).collect::<Vec<_>>().join(",")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn array_lists_are_slurms_ranges() {
        assert_eq!(array_list(&[0, 1, 2, 3]), "0-3");
        assert_eq!(array_list(&[1, 3, 5, 6, 7]), "1,3,5-7");
        assert_eq!(array_list(&[2]), "2");
    }

    #[test]
    fn job_ids_of_squeue_and_sacct_name_their_tasks() {
        let task = |job: &str, t: u64| (job.to_string(), Some(t));
        assert_eq!(job_keys("124"), vec![("124".to_string(), None)]);
        assert_eq!(job_keys("123_4"), vec![task("123", 4)]);
        assert_eq!(job_keys("123_[0-2,5%2]"), vec![task("123", 0), task("123", 1), task("123", 2), task("123", 5)]);
        assert!(ended("CANCELLED") && ended("FAILED") && ended("COMPLETED") && ended("TIMEOUT"));
        assert!(!ended("PENDING") && !ended("RUNNING") && !ended("COMPLETING"));
    }
}
