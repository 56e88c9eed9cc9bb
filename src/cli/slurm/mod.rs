//! `skyfleet slurm submit|status|resubmit`: a Monte Carlo study on a Slurm cluster, as an
//! array job of shards and a merge job after it (`docs/cluster.md`). Everything lives in the
//! study's folder ([`layout`]); the scripts are plain `sbatch` scripts ([`scripts`]).

mod layout;
mod scheduler;
mod scripts;
mod status;

use std::path::{Path, PathBuf};

use layout::{Layout, StudyRecord, Submission, write_error};
use status::State;

use super::CliError;
use super::montecarlo::StudyOverrides;
use crate::montecarlo::shard_dir::study_id;

#[derive(clap::Args, Debug)]
pub struct SlurmArgs {
    #[command(subcommand)]
    command: SlurmCommand,
}

#[derive(clap::Subcommand, Debug)]
enum SlurmCommand {
    /// Write the job scripts of a study into DIR/slurm/ and submit them: an array job of K
    /// shards and a merge job after it.
    Submit(SubmitArgs),
    /// Each shard of a submitted study: done, running, failed or missing; and the merge.
    Status(StatusArgs),
    /// Fly again the shards that are not done (failed or missing), then the merge.
    Resubmit(ResubmitArgs),
}

#[derive(clap::Args, Debug)]
struct SubmitArgs {
    /// The study scene (TOML with a [monte_carlo] section).
    scene: PathBuf,
    /// Number of shards K: the array's tasks (1 to the number of samples).
    #[arg(long)]
    shards: u64,
    /// The study's folder: slurm/ (scripts, logs), shards/, then the merged files.
    #[arg(long)]
    out: PathBuf,
    #[command(flatten)]
    overrides: StudyOverrides,
    /// Threads per task: each task asks for --cpus-per-task=T (default: the task flies on
    /// SLURM_CPUS_PER_TASK threads if set, else the scene's `[simulation] threads`).
    #[arg(long)]
    threads: Option<usize>,
    /// An sbatch option for both jobs, e.g. --sbatch-option=--partition=short (repeatable).
    #[arg(long = "sbatch-option", value_name = "OPT", allow_hyphen_values = true)]
    sbatch_options: Vec<String>,
    /// The skyfleet binary the jobs run, absolute (default: this one).
    #[arg(long)]
    skyfleet: Option<PathBuf>,
    /// Write the scripts and print them with the commands that would submit them; submit nothing.
    #[arg(long)]
    dry_run: bool,
}

#[derive(clap::Args, Debug)]
struct StatusArgs {
    /// The study's folder (`--out` of `skyfleet slurm submit`).
    dir: PathBuf,
    /// The report as one JSON object.
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args, Debug)]
struct ResubmitArgs {
    /// The study's folder (`--out` of `skyfleet slurm submit`).
    dir: PathBuf,
    /// Write the array script and print it; submit nothing.
    #[arg(long)]
    dry_run: bool,
}

pub fn run(args: &SlurmArgs) -> Result<(), CliError> {
    match &args.command {
        SlurmCommand::Submit(args) => submit(args),
        SlurmCommand::Status(args) => status(args),
        SlurmCommand::Resubmit(args) => resubmit(args),
    }
}

fn submit(args: &SubmitArgs) -> Result<(), CliError> {
    let study = args.overrides.load(&args.scene)?;
    let samples = study.section.samples;
    if !(1..=samples).contains(&args.shards) {
        return Err(CliError::input(format!("--shards {} is outside [1, {samples}] (at most one shard per sample of the study's {samples})", args.shards)));
    }
    if let Some(threads) = args.threads.filter(|t| !(1..=256).contains(t)) {
        return Err(CliError::input(format!("--threads {threads} is outside [1, 256]")));
    }
    check_sbatch_options(&args.sbatch_options, args.threads.is_some())?;
    let skyfleet = skyfleet_binary(args.skyfleet.as_deref())?;
    let layout = Layout { out: absolute("--out", &args.out)? };
    plain_path("--out", &layout.out)?;
    let id = study_id(&study);
    check_out_folder(&layout, &id)?;
    if !args.dry_run {
        scheduler::require("sbatch")?;
    }
    let scene = std::fs::canonicalize(&args.scene).map_err(|e| CliError::input(format!("{}: {e}", args.scene.display())))?;
    let record = StudyRecord {
        study: id,
        scene,
        samples,
        seed: study.section.seed,
        shards: args.shards,
        threads: args.threads,
        skyfleet,
        sbatch_options: args.sbatch_options.clone(),
        submissions: Vec::new(),
    };
    let shards: Vec<u64> = (0..args.shards).collect();
    write_scripts(&layout, &record, 0, &shards)?;
    record.write(&layout)?;
    if args.dry_run {
        print_dry_run(&layout, 0);
        return Ok(());
    }
    submit_jobs(&layout, record, 0, &shards)
}

fn status(args: &StatusArgs) -> Result<(), CliError> {
    let layout = Layout { out: absolute("DIR", &args.dir)? };
    let record = StudyRecord::require(&layout)?;
    let report = status::collect(&layout, &record);
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report).map_err(|e| CliError { message: e.to_string(), exit_code: 1 })?);
    } else {
        status::print(&layout, &record, &report);
    }
    Ok(())
}

fn resubmit(args: &ResubmitArgs) -> Result<(), CliError> {
    let layout = Layout { out: absolute("DIR", &args.dir)? };
    let record = StudyRecord::require(&layout)?;
    let study = StudyOverrides { samples: Some(record.samples), seed: Some(record.seed) }.load(&record.scene)?;
    if study_id(&study) != record.study {
        return Err(CliError::input(format!(
            "{} changed since the study was submitted (study {} then, {} now): its shards would not be one study; submit it anew into another folder",
            record.scene.display(),
            record.study,
            study_id(&study)
        )));
    }
    let report = status::collect(&layout, &record);
    if let Some(blocked) = report.shards.iter().find(|s| s.blocked) {
        return Err(CliError::input(format!("shard {}: {}", blocked.shard, blocked.detail)));
    }
    let running: Vec<String> = report.shards.iter().filter(|s| s.state == State::Running).map(|s| format!("shard {} (job {})", s.shard, s.job.as_deref().unwrap_or("?"))).collect();
    if !running.is_empty() {
        return Err(CliError::input(format!("still pending or running: {}; wait for them, or scancel them, then resubmit", running.join(", "))));
    }
    let rerun: Vec<u64> = report.shards.iter().filter(|s| matches!(s.state, State::Failed | State::Missing)).map(|s| s.shard).collect();
    let merge_active = report.merge_state.as_deref().is_some_and(|state| !scheduler::ended(state));
    if rerun.is_empty() && report.merged {
        println!("nothing to resubmit: every shard is done and {} is merged", layout.out.display());
        return Ok(());
    }
    if rerun.is_empty() && merge_active {
        let job = report.merge_job.clone().unwrap_or_default();
        return Err(CliError::input(format!("every shard is done and merge job {job} is {}: wait for it", report.merge_state.unwrap_or_default())));
    }
    let number = record.submissions.len().max(1);
    write_scripts(&layout, &record, number, &rerun)?;
    if args.dry_run {
        print_dry_run(&layout, number);
        return Ok(());
    }
    scheduler::require("sbatch")?;
    if let (true, Some(job)) = (merge_active, &report.merge_job) {
        // Its array has a shard that failed: afterok can never be met.
        if scheduler::scancel(job) {
            println!("cancelled merge job {job}: it waited on shards that failed");
        }
    }
    submit_jobs(&layout, record, number, &rerun)
}

/// Options the scripts set themselves are refused, and anything that is no sbatch option.
fn check_sbatch_options(options: &[String], threads: bool) -> Result<(), CliError> {
    const OWN: [&str; 7] = ["--array", "-a", "--output", "-o", "--dependency", "-d", "--parsable"];
    for option in options {
        let name = option.split(['=', ' ']).next().unwrap_or_default();
        if !option.starts_with('-') || option.contains('\n') {
            return Err(CliError::input(format!("--sbatch-option {option:?} is not an sbatch option (give it as --sbatch-option=--partition=NAME)")));
        }
        if OWN.contains(&name) {
            return Err(CliError::input(format!("--sbatch-option {option}: the job scripts set {name} themselves")));
        }
        if threads && (name == "--cpus-per-task" || name == "-c") {
            return Err(CliError::input(format!("--sbatch-option {option} and --threads both set the tasks' CPUs: give one of them")));
        }
    }
    Ok(())
}

/// The binary the scripts run: `--skyfleet` (absolute: the jobs run on other nodes, from
/// other folders) or this one.
fn skyfleet_binary(given: Option<&Path>) -> Result<PathBuf, CliError> {
    match given {
        Some(path) if path.is_absolute() => Ok(path.to_path_buf()),
        Some(path) => Err(CliError::input(format!("--skyfleet {} is not an absolute path: the jobs run on other nodes, from other folders", path.display()))),
        None => std::env::current_exe().and_then(std::fs::canonicalize).map_err(|e| CliError::input(format!("cannot tell where this skyfleet is ({e}): give --skyfleet PATH"))),
    }
}

fn absolute(flag: &str, path: &Path) -> Result<PathBuf, CliError> {
    std::path::absolute(path).map_err(|e| CliError::input(format!("{flag} {}: {e}", path.display())))
}

/// `#SBATCH --output=PATH` takes no quoting, and Slurm reads `%` in it: refuses paths with
/// white space, quotes, `%`, `$`, backslashes or backquotes.
fn plain_path(flag: &str, path: &Path) -> Result<(), CliError> {
    let text = path.display().to_string();
    match text.chars().find(|c| c.is_whitespace() || "'\"%$\\`".contains(*c)) {
        Some(c) => Err(CliError::input(format!("{flag} {text} holds {c:?}, which #SBATCH lines cannot carry: choose a plain path"))),
        None => Ok(()),
    }
}

/// A submission's folder must be new or empty, or hold this study's dry run: never another
/// study's files, a study's outputs, or this study already submitted.
fn check_out_folder(layout: &Layout, id: &str) -> Result<(), CliError> {
    let out = layout.out.display();
    if let Some(record) = StudyRecord::read(layout)? {
        if record.study != id {
            return Err(CliError::input(format!("--out {out} holds another study ({}): choose another folder", record.describe())));
        }
        let shards_written = std::fs::read_dir(layout.shards()).is_ok_and(|mut entries| entries.next().is_some());
        if !record.submissions.is_empty() || shards_written {
            return Err(CliError::input(format!(
                "--out {out} already holds this study, submitted before: `skyfleet slurm status {out}`, and `skyfleet slurm resubmit {out}` for the shards not done"
            )));
        }
        return Ok(());
    }
    let Ok(mut entries) = std::fs::read_dir(&layout.out) else { return Ok(()) };
    match entries.next() {
        None => Ok(()),
        Some(_) if layout.out.join("summary.json").exists() => Err(CliError::input(format!("--out {out} holds a study's outputs (summary.json): choose a new or empty folder"))),
        Some(entry) => {
            let name = entry.map_or_else(|_| "?".into(), |e| e.file_name().to_string_lossy().into_owned());
            Err(CliError::input(format!("--out {out} is not empty (it holds {name}, …): choose a new or empty folder")))
        }
    }
}

/// Writes the array script of submission `number` (flying `shards`) and the merge script.
fn write_scripts(layout: &Layout, record: &StudyRecord, number: usize, shards: &[u64]) -> Result<(), CliError> {
    for folder in [layout.slurm(), layout.logs(), layout.shards()] {
        std::fs::create_dir_all(&folder).map_err(|e| write_error(&folder, e))?;
    }
    let array = layout.array_script(number);
    if !shards.is_empty() {
        std::fs::write(&array, scripts::array_job(record, layout, shards)).map_err(|e| write_error(&array, e))?;
    }
    let merge = layout.merge_script();
    std::fs::write(&merge, scripts::merge_job(record, layout)).map_err(|e| write_error(&merge, e))
}

fn print_dry_run(layout: &Layout, number: usize) {
    let (array, merge) = (layout.array_script(number), layout.merge_script());
    for script in [&array, &merge].into_iter().filter(|p| p.exists()) {
        println!("# {}\n{}", script.display(), std::fs::read_to_string(script).unwrap_or_default());
    }
    print!("# submit with:\n{}", scripts::submit_commands(&array, &merge));
}

/// Submits the array of `shards` (none: only the merge) and the merge after it, recording
/// each job id as soon as sbatch gives it.
fn submit_jobs(layout: &Layout, mut record: StudyRecord, number: usize, shards: &[u64]) -> Result<(), CliError> {
    let out = layout.out.display();
    let array_job = match shards.is_empty() {
        true => None,
        false => Some(scheduler::sbatch(&layout.array_script(number), None)?),
    };
    record.submissions.push(Submission { array_job: array_job.clone(), merge_job: None, shards: shards.to_vec() });
    record.write(layout)?;
    if let Some(job) = &array_job {
        println!("submitted array job {job}: shards {} of {} ({})", scheduler::array_list(shards), record.shards, layout.array_script(number).display());
    }
    let merge_job = scheduler::sbatch(&layout.merge_script(), array_job.as_deref())?;
    record.submissions.last_mut().expect("just pushed").merge_job = Some(merge_job.clone());
    record.write(layout)?;
    let after = array_job.as_ref().map_or(String::new(), |job| format!(" after array job {job} (afterok)"));
    println!("submitted merge job {merge_job}{after} ({})", layout.merge_script().display());
    println!("`skyfleet slurm status {out}` tells how far it got; the merged study lands in {out}");
    Ok(())
}
