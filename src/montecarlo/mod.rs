//! Monte Carlo studies: thousands to millions of dispersed variants of one flight, flown as
//! one fleet (one entity per sample), with outcome metrics and their statistics. The scene
//! syntax and the outputs are documented in `docs/montecarlo.md`.
//!
//! - [`spec`]: the `[monte_carlo]` section as serde types.
//! - [`dispersion`]: distributions, per-sample streams (ChaCha8, stream = sample index),
//!   the Gaussian copula for correlations.
//! - [`paths`]: dispersion paths into the aircraft definition and the fleet group.
//! - [`outcomes`]: built-in and declared outcome metrics (tracked by [`tracker`]).
//! - [`study`]: checking a scene, building the samples, flying them.
//! - [`stats`]: count, mean, std, min, percentiles (type 7), max.
//! - [`files`]: `outcomes.csv`, `summary.json`, merging shards.
//! - [`fan`]: the trajectory fan's data, `fan.json`, merging shards' fans.
//! - [`shard_dir`]: a shard's folder, written atomically with its study's manifest; the
//!   checks `merge` makes on a set of them.
//! - [`shard_env`]: the shard of an array task, from Slurm's, Kubernetes' or AWS Batch's
//!   environment variables.
//! - [`plots`]: histograms and trajectory fans (PNG and SVG).
//! - [`sampling`]: sampling plans: random, Owen-scrambled Sobol, Latin hypercube.
//! - [`analysis`]: the study's questions (sampling plan, requirements, main outcomes),
//!   from the scene or a shard's summary.
//! - [`requirements`]: requirements judged with Clopper–Pearson bounds and Wilks counts.
//! - [`intervals`]: confidence intervals of means, percentiles and probabilities.
//! - [`sensitivity`]: Spearman rank correlations of inputs and outcomes.
//! - [`convergence`]: running estimates against the sample count.
//! - [`analysis_plots`]: convergence, requirement and sensitivity plots.

pub mod analysis;
pub mod analysis_plots;
pub mod convergence;
pub mod dispersion;
pub mod fan;
pub mod files;
pub mod outcomes;
pub mod intervals;
pub mod normal_quantile;
pub mod students_t_quantile;
pub mod paths;
pub mod plots;
pub mod requirements;
pub mod sampling;
pub mod sensitivity;
pub mod shard_dir;
pub mod standard_normal;
pub mod shard_env;
pub mod spec;
pub mod stats;
pub mod study;
pub mod tracker;

pub use study::{RunOptions, SampleRow, Study, StudyResults};

use std::ops::Range;

/// Why a study could not be flown or written.
#[derive(Debug, thiserror::Error)]
pub enum MonteCarloError {
    #[error("{0}")]
    Scene(#[from] crate::scene::SceneError),
    #[error("{0}")]
    Input(String),
    #[error("recording: {0}")]
    Record(String),
    #[error("{path}: {message}")]
    File { path: String, message: String },
    #[error("merge: {0}")]
    Merge(String),
    #[error("plot {path}: {message}")]
    Plot { path: String, message: String },
    /// Stopped by SIGINT/SIGTERM at a step boundary: the watch recording (if any) is
    /// finished and readable; no outcomes exist, because no sample reached the end.
    #[error("interrupted at t = {time_s:.2} s of {duration_s:.2} s; {}no outcomes written", recording.as_ref().map_or(String::new(), |path| format!("{path} is complete; ")))]
    Interrupted { time_s: f64, duration_s: f64, recording: Option<String> },
}

/// Part `index` of `count` of a study: the contiguous samples
/// [⌊index·N/count⌋, ⌊(index+1)·N/count⌋).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub index: u64,
    pub count: u64,
}

impl Shard {
    /// The whole study.
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    /// Parses `I/K` with 0 ≤ I < K.
    pub fn parse(text: &str) -> Result<Self, String> {
        let bad = || format!("--shard '{text}' is not I/K with 0 ≤ I < K (e.g. 0/2)");
        let (index, count) = text.split_once('/').ok_or_else(bad)?;
        let (index, count): (u64, u64) = (index.trim().parse().map_err(|_| bad())?, count.trim().parse().map_err(|_| bad())?);
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    /// The sample indices of this shard of a study of `samples`.
    pub fn range(&self, samples: u64) -> Range<u64> {
        let bound = |i: u64| (u128::from(i) * u128::from(samples) / u128::from(self.count)) as u64;
        bound(self.index)..bound(self.index + 1)
    }

    /// True for the whole study.
    pub fn is_whole(&self) -> bool {
        self.count == 1
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}
