//! A flight condition (aircraft file, altitude, speed, manoeuvre), its trim, and the trim's
//! scalar results by SI name: what `skyfleet trim` prints and `skyfleet.trim` returns.

use std::path::{Path, PathBuf};

use serde_json::{Map, Value, json};

use super::AnalysisError;
use crate::model::airspeed::SpeedSpec;
use crate::model::fields::{CONTROL_FIELDS, STATE_FIELDS};
use crate::model::scene::load_aircraft_definition;
use crate::model::{AircraftDefinition, FlightModel, environment};
use crate::trim::{self, Manoeuvre, TrimError, TrimPoint, TrimRequest};

/// The flight condition shared by trim and linearisation; angles in degrees as given.
#[derive(Clone, Debug)]
pub struct Condition {
    /// Aircraft definition: a TOML file or a built-in name (`transport`, `bizjet`).
    pub aircraft: PathBuf,
    /// Altitude, m (geometric unless `geopotential`).
    pub altitude_m: f64,
    pub geopotential: bool,
    pub speed: SpeedSpec,
    /// Flight-path angle γ2, degrees (> 0 climbing).
    pub flight_path_deg: f64,
    /// Bank angle of a coordinated turn, degrees (> 0 right); wins over the turn rate.
    pub bank_deg: Option<f64>,
    /// Turn rate of a coordinated turn, degrees per second.
    pub turn_rate_degps: Option<f64>,
    /// Flap deflection held during the trim, degrees.
    pub flap_deg: f64,
}

/// A trimmed aircraft: its definition, model and equilibrium.
pub struct Trimmed {
    pub definition: AircraftDefinition,
    pub model: FlightModel,
    pub point: TrimPoint,
}

impl Condition {
    /// The trim request, degrees converted to radians here.
    pub fn request(&self) -> TrimRequest {
        let altitude_m =
            if self.geopotential { environment::geometric_from_geopotential_m(self.altitude_m) } else { self.altitude_m };
        let manoeuvre = match (self.bank_deg, self.turn_rate_degps) {
            (Some(bank_deg), _) => Manoeuvre::Bank(bank_deg.to_radians()),
            (None, Some(rate_degps)) => Manoeuvre::TurnRate(rate_degps.to_radians()),
            (None, None) => Manoeuvre::Straight,
        };
        TrimRequest {
            altitude_m,
            speed: self.speed,
            flight_path_rad: self.flight_path_deg.to_radians(),
            manoeuvre,
            flap_rad: self.flap_deg.to_radians(),
            heading_rad: 0.0,
        }
    }

    /// Loads the aircraft and trims it.
    pub fn solve(&self) -> Result<Trimmed, AnalysisError> {
        let definition = load_aircraft_definition(&self.aircraft.to_string_lossy(), Path::new(""))
            .map_err(|e| AnalysisError::Input(e.to_string()))?;
        let model = FlightModel::new(&definition).map_err(|e| AnalysisError::Input(e.to_string()))?;
        let point = trim::trim(&model, &self.request()).map_err(trim_error)?;
        Ok(Trimmed { definition, model, point })
    }
}

/// Malformed requests are input errors; everything else means no equilibrium.
fn trim_error(error: TrimError) -> AnalysisError {
    match error {
        TrimError::InvalidRequest { .. } => AnalysisError::Input(error.to_string()),
        other => AnalysisError::NoEquilibrium(other.to_string()),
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
        ("fuel_demand", point.fuel_input),
        ("engine_speed", point.omega),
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

/// Values by name as a JSON object.
pub fn named(names: &[&str], values: &[f64]) -> Value {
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
    object.insert("state".into(), named(&STATE_FIELDS, &point.state.to_array()));
    object.insert("controls".into(), named(&CONTROL_FIELDS, &point.controls.to_array()));
    Value::Object(object)
}
