//! The shipped aircraft (`scenes/aircraft/`).

use std::path::PathBuf;

use skyfleet::model::{AircraftDefinition, FlightModel};

/// `scenes/aircraft/{name}.toml`, loaded.
pub fn aircraft(name: &str) -> AircraftDefinition {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("scenes/aircraft/{name}.toml"));
    AircraftDefinition::from_file(&path).expect("shipped aircraft loads")
}

/// The model of a definition that must be valid.
pub fn model_of(definition: &AircraftDefinition) -> FlightModel {
    FlightModel::new(definition).expect("valid aircraft")
}

/// The §6 transport's definition.
pub fn transport_definition() -> AircraftDefinition {
    aircraft("transport")
}

/// The §6 transport.
pub fn transport() -> FlightModel {
    model_of(&transport_definition())
}
