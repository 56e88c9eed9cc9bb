//! The `skyfleet` command line: one module per subcommand, each a thin layer over the library.

mod atmosphere;
mod bench;
mod bench_record;
mod bench_scene;
mod bench_timing;
mod init;
mod inspect;
mod linearize;
mod memory;
mod merge;
mod montecarlo;
mod record_demo;
mod recover;
mod run;
mod slurm;
mod table;
mod trim;

use clap::{Parser, Subcommand};

pub use run::check_scene;

/// Exit code for bad input (arguments, files, scenes).
pub const EXIT_INPUT_ERROR: i32 = 2;

/// A failure that ends the command with a one-line message and an exit code.
#[derive(Debug)]
pub struct CliError {
    pub message: String,
    pub exit_code: i32,
}

impl CliError {
    /// Bad input: exit code 2.
    pub fn input(message: impl Into<String>) -> Self {
        CliError { message: message.into(), exit_code: EXIT_INPUT_ERROR }
    }

    /// An output that could not be written (a full disk, a read-only folder): exit code 1.
    pub fn io(message: impl Into<String>) -> Self {
        CliError { message: message.into(), exit_code: EXIT_IO_ERROR }
    }
}

/// Exit code for an output that could not be written.
pub const EXIT_IO_ERROR: i32 = 1;

impl From<crate::whole_file::WriteError> for CliError {
    fn from(error: crate::whole_file::WriteError) -> Self {
        CliError::io(error.to_string())
    }
}

#[derive(Parser, Debug)]
#[command(name = "skyfleet", version, about = "Fleets of fixed-wing aircraft on the Simple Flight Model")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Write example scenes, a Monte Carlo study and their aircraft files into a new folder.
    Init(init::InitArgs),
    /// Fly a scene: validate, spawn, run, record, summarise.
    Run(run::RunArgs),
    /// Validate scenes (including their trims) without flying.
    Check(run::CheckArgs),
    /// ISA atmosphere and airspeeds at altitudes (and Mach numbers).
    Atmosphere(atmosphere::AtmosphereArgs),
    /// Throughput of the ECS engine and of the plain loop on a dispersed cruise fleet.
    Bench(bench::BenchArgs),
    /// Equilibrium (trim) at an altitude and speed, straight or in a coordinated turn.
    Trim(trim::TrimArgs),
    /// Linear model (eqs 1.82–1.83) about a trim: matrices, eigenvalues and modes.
    Linearize(linearize::LinearizeArgs),
    /// Fly a Monte Carlo study: dispersed samples, outcomes.csv, summary.json, plots.
    Montecarlo(montecarlo::MonteCarloArgs),
    /// Combine the outcome tables of study shards into the single-run files.
    Merge(merge::MergeArgs),
    /// A Monte Carlo study on a Slurm cluster: submit, status, resubmit (docs/cluster.md).
    Slurm(slurm::SlurmArgs),
    /// What a recording holds: topics, message counts, time range, events.
    Inspect(inspect::InspectArgs),
    /// A complete, valid recording from an interrupted one (up to its last flush).
    Recover(recover::RecoverArgs),
    /// Fly a trimmed cruise fleet and record it (test bed for recordings).
    #[command(hide = true)]
    RecordDemo(record_demo::RecordDemoArgs),
}

/// Runs the command line; returns the process exit code.
pub fn main() -> i32 {
    let cli = Cli::parse();
    if let Err(message) = crate::maths::lanes::InstructionSet::check_environment() {
        eprintln!("error: {message}");
        return EXIT_INPUT_ERROR;
    }
    let result = match cli.command {
        Command::Init(args) => init::run(&args),
        Command::Run(args) => run::run(&args),
        Command::Check(args) => run::check(&args),
        Command::Atmosphere(args) => atmosphere::run(&args),
        Command::Bench(args) => bench::run(&args),
        Command::Trim(args) => trim::run(&args),
        Command::Linearize(args) => linearize::run(&args),
        Command::Montecarlo(args) => montecarlo::run(&args),
        Command::Merge(args) => merge::run(&args),
        Command::Slurm(args) => slurm::run(&args),
        Command::Inspect(args) => inspect::run(&args),
        Command::Recover(args) => recover::run(&args),
        Command::RecordDemo(args) => record_demo::run(&args),
    };
    match result {
        Ok(()) => 0,
        Err(error) => {
            eprintln!("error: {}", error.message);
            error.exit_code
        }
    }
}

/// An aircraft named on the command line: a TOML file, or a built-in (`transport`, `bizjet`).
pub(crate) fn load_aircraft(spec: &std::path::Path) -> Result<crate::model::AircraftDefinition, CliError> {
    crate::model::scene::load_aircraft_definition(&spec.to_string_lossy(), std::path::Path::new(""))
        .map_err(|error| CliError::input(error.to_string()))
}

/// Parses a comma-separated list of numbers, naming the option in the error.
pub(crate) fn parse_number_list(option: &str, text: &str) -> Result<Vec<f64>, CliError> {
    text.split(',')
        .map(str::trim)
        .map(|item| match item.parse::<f64>() {
            Ok(value) if value.is_finite() => Ok(value),
            _ => Err(CliError::input(format!("{option}: '{item}' is not a finite number"))),
        })
        .collect()
}
