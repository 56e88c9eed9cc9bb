//! The `skyfleet` command line: one module per subcommand, each a thin layer over the library.

mod atmosphere;
mod table;

use clap::{Parser, Subcommand};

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
}

#[derive(Parser, Debug)]
#[command(name = "skyfleet", version, about = "Fleets of fixed-wing aircraft on the Simple Flight Model")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// ISA atmosphere and airspeeds at altitudes (and Mach numbers).
    Atmosphere(atmosphere::AtmosphereArgs),
}

/// Runs the command line; returns the process exit code.
pub fn main() -> i32 {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Atmosphere(args) => atmosphere::run(&args),
    };
    match result {
        Ok(()) => 0,
        Err(error) => {
            eprintln!("error: {}", error.message);
            error.exit_code
        }
    }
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
