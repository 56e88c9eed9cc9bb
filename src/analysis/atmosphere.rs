//! The Flight Environment and airspeed blocks at chosen altitudes (and Mach numbers): the
//! table `skyfleet atmosphere` prints and `skyfleet.atmosphere` returns as columns.

use crate::model::airspeed;
use crate::model::environment::{self, MAX_GEOPOTENTIAL_M, TropopausePressure};

/// Columns of every row: geometric and geopotential altitude, ISA values, g.
pub const ATMOSPHERE_COLUMNS: [&str; 10] =
    ["h_m", "H_m", "T_K", "P_Pa", "rho_kgm3", "a_mps", "delta", "theta", "sigma", "g_invsq_mps2"];
/// Columns added when Mach numbers are given.
pub const AIRSPEED_COLUMNS: [&str; 8] =
    ["mach", "tas_mps", "eas_mps", "cas_mps", "qbar_Pa", "qc_Pa", "p_stag_Pa", "T_stag_K"];

/// Named columns and rows of numbers.
pub struct AtmosphereTable {
    pub columns: Vec<&'static str>,
    pub rows: Vec<Vec<f64>>,
}

/// One row per altitude, or per altitude and Mach number (Mach varying fastest) when
/// `machs` is not empty. Errors are one line naming the option (`--altitude`, `--mach`).
pub fn atmosphere_table(
    altitudes_m: &[f64],
    geopotential: bool,
    machs: &[f64],
    tropopause: TropopausePressure,
) -> Result<AtmosphereTable, String> {
    for &mach in machs {
        if !(0.0..1.0).contains(&mach) {
            return Err(format!("--mach: {mach} is outside [0, 1) (the model is subsonic)"));
        }
    }
    let mut table = AtmosphereTable { columns: ATMOSPHERE_COLUMNS.to_vec(), rows: Vec::new() };
    if !machs.is_empty() {
        table.columns.extend(AIRSPEED_COLUMNS);
    }
    for &altitude in altitudes_m {
        let (geometric, geopotential) = altitude_pair(altitude, geopotential)?;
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
        for &mach in machs {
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
    Ok(table)
}

/// (geometric h, geopotential H) for an altitude as given, rejecting H outside 0–20 km.
fn altitude_pair(altitude_m: f64, is_geopotential: bool) -> Result<(f64, f64), String> {
    let (geometric, geopotential) = if is_geopotential {
        (environment::geometric_from_geopotential_m(altitude_m), altitude_m)
    } else {
        (altitude_m, environment::geopotential_from_geometric_m(altitude_m))
    };
    if !(0.0..=MAX_GEOPOTENTIAL_M).contains(&geopotential) || !(geometric >= 0.0) {
        let kind = if is_geopotential { "geopotential" } else { "geometric" };
        let top = environment::geometric_from_geopotential_m(MAX_GEOPOTENTIAL_M);
        return Err(format!(
            "--altitude: {altitude_m} m ({kind}) is outside the ISA model's 0–20 km \
             (geopotential 0–20000 m, geometric 0–{top:.1} m)"
        ));
    }
    Ok((geometric, geopotential))
}
