//! `skyfleet montecarlo SCENE`: fly a study (or one shard of it) and write its outcome table,
//! statistics, plots and the watch list's recording into one folder. A shard (`--shard I/K`,
//! or an array task's from its scheduler's environment, `montecarlo::shard_env`) is written
//! atomically with its study's manifest (`montecarlo::shard_dir`).
//!
//! Exit codes: 0 done, 1 a file could not be written, 2 bad input, 4
//! ([`EXIT_REQUIREMENT_FAILED`]) a requirement failed under `--fail-on-requirement` (every
//! file is written first), 130 interrupted.

use std::path::{Path, PathBuf};

use super::CliError;
use super::run::{EXIT_INTERRUPTED, Progress};
use crate::record::interrupt::InterruptFlag;
use crate::montecarlo::files::{Summary, summary_table};
use crate::montecarlo::requirements::requirements_table;
use crate::montecarlo::shard_dir::{Manifest, ShardWriter};
use crate::montecarlo::shard_env::{self, ShardSource};
use crate::montecarlo::{MonteCarloError, RunOptions, Study, analysis_plots, plots};

/// Exit code when a requirement fails under `--fail-on-requirement` (the files are written).
pub const EXIT_REQUIREMENT_FAILED: i32 = 4;

#[derive(clap::Args, Debug)]
pub struct MonteCarloArgs {
    /// The study scene (TOML with a [monte_carlo] section).
    scene: PathBuf,
    #[command(flatten)]
    overrides: StudyOverrides,
    /// Sampling plan: random, sobol or latin_hypercube (overrides `[monte_carlo] sampling`).
    #[arg(long)]
    sampling: Option<String>,
    /// Exit with code 4 when a requirement is not shown (after writing every file).
    #[arg(long)]
    fail_on_requirement: bool,
    /// Worker threads (overrides `SLURM_CPUS_PER_TASK`, then `[simulation] threads`).
    #[arg(long)]
    threads: Option<usize>,
    /// Output folder: outcomes.csv, summary.json, plots/, watch.mcap.
    #[arg(long, default_value = "montecarlo_out")]
    out: PathBuf,
    /// Fly only part I of K (e.g. 0/2); combine the parts with `skyfleet merge`.
    #[arg(long)]
    shard: Option<String>,
    /// Number of shards K of an array task whose index comes from its scheduler
    /// (JOB_COMPLETION_INDEX, AWS_BATCH_JOB_ARRAY_INDEX; Slurm's arrays state K themselves).
    #[arg(long, conflicts_with = "shard")]
    shards: Option<u64>,
    /// Do not draw plots.
    #[arg(long)]
    no_plots: bool,
    /// Do not record the watch list.
    #[arg(long)]
    no_record: bool,
    /// No progress output and no table.
    #[arg(long)]
    quiet: bool,
    /// Replace an `--out` folder that holds another study's results.
    #[arg(long)]
    force: bool,
}

/// A study's size and seed as the command line gives them (`montecarlo`, `slurm submit`).
#[derive(clap::Args, Debug)]
pub struct StudyOverrides {
    /// Number of samples (overrides `[monte_carlo] samples`).
    #[arg(long)]
    pub samples: Option<u64>,
    /// Master seed (overrides `[monte_carlo] seed`).
    #[arg(long)]
    pub seed: Option<u64>,
}

impl StudyOverrides {
    /// Reads and checks a study scene with these overrides; errors are one line (exit 2).
    pub fn load(&self, scene: &Path) -> Result<Study, CliError> {
        crate::analysis::load_study(scene, self.samples, self.seed, None).map_err(CliError::input)
    }
}

pub fn run(args: &MonteCarloArgs) -> Result<(), CliError> {
    let StudyOverrides { samples, seed } = args.overrides;
    let study = crate::analysis::load_study(&args.scene, samples, seed, args.sampling.as_deref()).map_err(CliError::input)?;
    let env = |name: &str| std::env::var(name).ok();
    let threads = match args.threads {
        Some(threads) => threads,
        None => shard_env::slurm_cpus_per_task(&env).map_err(CliError::input)?.unwrap_or(study.scene.file.simulation.threads),
    };
    crate::analysis::check_threads("--threads", threads).map_err(CliError::input)?;
    let (shard, source) = shard_env::resolve(args.shard.as_deref(), args.shards, &env).map_err(CliError::input)?;
    if shard.count > study.section.samples {
        let what = if source == ShardSource::Flag { format!("--shard {shard}") } else { format!("shard {shard} of {}", source.describe()) };
        return Err(CliError::input(format!("{what}: {} shards of {} samples would leave shards empty (at most {})", shard.count, study.section.samples, study.section.samples)));
    }
    // The shard's samples fly as one fleet: refuse one that cannot fit before allocating it.
    let range = shard.range(study.section.samples);
    super::memory::check_fleet_fits(&args.scene.display().to_string(), range.end - range.start)?;
    // Before the shard's temporary folder exists: a task cancelled from then on says so.
    let interrupt = InterruptFlag::install().map_err(|e| CliError::input(format!("cannot install the signal handler: {e}")))?;
    let manifest = Manifest::new(&study, shard);
    let writer = match shard.is_whole() {
        true => ShardWriter::begin_study(&args.out, manifest, args.force),
        false => ShardWriter::begin(&args.out, manifest),
    }
    .map_err(output_error)?;
    let folder = writer.folder().to_path_buf();
    let record = (!args.no_record && !study.section.watch.is_empty()).then(|| folder.join("watch.mcap"));
    let options = RunOptions { shard, record, interrupt: Some(interrupt), ..RunOptions::new(threads) };
    let dt_s = study.scene.file.simulation.dt_s;
    let progress = Progress::new(study.scene.steps(), args.quiet, &format!("× {} samples, ", range.end - range.start));
    let flown = study.run(&options, &mut |done, _| progress.update(done, done as f64 * dt_s));
    progress.finish();
    let results = match flown {
        Ok(results) => results,
        Err(error) => return Err(unfinished(error, writer, &args.out)),
    };
    let table = results.table();
    let summary = table.write(&folder, shard).map_err(output_error)?;
    results.fan.write(&folder).map_err(output_error)?;
    let mut plotted = 0;
    if !args.no_plots {
        let plots_folder = folder.join("plots");
        plotted += plots::histograms(&table, &plots::study_name(&args.scene), &plots_folder).map_err(output_error)?.len();
        plotted += plots::fans(&results.fan, &plots_folder).map_err(output_error)?.len();
        plotted += analysis_plots::analysis_plots(&table, &plots_folder).map_err(output_error)?.len();
    }
    let recording = results.recording.as_ref().map(|r| args.out.join(r.path.strip_prefix(&folder).unwrap_or(&r.path)));
    writer.commit().map_err(output_error)?;
    if args.quiet {
        return requirements_verdict(&summary, args.fail_on_requirement);
    }
    print!("{}{}", summary_table(&summary), requirements_table(&summary.requirements));
    let timing = &results.timing;
    println!(
        "{}: {} samples{} ({} flown), {} steps, built in {:.2} s, flown in {:.2} s ({:.2} M aircraft-steps/s, {threads} threads)",
        study.scene.path.display(),
        range.end - range.start,
        match source {
            ShardSource::Whole => String::new(),
            ShardSource::Flag => format!(" of {} (shard {shard})", study.section.samples),
            from => format!(" of {} (shard {shard} of {})", study.section.samples, from.describe()),
        },
        timing.aircraft,
        timing.steps,
        timing.build_s,
        timing.fly_s,
        timing.aircraft_steps_per_s() / 1e6
    );
    for status in &summary.statuses {
        if status.count > 0 && status.status != "flying" {
            println!("  {:<16} {:>8}", status.status, status.count);
        }
    }
    for (index, message) in &results.rejections {
        println!("  sample {index} not flown: {message}");
    }
    println!("wrote {}/outcomes.csv, summary.json, fan.json and {plotted} plot files{}", args.out.display(), match (&recording, &results.recording) {
        (Some(path), Some(r)) => format!(", {} ({} bytes)", path.display(), r.bytes),
        _ => String::new(),
    });
    requirements_verdict(&summary, args.fail_on_requirement)
}

/// With `fail`, an error (exit code [`EXIT_REQUIREMENT_FAILED`]) naming the requirements that
/// were not shown.
pub(super) fn requirements_verdict(summary: &Summary, fail: bool) -> Result<(), CliError> {
    let failed: Vec<String> = summary.requirements.iter().filter(|r| !r.pass).map(|r| format!("`{}` (lower bound {:.5} < {})", r.name, r.lower_bound, r.required_probability)).collect();
    if !fail || failed.is_empty() {
        return Ok(());
    }
    Err(CliError { message: format!("{} of {} requirements not shown: {}", failed.len(), summary.requirements.len(), failed.join(", ")), exit_code: EXIT_REQUIREMENT_FAILED })
}

/// A study that did not finish: an input error leaves nothing; an interrupted whole study
/// takes `out`'s name unless that holds an earlier result, which it never replaces; any
/// other failure keeps what was written (a recording to `skyfleet recover`) where it is.
fn unfinished(error: MonteCarloError, writer: ShardWriter, out: &Path) -> CliError {
    let folder = writer.folder().to_path_buf();
    let (message, exit_code) = match &error {
        MonteCarloError::Input(_) | MonteCarloError::Scene(_) => {
            writer.abandon();
            return output_error(error);
        }
        MonteCarloError::Interrupted { .. } => match writer.commit_interrupted() {
            Ok(kept) if kept == folder && out.exists() => (format!("{error}; {} keeps its earlier results", out.display()), EXIT_INTERRUPTED),
            Ok(kept) if kept == folder => (error.to_string(), EXIT_INTERRUPTED),
            Ok(kept) => (error.to_string().replace(&folder.display().to_string(), &kept.display().to_string()), EXIT_INTERRUPTED),
            Err(commit) => (format!("{error}; {commit}"), EXIT_INTERRUPTED),
        },
        _ => (format!("{error} (what was written stays in {})", folder.display()), 1),
    };
    CliError { message, exit_code }
}

/// A failure to write what was flown (exit 1), or a refused output folder (bad input, 2).
fn output_error(error: MonteCarloError) -> CliError {
    let exit_code = if matches!(error, MonteCarloError::Input(_)) { super::EXIT_INPUT_ERROR } else { 1 };
    CliError { message: error.to_string(), exit_code }
}

