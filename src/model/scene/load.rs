//! Reading a scene: TOML syntax, the serde format, the aircraft it references, then every
//! value against its allowed range. Each failure is a [`SceneError`] on one line.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::error::{KeyPath, SceneError, line_column, locate, nearest};
use super::builtin::{self, AircraftText, builtin_text};
use super::format::{AircraftSource, SceneFile};
use super::validate;
use crate::AircraftDefinition;
use crate::input_file::{MAX_SCENE_BYTES, read_text};

/// A parsed and validated scene.
#[derive(Clone, Debug)]
pub struct Scene {
    pub path: PathBuf,
    pub text: String,
    pub file: SceneFile,
    /// Aircraft types with overrides applied, validated.
    pub aircraft: BTreeMap<String, AircraftDefinition>,
    /// `simulation.start_epoch` as nanoseconds since 1970-01-01T00:00:00Z.
    pub start_epoch_ns: u64,
}

/// Reads, parses and validates a scene file.
pub fn load(path: &Path) -> Result<Scene, SceneError> {
    let origin = path.display().to_string();
    let text = read_text(path, MAX_SCENE_BYTES)
        .map_err(|error| SceneError { file: origin.clone(), position: None, message: format!("cannot read the scene: {error}") })?;
    from_text(&text, path)
}

/// Parses and validates scene text as if read from `path` (aircraft files resolve from its
/// folder).
pub fn from_text(text: &str, path: &Path) -> Result<Scene, SceneError> {
    let origin = path.display().to_string();
    let file: SceneFile = parse(text, &origin)?;
    let context = Context { text, origin: &origin };
    let start_epoch_ns = validate::scene(&file).map_err(|(at, message)| context.error(&at, message))?;
    let folder = path.parent().unwrap_or(Path::new("."));
    let aircraft = load_aircraft(&file, folder, &context)?;
    validate::fleet_references(&file, &aircraft).map_err(|(at, message)| context.error(&at, message))?;
    Ok(Scene { path: path.to_path_buf(), text: text.to_string(), file, aircraft, start_epoch_ns })
}

/// Where errors point.
pub(crate) struct Context<'a> {
    pub text: &'a str,
    pub origin: &'a str,
}

impl Context<'_> {
    /// An error at a key path, positioned where that key is written.
    pub fn error(&self, at: &KeyPath, message: String) -> SceneError {
        let position = locate(self.text, at).map(|offset| line_column(self.text, offset));
        SceneError { file: self.origin.to_string(), position, message }
    }
}

/// TOML syntax and the serde format (unknown keys, types, missing keys).
fn parse<T: serde::de::DeserializeOwned>(text: &str, origin: &str) -> Result<T, SceneError> {
    let position = |span: Option<std::ops::Range<usize>>| span.map(|s| line_column(text, s.start));
    let deserializer = toml::de::Deserializer::parse(text).map_err(|error| SceneError {
        file: origin.to_string(),
        position: position(error.span()),
        message: format!("TOML syntax error: {}", first_line(error.message())),
    })?;
    serde_path_to_error::deserialize(deserializer).map_err(|error| {
        let path = KeyPath::parse(&error.path().to_string());
        let inner = error.inner();
        SceneError { file: origin.to_string(), position: position(inner.span()), message: format_message(&path, inner.message()) }
    })
}

fn first_line(message: &str) -> &str {
    message.lines().next().unwrap_or(message).trim()
}

/// serde's messages, phrased for scene authors: unknown keys get their full path and the
/// nearest valid key.
fn format_message(path: &KeyPath, message: &str) -> String {
    let message = first_line(message);
    if let Some(rest) = message.strip_prefix("unknown field `") {
        let unknown = rest.split('`').next().unwrap_or_default();
        let allowed: Vec<&str> = rest.split('`').skip(2).step_by(2).collect();
        // serde_path_to_error's path already ends at the unknown key.
        let ends_with_unknown = matches!(path.0.last(), Some(super::error::Segment::Key(last)) if last == unknown);
        let full = if ends_with_unknown { path.clone() } else { path.key(unknown) };
        return match nearest(unknown, allowed.iter().copied()) {
            Some(suggestion) => format!("unknown key `{full}`; did you mean `{suggestion}`?"),
            None => format!("unknown key `{full}`; allowed keys: {}", allowed.join(", ")),
        };
    }
    if path.0.is_empty() { message.to_string() } else { format!("{path}: {message}") }
}

/// Every `[aircraft.NAME]` (read from a file, a built-in or inline; overrides applied;
/// deserialized; validated), and every built-in a `[[fleet]]` group names without one.
fn load_aircraft(file: &SceneFile, folder: &Path, context: &Context) -> Result<BTreeMap<String, AircraftDefinition>, SceneError> {
    let mut types = BTreeMap::new();
    for (name, source) in &file.aircraft {
        let at = KeyPath::root().key("aircraft").key(name);
        let (mut table, origin) = source_table(source, &at, folder, context)?;
        for (dotted, value) in &source.overrides {
            set_dotted(&mut table, dotted, value.clone())
                .map_err(|reason| context.error(&at.key("overrides").key(dotted), format!("{at}.overrides.\"{dotted}\": {reason}")))?;
        }
        let definition = definition_from_table(table).map_err(|error| match (&origin, &error.field) {
            // A value the scene does not override is the aircraft file's: point there.
            (Some(read), Some(field)) if !source.overrides.contains_key(field) => read.error(field, error.message),
            _ => context.error(&at, format!("{at}: {}", error.message)),
        })?;
        types.insert(name.clone(), definition);
    }
    for group in &file.fleet {
        let Some(name) = &group.aircraft else { continue };
        if let (false, Some(text)) = (types.contains_key(name), builtin_text(name)) {
            let read = AircraftText { origin: builtin::builtin_origin(name), text: text.to_string() };
            types.insert(name.clone(), definition_from_text(&read)?);
        }
    }
    Ok(types)
}

/// The TOML table of one `[aircraft.NAME]` source, and the text it came from (none inline).
fn source_table(source: &AircraftSource, at: &KeyPath, folder: &Path, context: &Context) -> Result<(toml::Table, Option<AircraftText>), SceneError> {
    let read = match (&source.file, &source.builtin, &source.inline) {
        (Some(relative), None, None) => {
            let path = folder.join(relative);
            let text = read_text(&path, MAX_SCENE_BYTES).map_err(|error| {
                context.error(&at.key("file"), format!("{at}.file: cannot read aircraft file {}: {error}", path.display()))
            })?;
            AircraftText { origin: path.display().to_string(), text }
        }
        (None, Some(name), None) => {
            let text = builtin_text(name).ok_or_else(|| {
                context.error(&at.key("builtin"), format!("{at}.builtin: no built-in aircraft `{name}` (built-in: {})", builtin::builtin_names()))
            })?;
            AircraftText { origin: builtin::builtin_origin(name), text: text.to_string() }
        }
        (None, None, Some(inline)) => return Ok((inline.clone(), None)),
        _ => return Err(context.error(at, format!("{at}: give exactly one of `file`, `builtin` or `inline`"))),
    };
    Ok((aircraft_file_table(&read)?, Some(read)))
}

/// An aircraft given on a command line: a file (relative to `folder`) or a built-in by name,
/// validated, with errors located in its text (`builtin:transport:14:11: ...`).
pub fn load_aircraft_definition(spec: &str, folder: &Path) -> Result<AircraftDefinition, SceneError> {
    definition_from_text(&builtin::read_aircraft(spec, folder)?)
}

/// A whole aircraft text, checked, deserialized and validated, errors located in it.
fn definition_from_text(read: &AircraftText) -> Result<AircraftDefinition, SceneError> {
    let table = aircraft_file_table(read)?;
    definition_from_table(table).map_err(|error| match &error.field {
        Some(field) => read.error(field, error.message),
        None => SceneError { file: read.origin.clone(), position: None, message: error.message },
    })
}

impl AircraftText {
    /// An error at a dotted field of this text, positioned where it is written.
    fn error(&self, field: &str, message: String) -> SceneError {
        Context { text: &self.text, origin: &self.origin }.error(&KeyPath::parse(field), message)
    }
}

/// An aircraft file's table, after checking it against the aircraft format on its own, so
/// syntax errors, unknown keys and wrong types are located in that file.
fn aircraft_file_table(read: &AircraftText) -> Result<toml::Table, SceneError> {
    parse::<AircraftDefinition>(&read.text, &read.origin)?;
    parse::<toml::Table>(&read.text, &read.origin)
}

/// Why an aircraft definition is invalid, with the field at fault when known.
struct DefinitionError {
    field: Option<String>,
    message: String,
}

fn definition_from_table(table: toml::Table) -> Result<AircraftDefinition, DefinitionError> {
    let definition: AircraftDefinition = toml::Value::Table(table)
        .try_into()
        .map_err(|error: toml::de::Error| DefinitionError { field: None, message: first_line(error.message()).to_string() })?;
    definition.validate().map_err(|error| DefinitionError { field: error.field().map(str::to_string), message: error.to_string() })?;
    Ok(definition)
}

/// Sets `table[a][b][c] = value` for the path "a.b.c", creating intermediate tables.
pub fn set_dotted(table: &mut toml::Table, dotted: &str, value: toml::Value) -> Result<(), String> {
    let mut keys = dotted.split('.').peekable();
    let mut current = table;
    while let Some(key) = keys.next() {
        if keys.peek().is_none() {
            current.insert(key.to_string(), value);
            return Ok(());
        }
        let entry = current.entry(key.to_string()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
        current = entry.as_table_mut().ok_or_else(|| format!("`{key}` is not a table"))?;
    }
    Err("empty path".to_string())
}
