//! `skyfleet atmosphere`: the Flight Environment and airspeed blocks at chosen altitudes.

use super::table::{Format, Table};
use super::{CliError, parse_number_list};
use crate::model::airspeed;
use crate::model::environment::{self, MAX_GEOPOTENTIAL_M, TropopausePressure};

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

const ATMOSPHERE_COLUMNS: [&str; 10] =
    ["h_m", "H_m", "T_K", "P_Pa", "rho_kgm3", "a_mps", "delta", "theta", "sigma", "g_invsq_mps2"];
const AIRSPEED_COLUMNS: [&str; 8] =
    ["mach", "tas_mps", "eas_mps", "cas_mps", "qbar_Pa", "qc_Pa", "p_stag_Pa", "T_stag_K"];

pub fn run(args: &AtmosphereArgs) -> Result<(), CliError> {
    let altitudes = parse_number_list("--altitude", &args.altitude)?;
    let machs = match &args.mach {
        Some(text) => parse_number_list("--mach", text)?,
        None => Vec::new(),
    };
    for &mach in &machs {
        if !(0.0..1.0).contains(&mach) {
            return Err(CliError::input(format!("--mach: {mach} is outside [0, 1) (the model is subsonic)")));
        }
    }
    let tropopause = match args.tropopause {
        Tropopause::Printed => TropopausePressure::Printed,
        Tropopause::Derived => TropopausePressure::Derived,
    };
    let mut table = Table { columns: ATMOSPHERE_COLUMNS.to_vec(), rows: Vec::new() };
    if !machs.is_empty() {
        table.columns.extend(AIRSPEED_COLUMNS);
    }
    for &altitude in &altitudes {
        let (geometric, geopotential) = altitude_pair(altitude, args.geopotential)?;
        let atmosphere = environment::atmosphere_at_geopotential(geopotential, tropopause);
        let base = vec![
            geometric,
            geopotential,
            atmosphere.temperature_k,
            atmosphere.pressure_pa,
            atmosphere.density_kgpm3,
            atmosphere.speed_of_sound_mps,
            atmosphere.delta_rel,
            atmosphere.theta_rel,
            atmosphere.sigma_rel,
            environment::gravity_mps2(geometric, environment::GravityModel::InverseSquare),
        ];
        if machs.is_empty() {
            table.rows.push(base.clone());
        }
        for &mach in &machs {
            let speeds = airspeed::airspeeds(mach * atmosphere.speed_of_sound_mps, &atmosphere);
            let mut row = base.clone();
            row.extend([
                mach,
                speeds.true_airspeed_mps,
                speeds.equivalent_airspeed_mps,
                speeds.calibrated_airspeed_mps,
                speeds.dynamic_pressure_pa,
                speeds.impact_pressure_pa,
                speeds.stagnation_pressure_pa,
                speeds.stagnation_temperature_k,
            ]);
            table.rows.push(row);
        }
    }
    print!("{}", table.render(args.format));
    Ok(())
}

/// (geometric h, geopotential H) for an altitude as given, rejecting H outside 0–20 km.
fn altitude_pair(altitude_m: f64, is_geopotential: bool) -> Result<(f64, f64), CliError> {
    let (geometric, geopotential) = if is_geopotential {
        (environment::geometric_from_geopotential_m(altitude_m), altitude_m)
    } else {
        (altitude_m, environment::geopotential_from_geometric_m(altitude_m))
    };
    if !(0.0..=MAX_GEOPOTENTIAL_M).contains(&geopotential) || !(geometric >= 0.0) {
        let kind = if is_geopotential { "geopotential" } else { "geometric" };
        let top = environment::geometric_from_geopotential_m(MAX_GEOPOTENTIAL_M);
        return Err(CliError::input(format!(
            "--altitude: {altitude_m} m ({kind}) is outside the ISA model's 0–20 km \
             (geopotential 0–20000 m, geometric 0–{top:.1} m)"
        )));
    }
    Ok((geometric, geopotential))
}
