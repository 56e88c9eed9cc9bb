//! The scene file format (TOML), as serde types. Documented for users in `scenes/README.md`.
//! Unknown keys are rejected everywhere. Angles in scenes are in degrees with `_deg` keys (the
//! way pilots give them); they are converted to radians when the scene is built.

use std::collections::BTreeMap;

use serde::Deserialize;

use crate::integrator::Integrator;

/// A whole scene file.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    pub simulation: Simulation,
    /// Aircraft types by name.
    #[serde(default)]
    pub aircraft: BTreeMap<String, AircraftSource>,
    /// Fleet groups.
    #[serde(default)]
    pub fleet: Vec<FleetGroup>,
    #[serde(default)]
    pub output: Output,
    /// Monte Carlo study (used by `skyfleet montecarlo`).
    #[serde(default)]
    pub monte_carlo: Option<toml::Table>,
    /// What the scene demonstrates: quantities the run measures and prints.
    #[serde(default)]
    pub expect: Vec<super::expect::Expectation>,
}

/// `[simulation]`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Simulation {
    /// Fixed step, s.
    pub dt_s: f64,
    /// Simulated duration, s (a whole number of steps).
    pub duration_s: f64,
    #[serde(default)]
    pub integrator: Integrator,
    /// Worker threads.
    #[serde(default = "one")]
    pub threads: usize,
    /// Master seed for every random draw of the scene.
    #[serde(default)]
    pub seed: u64,
    /// UTC start of the simulated time, RFC 3339 (`2026-06-01T12:00:00Z`), for log time.
    #[serde(default = "default_epoch")]
    pub start_epoch: String,
}

fn one() -> usize {
    1
}

fn default_epoch() -> String {
    "2026-01-01T00:00:00Z".to_string()
}

/// An aircraft type: a file (relative to the scene's folder), a built-in aircraft by name
/// (`builtin = "transport"`) or an inline definition, with overrides of any field by its
/// dotted path (`"drag.zero_lift" = 0.021`).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AircraftSource {
    #[serde(default)]
    pub file: Option<String>,
    /// A built-in aircraft's name (`transport`, `bizjet`).
    #[serde(default)]
    pub builtin: Option<String>,
    #[serde(default)]
    pub inline: Option<toml::Table>,
    #[serde(default)]
    pub overrides: BTreeMap<String, toml::Value>,
}

/// One `[[fleet]]` group.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FleetGroup {
    #[serde(default)]
    pub name: Option<String>,
    /// Name of an `[aircraft.NAME]` type (optional when the scene has exactly one).
    #[serde(default)]
    pub aircraft: Option<String>,
    pub count: usize,
    #[serde(default)]
    pub spawn: Spawn,
    pub initial: Initial,
    /// Scheduled input signals added to the initial controls.
    #[serde(default)]
    pub inputs: Vec<InputSignal>,
    #[serde(default)]
    pub autopilot: Option<AutopilotSection>,
}

/// Where a group's aircraft start, relative to `initial.east_m`/`north_m`.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Spawn {
    #[serde(default)]
    pub pattern: SpawnPattern,
    /// Distance between neighbours for `line` and `grid`, m.
    #[serde(default = "default_spacing")]
    pub spacing_m: f64,
    /// Direction of a `line`, degrees from North.
    #[serde(default)]
    pub line_heading_deg: f64,
    /// Box of `random_box` (centred on the group origin), m.
    #[serde(default)]
    pub box_east_m: f64,
    #[serde(default)]
    pub box_north_m: f64,
    #[serde(default)]
    pub box_height_m: f64,
}

fn default_spacing() -> f64 {
    500.0
}

#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum SpawnPattern {
    /// Every aircraft at the group origin.
    #[default]
    Point,
    Line,
    Grid,
    RandomBox,
}

/// How altitude is given.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum AltitudeReference {
    /// Geometric height above the surface (the state h).
    #[default]
    Geometric,
    /// ISA pressure altitude (the geopotential altitude of that pressure).
    Pressure,
}

/// `[fleet.initial]`: the initial condition as pilots and engineers state it.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Initial {
    pub altitude_m: f64,
    #[serde(default)]
    pub altitude_reference: AltitudeReference,
    /// Exactly one of the four speeds.
    #[serde(default)]
    pub mach: Option<f64>,
    #[serde(default)]
    pub tas_mps: Option<f64>,
    #[serde(default)]
    pub eas_mps: Option<f64>,
    #[serde(default)]
    pub cas_mps: Option<f64>,
    #[serde(default)]
    pub heading_deg: f64,
    #[serde(default)]
    pub flight_path_deg: f64,
    #[serde(default)]
    pub bank_deg: f64,
    #[serde(default)]
    pub east_m: f64,
    #[serde(default)]
    pub north_m: f64,
    /// Start in equilibrium (solves α, δ_T, f; and q in a banked turn).
    #[serde(default = "yes")]
    pub trim: bool,
    /// With trim: the steady glide at flight-idle fuel demand (solves γ2 instead of f).
    #[serde(default)]
    pub idle_glide: bool,
    /// With trim = false: the angle of attack, tail, fuel demand and engine speed.
    #[serde(default)]
    pub alpha_deg: Option<f64>,
    #[serde(default)]
    pub tail_deg: Option<f64>,
    #[serde(default)]
    pub fuel_demand: Option<f64>,
    #[serde(default)]
    pub engine_speed: Option<f64>,
    #[serde(default)]
    pub flap_deg: f64,
}

fn yes() -> bool {
    true
}

/// `[[fleet.inputs]]`: a scheduled signal added to one control.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct InputSignal {
    pub control: crate::pilot::ControlChannel,
    pub shape: crate::pilot::Shape,
    #[serde(default)]
    pub start_s: f64,
    /// Degrees for tail, aileron and flap; referred fuel-flow units for fuel.
    pub amplitude: f64,
    #[serde(default)]
    pub duration_s: f64,
    #[serde(default)]
    pub period_s: f64,
}

/// `[fleet.autopilot]`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AutopilotSection {
    #[serde(flatten)]
    pub targets: TargetsSection,
    #[serde(default = "default_max_vertical_speed")]
    pub max_vertical_speed_mps: f64,
    #[serde(default = "default_bank_limit")]
    pub bank_limit_deg: f64,
    #[serde(default)]
    pub schedule: Vec<ScheduledTargets>,
}

fn default_max_vertical_speed() -> f64 {
    12.0
}

fn default_bank_limit() -> f64 {
    25.0
}

/// Autopilot targets; any subset.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TargetsSection {
    #[serde(default)]
    pub altitude_m: Option<f64>,
    #[serde(default)]
    pub vertical_speed_mps: Option<f64>,
    #[serde(default)]
    pub cas_mps: Option<f64>,
    #[serde(default)]
    pub tas_mps: Option<f64>,
    #[serde(default)]
    pub mach: Option<f64>,
    #[serde(default)]
    pub heading_deg: Option<f64>,
    #[serde(default)]
    pub bank_deg: Option<f64>,
}

/// `[[fleet.autopilot.schedule]]`: new targets from `at_s` on.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ScheduledTargets {
    pub at_s: f64,
    #[serde(flatten)]
    pub targets: TargetsSection,
}

/// `[output]`: recording (see `docs/recording.md`).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Output {
    /// MCAP file, relative to the working directory; none: no recording unless `--out`.
    #[serde(default)]
    pub mcap: Option<String>,
    #[serde(default = "default_fleet_rate")]
    pub fleet_rate_hz: f64,
    #[serde(default = "default_watch_rate")]
    pub watch_rate_hz: f64,
    /// The fleet-wide 3D topic `/fleet/poses`, Hz: `fleet_rate_hz` divided by a whole number,
    /// or 0 (off). Default: 2 Hz, or the nearest slower such rate.
    #[serde(default)]
    pub pose_rate_hz: Option<f64>,
    /// Aircraft ids recorded in full (default: the first 16).
    #[serde(default)]
    pub watch: Option<Vec<u32>>,
    #[serde(default = "default_latitude")]
    pub origin_latitude_deg: f64,
    #[serde(default = "default_longitude")]
    pub origin_longitude_deg: f64,
}

impl Default for Output {
    fn default() -> Self {
        Output {
            mcap: None,
            fleet_rate_hz: default_fleet_rate(),
            watch_rate_hz: default_watch_rate(),
            pose_rate_hz: None,
            watch: None,
            origin_latitude_deg: default_latitude(),
            origin_longitude_deg: default_longitude(),
        }
    }
}

fn default_fleet_rate() -> f64 {
    10.0
}

fn default_watch_rate() -> f64 {
    50.0
}

/// Default origin: Cranfield, UK (the seed chapter's home), 52.07° N, 0.62° W.
fn default_latitude() -> f64 {
    52.07
}

fn default_longitude() -> f64 {
    -0.62
}
