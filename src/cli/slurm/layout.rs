//! A study's folder on the cluster, and the record of what was submitted into it:
//!
//! ```text
//! DIR/slurm/study.json            the study (scene, samples, seed, shards, its hash) and every submission's job ids
//! DIR/slurm/shards.sbatch         the array job: one task per shard
//! DIR/slurm/resubmit-N.sbatch     the array job of the N-th `skyfleet slurm resubmit`
//! DIR/slurm/merge.sbatch          the merge job (afterok on the array)
//! DIR/slurm/logs/                 shard-I.job-J.log, merge.job-J.log
//! DIR/shards/shard-I/             shard I, once complete (.shard-I.part-… while it flies)
//! DIR/outcomes.csv, summary.json, fan.json, plots/, watch.mcap   the merged study
//! ```

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::cli::CliError;

/// Where everything of one submitted study lives.
#[derive(Clone, Debug)]
pub struct Layout {
    pub out: PathBuf,
}

impl Layout {
    pub fn slurm(&self) -> PathBuf {
        self.out.join("slurm")
    }

    pub fn record(&self) -> PathBuf {
        self.slurm().join("study.json")
    }

    pub fn logs(&self) -> PathBuf {
        self.slurm().join("logs")
    }

    pub fn shards(&self) -> PathBuf {
        self.out.join("shards")
    }

    /// The folder of shard `index` (the array task's `--out`).
    pub fn shard(&self, index: u64) -> PathBuf {
        self.shards().join(format!("shard-{index}"))
    }

    /// The array job script of submission `number` (0: the first, then the resubmissions).
    pub fn array_script(&self, number: usize) -> PathBuf {
        match number {
            0 => self.slurm().join("shards.sbatch"),
            n => self.slurm().join(format!("resubmit-{n}.sbatch")),
        }
    }

    pub fn merge_script(&self) -> PathBuf {
        self.slurm().join("merge.sbatch")
    }

    /// The log of shard `index` as flown by array job `job`.
    pub fn shard_log(&self, index: u64, job: &str) -> PathBuf {
        self.logs().join(format!("shard-{index}.job-{job}.log"))
    }

    /// The hidden temporary folders of shard `index` (tasks that flew it and did not finish).
    pub fn unfinished(&self, index: u64) -> Vec<PathBuf> {
        let prefix = format!(".shard-{index}.part-");
        let Ok(entries) = std::fs::read_dir(self.shards()) else { return Vec::new() };
        let mut found: Vec<PathBuf> = entries.flatten().filter(|e| e.file_name().to_string_lossy().starts_with(&prefix)).map(|e| e.path()).collect();
        found.sort();
        found
    }
}

/// `DIR/slurm/study.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StudyRecord {
    /// The study's hash (`montecarlo::shard_dir::study_id`).
    pub study: String,
    /// The scene, absolute.
    pub scene: PathBuf,
    pub samples: u64,
    pub seed: u64,
    pub shards: u64,
    /// `--threads` (each task's `--cpus-per-task`), if given.
    pub threads: Option<usize>,
    /// The binary the job scripts run.
    pub skyfleet: PathBuf,
    pub sbatch_options: Vec<String>,
    /// Every submission, in order: empty after a dry run.
    pub submissions: Vec<Submission>,
}

/// One `sbatch` of an array of shards and of the merge after it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Submission {
    pub array_job: Option<String>,
    /// `None` when sbatch refused the merge after taking the array.
    pub merge_job: Option<String>,
    /// The shards the array flies (none when only the merge was submitted again).
    pub shards: Vec<u64>,
}

impl StudyRecord {
    /// Reads `DIR/slurm/study.json`; `None` when the folder has none.
    pub fn read(layout: &Layout) -> Result<Option<StudyRecord>, CliError> {
        let path = layout.record();
        match std::fs::read_to_string(&path) {
            Ok(text) => serde_json::from_str(&text).map(Some).map_err(|e| CliError::input(format!("{}: {e}", path.display()))),
            Err(error) if error.kind() == std::io::ErrorKind::NotFound => Ok(None),
            Err(error) => Err(CliError::input(format!("{}: {error}", path.display()))),
        }
    }

    /// Reads the record of a folder that must hold one.
    pub fn require(layout: &Layout) -> Result<StudyRecord, CliError> {
        Self::read(layout)?.ok_or_else(|| {
            CliError::input(format!("{} has no slurm/study.json: not a folder of `skyfleet slurm submit`", layout.out.display()))
        })
    }

    /// Writes it (a temporary file renamed, so a reader never sees half a record).
    pub fn write(&self, layout: &Layout) -> Result<(), CliError> {
        let path = layout.record();
        let text = serde_json::to_string_pretty(self).map_err(|e| write_error(&path, e))? + "\n";
        let part = path.with_extension("json.part");
        std::fs::write(&part, text).map_err(|e| write_error(&part, e))?;
        std::fs::rename(&part, &path).map_err(|e| write_error(&path, e))
    }

    /// The latest submission whose array flies `shard`, with its array job.
    pub fn latest_for(&self, shard: u64) -> Option<&str> {
        self.submissions.iter().rev().find(|s| s.shards.contains(&shard)).and_then(|s| s.array_job.as_deref())
    }

    /// Every job id submitted for this study.
    pub fn jobs(&self) -> Vec<String> {
        self.submissions.iter().flat_map(|s| s.array_job.iter().chain(&s.merge_job)).cloned().collect()
    }

    /// "SCENE, N samples, seed S, K shards (study ID)".
    pub fn describe(&self) -> String {
        format!("{}, {} samples, seed {}, {} shards (study {})", self.scene.display(), self.samples, self.seed, self.shards, self.study)
    }
}

pub fn write_error(path: &Path, error: impl std::fmt::Display) -> CliError {
    CliError { message: format!("cannot write {}: {error}", path.display()), exit_code: 1 }
}
