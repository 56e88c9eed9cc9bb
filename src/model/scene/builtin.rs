//! The shipped aircraft (`scenes/aircraft/*.toml`), compiled into the binary so that
//! `--aircraft transport` and `builtin = "transport"` work from any folder.

use std::path::Path;

use super::error::SceneError;

/// A built-in aircraft: its name and the text of its shipped file.
pub struct BuiltinAircraft {
    pub name: &'static str,
    pub text: &'static str,
}

/// Every built-in aircraft, in the order they are listed to users.
pub const BUILTIN_AIRCRAFT: [BuiltinAircraft; 2] = [
    BuiltinAircraft { name: "transport", text: include_str!("../../../scenes/aircraft/transport.toml") },
    BuiltinAircraft { name: "bizjet", text: include_str!("../../../scenes/aircraft/bizjet.toml") },
];

/// The text of the built-in aircraft `name`, if there is one.
pub fn builtin_text(name: &str) -> Option<&'static str> {
    BUILTIN_AIRCRAFT.iter().find(|aircraft| aircraft.name == name).map(|aircraft| aircraft.text)
}

/// "transport, bizjet": the built-in names, for messages.
pub fn builtin_names() -> String {
    BUILTIN_AIRCRAFT.iter().map(|aircraft| aircraft.name).collect::<Vec<_>>().join(", ")
}

/// How errors name a built-in aircraft's text: `builtin:transport`.
pub fn builtin_origin(name: &str) -> String {
    format!("builtin:{name}")
}

/// An aircraft definition's text and the name errors give it (a path or `builtin:NAME`).
pub struct AircraftText {
    pub origin: String,
    pub text: String,
}

/// Reads the aircraft `spec`: the file `folder/spec` if it exists, else the built-in aircraft
/// of that name (`builtin:NAME` also accepted), else a one-line error listing the built-ins.
pub fn read_aircraft(spec: &str, folder: &Path) -> Result<AircraftText, SceneError> {
    let path = folder.join(spec);
    let origin = path.display().to_string();
    let unreadable = |reason: String| SceneError { file: origin.clone(), position: None, message: reason };
    if path.is_file() {
        let text = crate::input_file::read_text(&path, crate::input_file::MAX_SCENE_BYTES).map_err(|error| unreadable(format!("cannot read the aircraft file: {error}")))?;
        return Ok(AircraftText { origin, text });
    }
    let name = spec.strip_prefix("builtin:").unwrap_or(spec);
    match builtin_text(name) {
        Some(text) => Ok(AircraftText { origin: builtin_origin(name), text: text.to_string() }),
        None => Err(unreadable(format!(
            "cannot read aircraft file: no such file, nor a built-in aircraft (built-in: {})",
            builtin_names()
        ))),
    }
}
