//! The one-shot computations of `skyfleet trim`, `linearize` and `atmosphere` as data: the
//! command line prints them and the Python bindings (`python/`) hand them to Python, so both
//! show the same numbers from one source.
//!
//! - [`trim`]: a flight condition, its trim and the trim's named results (`trim --json`).
//! - [`linearize`]: the named matrices and modes about a trim (`linearize --json`).
//! - [`atmosphere`]: the ISA and airspeed table at altitudes (and Mach numbers).
//! - [`expectations`]: a scene's `[[expect]]` entries measured on a run, judged.
//! - [`measure`]: period, damping ratio, time constant, crossing times of a sampled signal.

pub mod atmosphere;
pub mod expectations;
pub mod linearize;
pub mod measure;
pub mod trim;

/// Why a computation gave no answer; the CLI maps the kinds to exit codes 2 and 3.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AnalysisError {
    /// Bad input: arguments, an aircraft file, a malformed request.
    #[error("{0}")]
    Input(String),
    /// A well-formed request with no equilibrium.
    #[error("{0}")]
    NoEquilibrium(String),
}

/// Reads and checks a study scene with the size, seed and sampling plan given in place of
/// the scene's (`skyfleet montecarlo --samples --seed --sampling`, `skyfleet.montecarlo`);
/// errors are one line.
pub fn load_study(scene: &std::path::Path, samples: Option<u64>, seed: Option<u64>, sampling: Option<&str>) -> Result<crate::montecarlo::Study, String> {
    let loaded = crate::scene::load(scene).map_err(|e| e.to_string())?;
    let mut study = crate::montecarlo::Study::from_scene(loaded).map_err(|e| e.to_string())?;
    study.override_run(samples, seed).map_err(|e| e.to_string())?;
    if let Some(plan) = sampling {
        let plan = crate::montecarlo::sampling::SamplingPlan::parse(plan).map_err(|m| format!("--{m}"))?;
        study.override_sampling(plan).map_err(|e| e.to_string())?;
    }
    Ok(study)
}

/// Worker threads outside [1, 256] are refused, with the option's name.
pub fn check_threads(option: &str, threads: usize) -> Result<usize, String> {
    match (1..=256).contains(&threads) {
        true => Ok(threads),
        false => Err(format!("{option} {threads} is outside [1, 256]")),
    }
}
