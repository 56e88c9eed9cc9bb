//! `skyfleet atmosphere`: the Flight Environment and airspeed blocks at chosen altitudes.

use super::table::{Format, Table};
use super::{CliError, parse_number_list};
use crate::analysis::atmosphere::{AtmosphereTable, atmosphere_table};
use crate::model::environment::TropopausePressure;

#[derive(clap::Args, Debug)]
pub struct AtmosphereArgs {
    /// Altitudes in metres, comma-separated (geometric unless --geopotential).
    #[arg(long, default_value = "0,5000,11000,20000", allow_hyphen_values = true)]
    altitude: String,
    /// Read the altitudes as geopotential H instead of geometric h.
    #[arg(long)]
    geopotential: bool,
    /// Mach numbers, comma-separated; adds TAS, EAS, CAS, q̄, impact and stagnation values.
    #[arg(long, allow_hyphen_values = true)]
    mach: Option<String>,
    /// Tropopause pressure: the printed 22 632 Pa, or derived (continuous at 11 km).
    #[arg(long, value_enum, default_value_t = Tropopause::Printed)]
    tropopause: Tropopause,
    #[arg(long, value_enum, default_value_t = Format::Table)]
    format: Format,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum Tropopause {
    Printed,
    Derived,
}

pub fn run(args: &AtmosphereArgs) -> Result<(), CliError> {
    let altitudes = parse_number_list("--altitude", &args.altitude)?;
    let machs = match &args.mach {
        Some(text) => parse_number_list("--mach", text)?,
        None => Vec::new(),
    };
    let tropopause = match args.tropopause {
        Tropopause::Printed => TropopausePressure::Printed,
        Tropopause::Derived => TropopausePressure::Derived,
    };
    let AtmosphereTable { columns, rows } =
        atmosphere_table(&altitudes, args.geopotential, &machs, tropopause).map_err(CliError::input)?;
    print!("{}", Table { columns, rows }.render(args.format));
    Ok(())
}
