//! `skyfleet montecarlo SCENE`: fly a study (or one shard of it) and write its outcome table,
//! statistics, plots and the watch list's recording into one folder.

use std::path::PathBuf;

use super::CliError;
use super::run::{EXIT_INTERRUPTED, Progress};
use crate::record::interrupt::InterruptFlag;
use crate::montecarlo::files::summary_table;
use crate::montecarlo::{MonteCarloError, RunOptions, Shard, Study, plots};
use crate::scene;

#[derive(clap::Args, Debug)]
pub struct MonteCarloArgs {
    /// The study scene (TOML with a [monte_carlo] section).
    scene: PathBuf,
    /// Number of samples (overrides `[monte_carlo] samples`).
    #[arg(long)]
    samples: Option<u64>,
    /// Master seed (overrides `[monte_carlo] seed`).
    #[arg(long)]
    seed: Option<u64>,
    /// Worker threads (overrides `[simulation] threads`).
    #[arg(long)]
    threads: Option<usize>,
    /// Output folder: outcomes.csv, summary.json, plots/, watch.mcap.
    #[arg(long, default_value = "montecarlo_out")]
    out: PathBuf,
    /// Fly only part I of K (e.g. 0/2); combine the parts with `skyfleet merge`.
    #[arg(long)]
    shard: Option<String>,
    /// Do not draw plots.
    #[arg(long)]
    no_plots: bool,
    /// Do not record the watch list.
    #[arg(long)]
    no_record: bool,
    /// No progress output and no table.
    #[arg(long)]
    quiet: bool,
}

pub fn run(args: &MonteCarloArgs) -> Result<(), CliError> {
    let input = |e: MonteCarloError| CliError::input(e.to_string());
    let loaded = scene::load(&args.scene).map_err(|e| CliError::input(e.to_string()))?;
    let mut study = Study::from_scene(loaded).map_err(|e| CliError::input(e.to_string()))?;
    study.override_run(args.samples, args.seed).map_err(input)?;
    let threads = args.threads.unwrap_or(study.scene.file.simulation.threads);
    if !(1..=256).contains(&threads) {
        return Err(CliError::input(format!("--threads {threads} is outside [1, 256]")));
    }
    let shard = args.shard.as_deref().map(Shard::parse).transpose().map_err(CliError::input)?.unwrap_or(Shard::WHOLE);
    std::fs::create_dir_all(&args.out).map_err(|e| CliError::input(format!("cannot create {}: {e}", args.out.display())))?;
    let record = (!args.no_record && !study.section.watch.is_empty()).then(|| args.out.join("watch.mcap"));
    let interrupt = InterruptFlag::install().map_err(|e| CliError::input(format!("cannot install the signal handler: {e}")))?;
    let options = RunOptions { shard, record, interrupt: Some(interrupt), ..RunOptions::new(threads) };
    let range = shard.range(study.section.samples);
    let dt_s = study.scene.file.simulation.dt_s;
    let progress = Progress::new(study.scene.steps(), args.quiet, &format!("× {} samples, ", range.end - range.start));
    let flown = study.run(&options, &mut |done, _| progress.update(done, done as f64 * dt_s));
    progress.finish();
    let results = flown.map_err(|e| {
        let exit_code = if matches!(e, MonteCarloError::Interrupted { .. }) { EXIT_INTERRUPTED } else { 1 };
        CliError { message: e.to_string(), exit_code }
    })?;
    let table = results.table();
    let summary = table.write(&args.out, shard).map_err(|e| CliError { message: e.to_string(), exit_code: 1 })?;
    results.fan.write(&args.out).map_err(|e| CliError { message: e.to_string(), exit_code: 1 })?;
    let mut plotted = 0;
    if !args.no_plots {
        let folder = args.out.join("plots");
        plotted += plots::histograms(&table, &folder).map_err(|e| CliError { message: e.to_string(), exit_code: 1 })?.len();
        plotted += plots::fans(&results.fan, &folder).map_err(|e| CliError { message: e.to_string(), exit_code: 1 })?.len();
    }
    if args.quiet {
        return Ok(());
    }
    print!("{}", summary_table(&summary));
    let timing = &results.timing;
    println!(
        "{}: {} samples{} ({} flown), {} steps, built in {:.2} s, flown in {:.2} s ({:.2} M aircraft-steps/s, {threads} threads)",
        study.scene.path.display(),
        range.end - range.start,
        if shard.is_whole() { String::new() } else { format!(" of {} (shard {shard})", study.section.samples) },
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
    println!("wrote {}/outcomes.csv, summary.json, fan.json and {plotted} plot files{}", args.out.display(), match &results.recording {
        Some(r) => format!(", {} ({} bytes)", r.path.display(), r.bytes),
        None => String::new(),
    });
    Ok(())
}
