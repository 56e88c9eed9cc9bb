//! Scenes: what to fly, as data (TOML, `scenes/README.md`). Parsing and validation with
//! one-line errors that name the file, line, key and allowed range; building the fleet.

pub mod build;
pub mod builtin;
pub mod error;
pub mod expect;
pub mod format;
pub mod load;
pub mod validate;

pub use build::GroupSetup;
pub use error::{KeyPath, SceneError};
pub use load::{Scene, load, load_aircraft_definition};
pub use validate::MAX_DURATION_S;
