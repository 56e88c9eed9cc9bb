//! `skyfleet trim`: the equilibrium of an aircraft at an altitude and speed, straight or in
//! a coordinated turn.
//!
//! Exit codes: 0 trimmed; 2 bad input (arguments, aircraft file, malformed request);
//! 3 no equilibrium ([`EXIT_NO_EQUILIBRIUM`]: too slow, tail travel, thrust, idle,
//! beyond validity, or no convergence). Angles are given in degrees on the command line
//! only and converted to radians at once; the JSON is SI and radians, the text form adds
//! each angle and angular rate in degrees beside its radians.

use std::path::PathBuf;

use super::CliError;
use crate::analysis::AnalysisError;
use crate::analysis::trim::{Condition, Trimmed, trim_fields, trim_json};
use crate::model::airspeed::SpeedSpec;
use crate::trim::TrimPoint;

/// Exit code when no equilibrium exists for a well-formed request.
pub const EXIT_NO_EQUILIBRIUM: i32 = 3;

/// Exactly one way of giving the speed.
#[derive(clap::Args, Debug, Clone)]
#[group(required = true, multiple = false)]
pub struct SpeedArgs {
    /// Mach number.
    #[arg(long, allow_negative_numbers = true)]
    mach: Option<f64>,
    /// Calibrated airspeed, m/s.
    #[arg(long, allow_negative_numbers = true)]
    cas: Option<f64>,
    /// True airspeed, m/s.
    #[arg(long, allow_negative_numbers = true)]
    tas: Option<f64>,
    /// Equivalent airspeed, m/s.
    #[arg(long, allow_negative_numbers = true)]
    eas: Option<f64>,
}

/// The flight condition shared by `trim` and `linearize`.
#[derive(clap::Args, Debug, Clone)]
pub struct ConditionArgs {
    /// Aircraft: a built-in name (transport, bizjet) or a TOML file, e.g. my/aircraft.toml.
    #[arg(long)]
    aircraft: PathBuf,
    /// Altitude, m (geometric unless --geopotential).
    #[arg(long, allow_negative_numbers = true)]
    altitude: f64,
    /// Read --altitude as geopotential H.
    #[arg(long)]
    geopotential: bool,
    #[command(flatten)]
    speed: SpeedArgs,
    /// Flight-path angle γ2, degrees (> 0 climbing).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    gamma: f64,
    /// Bank angle of a coordinated turn, degrees (> 0 right).
    #[arg(long, conflicts_with = "turn_rate", allow_negative_numbers = true)]
    bank: Option<f64>,
    /// Turn rate of a coordinated turn, degrees per second.
    #[arg(long, allow_negative_numbers = true)]
    turn_rate: Option<f64>,
    /// Flap deflection held during the trim, degrees.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    flap: f64,
}

#[derive(clap::Args, Debug)]
pub struct TrimArgs {
    #[command(flatten)]
    condition: ConditionArgs,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

impl SpeedArgs {
    fn spec(&self) -> SpeedSpec {
        match (self.mach, self.cas, self.tas, self.eas) {
            (Some(mach), ..) => SpeedSpec::Mach(mach),
            (_, Some(cas), ..) => SpeedSpec::Cas(cas),
            (_, _, Some(tas), _) => SpeedSpec::Tas(tas),
            (_, _, _, Some(eas)) => SpeedSpec::Eas(eas),
            _ => SpeedSpec::Mach(f64::NAN),
        }
    }
}

impl ConditionArgs {
    /// The flight condition as given.
    fn condition(&self) -> Condition {
        Condition {
            aircraft: self.aircraft.clone(),
            altitude_m: self.altitude,
            geopotential: self.geopotential,
            speed: self.speed.spec(),
            flight_path_deg: self.gamma,
            bank_deg: self.bank,
            turn_rate_degps: self.turn_rate,
            flap_deg: self.flap,
        }
    }

    /// Loads the aircraft and trims it; errors carry the exit code.
    pub fn solve(&self) -> Result<Trimmed, CliError> {
        self.condition().solve().map_err(analysis_error)
    }
}

/// Input errors exit with 2, no equilibrium with 3.
fn analysis_error(error: AnalysisError) -> CliError {
    match error {
        AnalysisError::Input(message) => CliError::input(message),
        AnalysisError::NoEquilibrium(message) => CliError { message, exit_code: EXIT_NO_EQUILIBRIUM },
    }
}

/// The trim as aligned `name value` lines in plain notation (nine significant figures);
/// angles and angular rates also in degrees (`(2.570418 deg)`), the residual as `1.2e-13`.
pub fn trim_text(aircraft: &str, point: &TrimPoint) -> String {
    let mut out = format!("trim of {aircraft} ({} Newton iterations)\n", point.iterations);
    for (name, value) in trim_fields(point) {
        let shown = if name == "residual_norm" { format!("{value:.1e}") } else { plain(value, 9) };
        out.push_str(&format!("  {name:<26} {shown:>18}{}\n", in_degrees(name, value)));
    }
    out
}

/// `value` in fixed notation with `figures` significant figures, trailing zeros dropped.
pub fn plain(value: f64, figures: i32) -> String {
    if value == 0.0 || !value.is_finite() {
        return format!("{value}");
    }
    let decimals = (figures - 1 - value.abs().log10().floor() as i32).clamp(0, 15) as usize;
    let text = format!("{value:.decimals$}");
    let text = if text.contains('.') { text.trim_end_matches('0').trim_end_matches('.').to_string() } else { text };
    if text == "-0" { "0".to_string() } else { text }
}

/// `  (2.570418 deg)` for a `_rad` value, `  (1.5 deg/s)` for a `_radps` one, else nothing.
fn in_degrees(name: &str, value: f64) -> String {
    let unit = if name.ends_with("_radps") {
        "deg/s"
    } else if name.ends_with("_rad") {
        "deg"
    } else {
        return String::new();
    };
    format!("  ({} {unit})", plain(value.to_degrees(), 7))
}

pub fn run(args: &TrimArgs) -> Result<(), CliError> {
    let Trimmed { definition, point, .. } = args.condition.solve()?;
    if args.json {
        let text = serde_json::to_string_pretty(&trim_json(&definition.name, &point)).unwrap_or_default();
        println!("{text}");
    } else {
        print!("{}", trim_text(&definition.name, &point));
    }
    Ok(())
}
