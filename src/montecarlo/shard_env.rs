//! Which shard of a study this process flies when a scheduler started it as one task of an
//! array, read from the scheduler's environment variables (`docs/cluster.md`):
//!
//! - Slurm job arrays: shard `SLURM_ARRAY_TASK_ID − SLURM_ARRAY_TASK_MIN` of
//!   `SLURM_ARRAY_TASK_COUNT` (the array must be contiguous: `--array=0-(K-1)` or any
//!   `A-B` without a step);
//! - Kubernetes Indexed Jobs: shard `JOB_COMPLETION_INDEX` of `--shards K` (the Job's
//!   `completions`, which Kubernetes does not put in the environment);
//! - AWS Batch array jobs: shard `AWS_BATCH_JOB_ARRAY_INDEX` of `AWS_BATCH_JOB_ARRAY_SIZE`
//!   (or of `--shards K`).
//!
//! An explicit `--shard I/K` wins over all of them. `--shards K`, where the scheduler also
//! states the count, must agree with it. Errors are one line naming the variables.

use super::Shard;

/// Where a run's shard came from, for the run's report.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShardSource {
    /// No shard: the whole study.
    Whole,
    /// `--shard I/K`.
    Flag,
    Slurm,
    Kubernetes,
    AwsBatch,
}

impl ShardSource {
    /// What gave the shard, for a report: "the Slurm array", ….
    pub fn describe(self) -> &'static str {
        match self {
            ShardSource::Whole => "the whole study",
            ShardSource::Flag => "--shard",
            ShardSource::Slurm => "the Slurm array",
            ShardSource::Kubernetes => "the Kubernetes Indexed Job",
            ShardSource::AwsBatch => "the AWS Batch array",
        }
    }
}

/// The variables each scheduler sets in an array task (the first one marks the scheduler).
const SLURM: [&str; 5] = ["SLURM_ARRAY_TASK_ID", "SLURM_ARRAY_TASK_MIN", "SLURM_ARRAY_TASK_COUNT", "SLURM_ARRAY_TASK_MAX", "SLURM_ARRAY_TASK_STEP"];
const KUBERNETES_INDEX: &str = "JOB_COMPLETION_INDEX";
const AWS_BATCH: [&str; 2] = ["AWS_BATCH_JOB_ARRAY_INDEX", "AWS_BATCH_JOB_ARRAY_SIZE"];

/// The shard to fly: `--shard` if given, else one from an array task's environment
/// (`env` looks a variable up: `std::env::var` in the program, a table in tests), else the
/// whole study. `shards` is `--shards K`.
pub fn resolve(shard_flag: Option<&str>, shards: Option<u64>, env: &dyn Fn(&str) -> Option<String>) -> Result<(Shard, ShardSource), String> {
    if let Some(text) = shard_flag {
        return Shard::parse(text).map(|shard| (shard, ShardSource::Flag));
    }
    if shards == Some(0) {
        return Err("--shards 0: a study has at least one shard".into());
    }
    let present: Vec<&str> = [SLURM[0], KUBERNETES_INDEX, AWS_BATCH[0]].into_iter().filter(|name| env(name).is_some()).collect();
    match present.as_slice() {
        [] => match shards {
            Some(count) => Err(format!(
                "--shards {count} needs the shard index from {}, {KUBERNETES_INDEX} or {} (an array task), or give --shard I/{count}",
                SLURM[0], AWS_BATCH[0]
            )),
            None => Ok((Shard::WHOLE, ShardSource::Whole)),
        },
        [name] if *name == SLURM[0] => slurm(shards, env).map(|shard| (shard, ShardSource::Slurm)),
        [name] if *name == KUBERNETES_INDEX => kubernetes(shards, env).map(|shard| (shard, ShardSource::Kubernetes)),
        [_] => aws_batch(shards, env).map(|shard| (shard, ShardSource::AwsBatch)),
        several => Err(format!("{} are set together: which scheduler started this task? Give --shard I/K", several.join(" and "))),
    }
}

/// A variable as a whole number, naming it and its value when it is not one.
fn number(env: &dyn Fn(&str) -> Option<String>, name: &str) -> Result<Option<u64>, String> {
    env(name).map(|text| text.trim().parse::<u64>().map_err(|_| format!("{name}={text} is not a whole number ≥ 0"))).transpose()
}

fn required(env: &dyn Fn(&str) -> Option<String>, name: &str, because: &str) -> Result<u64, String> {
    number(env, name)?.ok_or_else(|| format!("{name} is not set, but {because} is: give --shard I/K"))
}

/// A shard index and count from the environment, checked against each other and `--shards`.
fn shard(index: u64, count: u64, what: &str, shards: Option<u64>, count_from: &str) -> Result<Shard, String> {
    if let Some(flag) = shards
        && flag != count
    {
        return Err(format!("--shards {flag} disagrees with {count_from}={count}"));
    }
    if count == 0 || index >= count {
        return Err(format!("{what} gives shard {index} of {count}, outside [0, {count})"));
    }
    Ok(Shard { index, count })
}

fn slurm(shards: Option<u64>, env: &dyn Fn(&str) -> Option<String>) -> Result<Shard, String> {
    let [id_name, min_name, count_name, max_name, step_name] = SLURM;
    let id = required(env, id_name, id_name)?;
    let min = required(env, min_name, id_name)?;
    let count = required(env, count_name, id_name)?;
    let step = number(env, step_name)?.unwrap_or(1);
    let max = number(env, max_name)?;
    let contiguous = step == 1 && max.is_none_or(|max| max.checked_sub(min).is_some_and(|span| span + 1 == count));
    if !contiguous {
        let max = max.map_or("unset".to_string(), |m| m.to_string());
        return Err(format!(
            "the Slurm array is not contiguous ({min_name}={min}, {max_name}={max}, {count_name}={count}, {step_name}={step}): submit --array=0-{} or give --shard I/K",
            count.saturating_sub(1)
        ));
    }
    let index = id.checked_sub(min).ok_or_else(|| format!("{id_name}={id} is below {min_name}={min}"))?;
    shard(index, count, &format!("{id_name}={id} − {min_name}={min}"), shards, count_name)
}

fn kubernetes(shards: Option<u64>, env: &dyn Fn(&str) -> Option<String>) -> Result<Shard, String> {
    let index = required(env, KUBERNETES_INDEX, KUBERNETES_INDEX)?;
    let count = shards.ok_or_else(|| format!("{KUBERNETES_INDEX}={index} is set (a Kubernetes Indexed Job): give --shards K, the Job's completions"))?;
    shard(index, count, &format!("{KUBERNETES_INDEX}={index}"), None, "--shards")
}

fn aws_batch(shards: Option<u64>, env: &dyn Fn(&str) -> Option<String>) -> Result<Shard, String> {
    let [index_name, size_name] = AWS_BATCH;
    let index = required(env, index_name, index_name)?;
    match (number(env, size_name)?, shards) {
        (Some(size), _) => shard(index, size, &format!("{index_name}={index}"), shards, size_name),
        (None, Some(count)) => shard(index, count, &format!("{index_name}={index}"), None, "--shards"),
        (None, None) => Err(format!("{index_name}={index} is set but {size_name} is not: give --shards K, the array's size")),
    }
}

/// The worker threads a scheduler gave this task: `SLURM_CPUS_PER_TASK`, set when the job
/// asked for `--cpus-per-task`. `None` when it is not set.
pub fn slurm_cpus_per_task(env: &dyn Fn(&str) -> Option<String>) -> Result<Option<usize>, String> {
    const NAME: &str = "SLURM_CPUS_PER_TASK";
    env(NAME).map(|text| text.trim().parse::<usize>().ok().filter(|n| *n >= 1).ok_or_else(|| format!("{NAME}={text} is not a whole number ≥ 1"))).transpose()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Resolves with only the given variables set.
    fn with(vars: &[(&str, &str)], flag: Option<&str>, shards: Option<u64>) -> Result<(Shard, ShardSource), String> {
        let table: Vec<(String, String)> = vars.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect();
        resolve(flag, shards, &move |name| table.iter().find(|(k, _)| k == name).map(|(_, v)| v.clone()))
    }

    fn slurm_task<'a>(id: &'a str, min: &'a str, max: &'a str, count: &'a str) -> [(&'static str, &'a str); 5] {
        [("SLURM_ARRAY_TASK_ID", id), ("SLURM_ARRAY_TASK_MIN", min), ("SLURM_ARRAY_TASK_MAX", max), ("SLURM_ARRAY_TASK_COUNT", count), ("SLURM_ARRAY_TASK_STEP", "1")]
    }

    #[test]
    fn a_slurm_array_task_flies_its_offset_in_the_array() {
        let task = slurm_task("2", "0", "3", "4");
        assert_eq!(with(&task, None, None), Ok((Shard { index: 2, count: 4 }, ShardSource::Slurm)));
        // An array numbered from 1 (--array=1-4): task 4 is the last shard.
        let task = slurm_task("4", "1", "4", "4");
        assert_eq!(with(&task, None, None), Ok((Shard { index: 3, count: 4 }, ShardSource::Slurm)));
        // --shards agreeing with the array is accepted, disagreeing is an error.
        assert_eq!(with(&task, None, Some(4)).map(|r| r.0), Ok(Shard { index: 3, count: 4 }));
        assert_eq!(with(&task, None, Some(5)), Err("--shards 5 disagrees with SLURM_ARRAY_TASK_COUNT=4".into()));
    }

    #[test]
    fn an_explicit_shard_wins_over_the_environment() {
        let task = slurm_task("2", "0", "3", "4");
        assert_eq!(with(&task, Some("1/3"), None), Ok((Shard { index: 1, count: 3 }, ShardSource::Flag)));
        assert_eq!(with(&[], None, None), Ok((Shard::WHOLE, ShardSource::Whole)));
    }

    #[test]
    fn inconsistent_slurm_variables_are_one_line_errors() {
        // A stepped array (--array=0-6:2) or one with gaps (--array=1,3): no contiguous shards.
        let stepped = [("SLURM_ARRAY_TASK_ID", "2"), ("SLURM_ARRAY_TASK_MIN", "0"), ("SLURM_ARRAY_TASK_MAX", "6"), ("SLURM_ARRAY_TASK_COUNT", "4"), ("SLURM_ARRAY_TASK_STEP", "2")];
        assert_eq!(
            with(&stepped, None, None),
            Err("the Slurm array is not contiguous (SLURM_ARRAY_TASK_MIN=0, SLURM_ARRAY_TASK_MAX=6, SLURM_ARRAY_TASK_COUNT=4, SLURM_ARRAY_TASK_STEP=2): submit --array=0-3 or give --shard I/K".into())
        );
        let gaps = slurm_task("3", "1", "3", "2");
        assert!(with(&gaps, None, None).unwrap_err().starts_with("the Slurm array is not contiguous (SLURM_ARRAY_TASK_MIN=1, SLURM_ARRAY_TASK_MAX=3, SLURM_ARRAY_TASK_COUNT=2"));
        let outside = [("SLURM_ARRAY_TASK_ID", "9"), ("SLURM_ARRAY_TASK_MIN", "0"), ("SLURM_ARRAY_TASK_COUNT", "4")];
        assert_eq!(with(&outside, None, None), Err("SLURM_ARRAY_TASK_ID=9 − SLURM_ARRAY_TASK_MIN=0 gives shard 9 of 4, outside [0, 4)".into()));
        let below = [("SLURM_ARRAY_TASK_ID", "0"), ("SLURM_ARRAY_TASK_MIN", "1"), ("SLURM_ARRAY_TASK_COUNT", "4")];
        assert_eq!(with(&below, None, None), Err("SLURM_ARRAY_TASK_ID=0 is below SLURM_ARRAY_TASK_MIN=1".into()));
        let no_count = [("SLURM_ARRAY_TASK_ID", "0"), ("SLURM_ARRAY_TASK_MIN", "0")];
        assert_eq!(with(&no_count, None, None), Err("SLURM_ARRAY_TASK_COUNT is not set, but SLURM_ARRAY_TASK_ID is: give --shard I/K".into()));
        let text = [("SLURM_ARRAY_TASK_ID", "two"), ("SLURM_ARRAY_TASK_MIN", "0"), ("SLURM_ARRAY_TASK_COUNT", "4")];
        assert_eq!(with(&text, None, None), Err("SLURM_ARRAY_TASK_ID=two is not a whole number ≥ 0".into()));
    }

    #[test]
    fn a_kubernetes_indexed_job_needs_its_completions_as_shards() {
        assert_eq!(with(&[("JOB_COMPLETION_INDEX", "3")], None, Some(8)), Ok((Shard { index: 3, count: 8 }, ShardSource::Kubernetes)));
        assert_eq!(
            with(&[("JOB_COMPLETION_INDEX", "3")], None, None),
            Err("JOB_COMPLETION_INDEX=3 is set (a Kubernetes Indexed Job): give --shards K, the Job's completions".into())
        );
        assert_eq!(with(&[("JOB_COMPLETION_INDEX", "8")], None, Some(8)), Err("JOB_COMPLETION_INDEX=8 gives shard 8 of 8, outside [0, 8)".into()));
    }

    #[test]
    fn an_aws_batch_child_job_takes_the_arrays_size() {
        let child = [("AWS_BATCH_JOB_ARRAY_INDEX", "5"), ("AWS_BATCH_JOB_ARRAY_SIZE", "10")];
        assert_eq!(with(&child, None, None), Ok((Shard { index: 5, count: 10 }, ShardSource::AwsBatch)));
        assert_eq!(with(&child, None, Some(12)), Err("--shards 12 disagrees with AWS_BATCH_JOB_ARRAY_SIZE=10".into()));
        assert_eq!(with(&child[..1], None, Some(6)), Ok((Shard { index: 5, count: 6 }, ShardSource::AwsBatch)));
        assert_eq!(with(&child[..1], None, None), Err("AWS_BATCH_JOB_ARRAY_INDEX=5 is set but AWS_BATCH_JOB_ARRAY_SIZE is not: give --shards K, the array's size".into()));
    }

    #[test]
    fn shards_without_an_index_or_two_schedulers_at_once_are_errors() {
        assert_eq!(
            with(&[], None, Some(4)),
            Err("--shards 4 needs the shard index from SLURM_ARRAY_TASK_ID, JOB_COMPLETION_INDEX or AWS_BATCH_JOB_ARRAY_INDEX (an array task), or give --shard I/4".into())
        );
        assert_eq!(with(&[], None, Some(0)), Err("--shards 0: a study has at least one shard".into()));
        let both = [("SLURM_ARRAY_TASK_ID", "1"), ("JOB_COMPLETION_INDEX", "1")];
        assert_eq!(with(&both, None, None), Err("SLURM_ARRAY_TASK_ID and JOB_COMPLETION_INDEX are set together: which scheduler started this task? Give --shard I/K".into()));
    }

    #[test]
    fn slurm_cpus_per_task_gives_the_threads() {
        assert_eq!(slurm_cpus_per_task(&|_| Some("8".into())), Ok(Some(8)));
        assert_eq!(slurm_cpus_per_task(&|_| None), Ok(None));
        assert_eq!(slurm_cpus_per_task(&|_| Some("0".into())), Err("SLURM_CPUS_PER_TASK=0 is not a whole number ≥ 1".into()));
    }
}
