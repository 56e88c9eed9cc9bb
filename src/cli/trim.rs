//! `skyfleet trim`: the equilibrium of an aircraft at an altitude and speed, straight or in
//! a coordinated turn.
//!
//! Exit codes: 0 trimmed; 2 bad input (arguments, aircraft file, malformed request);
//! 3 no equilibrium ([`EXIT_NO_EQUILIBRIUM`]: too slow, tail travel, thrust, idle,
//! beyond validity, or no convergence). Angles are given in degrees on the command line
//! only and converted to radians at once; everything printed is SI and radians.

use std::path::PathBuf;

use serde_json::{Map, Value, json};

use super::CliError;
use crate::model::airspeed::SpeedSpec;
use crate::model::state::{CONTROL_NAMES, STATE_NAMES};
use crate::model::{AircraftDefinition, FlightModel, environment};
use crate::trim::{self, Manoeuvre, TrimError, TrimPoint, TrimRequest};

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
    /// Aircraft definition (TOML), e.g. scenes/aircraft/transport.toml.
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
    /// The trim request, degrees converted to radians here.
    fn request(&self) -> TrimRequest {
        let altitude_m =
            if self.geopotential { environment::geometric_from_geopotential_m(self.altitude) } else { self.altitude };
        let manoeuvre = match (self.bank, self.turn_rate) {
            (Some(bank_deg), _) => Manoeuvre::Bank(bank_deg.to_radians()),
            (None, Some(rate_degps)) => Manoeuvre::TurnRate(rate_degps.to_radians()),
            (None, None) => Manoeuvre::Straight,
        };
        TrimRequest {
            altitude_m,
            speed: self.speed.spec(),
            flight_path_rad: self.gamma.to_radians(),
            manoeuvre,
            flap_rad: self.flap.to_radians(),
            heading_rad: 0.0,
        }
    }

    /// Loads the aircraft and trims it; errors carry the exit code.
    pub fn solve(&self) -> Result<(AircraftDefinition, FlightModel, TrimPoint), CliError> {
        let definition = AircraftDefinition::from_file(&self.aircraft).map_err(|e| CliError::input(e.to_string()))?;
        let model = FlightModel::new(&definition).map_err(|e| CliError::input(e.to_string()))?;
        let point = trim::trim(&model, &self.request()).map_err(trim_error)?;
        Ok((definition, model, point))
    }
}

/// Malformed requests are input errors (2); everything else means no equilibrium (3).
fn trim_error(error: TrimError) -> CliError {
    match error {
        TrimError::InvalidRequest { .. } => CliError::input(error.to_string()),
        other => CliError { message: other.to_string(), exit_code: EXIT_NO_EQUILIBRIUM },
    }
}

/// The trim's scalar results, in print order, with SI names.
pub fn trim_fields(point: &TrimPoint) -> Vec<(&'static str, f64)> {
    vec![
        ("altitude_m", point.state.altitude_m),
        ("true_airspeed_mps", point.true_airspeed_mps),
        ("equivalent_airspeed_mps", point.equivalent_airspeed_mps),
        ("calibrated_airspeed_mps", point.calibrated_airspeed_mps),
        ("mach", point.mach),
        ("dynamic_pressure_pa", point.dynamic_pressure_pa),
        ("flight_path_rad", point.state.flight_path_rad),
        ("bank_rad", point.state.bank_rad),
        ("alpha_rad", point.alpha_rad),
        ("tail_rad", point.tail_rad),
        ("flap_rad", point.controls.flap_rad),
        ("pitch_rate_radps", point.state.pitch_rate_radps),
        ("turn_rate_radps", point.turn_rate_radps),
        ("climb_rate_mps", point.climb_rate_mps),
        ("fuel_input", point.fuel_input),
        ("omega", point.omega),
        ("shaft_speed_rpm", point.shaft_speed_rpm),
        ("fuel_flow_kgps", point.fuel_flow_kgps),
        ("thrust_n", point.thrust_n),
        ("drag_n", point.drag_n),
        ("lift_n", point.lift_n),
        ("weight_n", point.weight_n),
        ("load_factor", point.load_factor),
        ("lift_coefficient", point.lift_coefficient),
        ("drag_coefficient", point.drag_coefficient),
        ("wing_lift_coefficient", point.wing_lift_coefficient),
        ("tail_lift_coefficient", point.tail_lift_coefficient),
        ("residual_norm", point.residual_norm),
    ]
}

fn named(names: &[&str], values: &[f64]) -> Value {
    Value::Object(names.iter().zip(values).map(|(n, v)| (n.to_string(), json!(v))).collect())
}

/// The trim as a JSON object (scalars, iterations, state and controls by name).
pub fn trim_json(aircraft: &str, point: &TrimPoint) -> Value {
    let mut object = Map::new();
    object.insert("aircraft".into(), json!(aircraft));
    for (name, value) in trim_fields(point) {
        object.insert(name.into(), json!(value));
    }
    object.insert("iterations".into(), json!(point.iterations));
    object.insert("state".into(), named(&STATE_NAMES, &point.state.to_array()));
    object.insert("controls".into(), named(&CONTROL_NAMES, &point.controls.to_array()));
    Value::Object(object)
}

/// The trim as aligned `name value` lines.
pub fn trim_text(aircraft: &str, point: &TrimPoint) -> String {
    let mut out = format!("trim of {aircraft} ({} Newton iterations)\n", point.iterations);
    for (name, value) in trim_fields(point) {
        out.push_str(&format!("  {name:<26} {value:>16.9e}\n"));
    }
    out
}

pub fn run(args: &TrimArgs) -> Result<(), CliError> {
    let (definition, _, point) = args.condition.solve()?;
    if args.json {
        let text = serde_json::to_string_pretty(&trim_json(&definition.name, &point)).unwrap_or_default();
        println!("{text}");
    } else {
        print!("{}", trim_text(&definition.name, &point));
    }
    Ok(())
}
