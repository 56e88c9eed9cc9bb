//! The `[monte_carlo]` section of a scene, as serde types (documented for users in
//! `docs/montecarlo.md`). Unknown keys are rejected; values are checked in
//! [`super::study::Study::from_scene`], where errors are positioned in the file.

use serde::Deserialize;

use super::requirements::RequirementSpec;
use super::sampling::SamplingPlan;

/// `[monte_carlo]`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MonteCarloSection {
    /// Number of samples (dispersed variants of the nominal flight).
    pub samples: u64,
    /// Master seed; sample i draws from the stream (seed, i).
    #[serde(default)]
    pub seed: u64,
    #[serde(default)]
    pub dispersion: Vec<DispersionSpec>,
    #[serde(default)]
    pub correlation: Vec<CorrelationSpec>,
    /// Built-in outcomes to report (default: all of them).
    #[serde(default)]
    pub outcomes: Option<Vec<String>>,
    /// Declared outcomes.
    #[serde(default)]
    pub outcome: Vec<OutcomeSpec>,
    /// Load factor, Mach and fuel flow are evaluated every this many steps (1: every step).
    #[serde(default = "one")]
    pub evaluate_every: u64,
    /// Samples recorded to MCAP in full (`--out DIR/watch.mcap`).
    #[serde(default)]
    pub watch: Vec<u64>,
    /// Rate of the watch-list recording, Hz.
    #[serde(default = "default_watch_rate")]
    pub watch_rate_hz: f64,
    /// Samples in the trajectory fan (the first of each run or shard).
    #[serde(default = "default_fan_samples")]
    pub fan_samples: u64,
    /// Rate of the trajectory fan, Hz.
    #[serde(default = "one_hz")]
    pub fan_rate_hz: f64,
    /// How the samples' points are drawn (`random`, `sobol`, `latin_hypercube`).
    #[serde(default)]
    pub sampling: SamplingPlan,
    /// `[[monte_carlo.requirement]]`: what the study must show.
    #[serde(default)]
    pub requirement: Vec<RequirementSpec>,
    /// Outcomes with convergence and sensitivity plots (default: the first three columns),
    /// after the requirements' outcomes.
    #[serde(default)]
    pub main_outcomes: Option<Vec<String>>,
}

fn one() -> u64 {
    1
}

fn default_watch_rate() -> f64 {
    10.0
}

fn default_fan_samples() -> u64 {
    200
}

fn one_hz() -> f64 {
    1.0
}

/// The kinds of distribution a dispersion can have.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum DistributionKind {
    /// `mean` (default: the nominal value) and `std`.
    Normal,
    /// A normal (`mean`, `std`) restricted to [`min`, `max`].
    TruncatedNormal,
    /// Uniform on [`min`, `max`].
    Uniform,
    /// Log-normal with the given `mean` (default: nominal) and `std` of the value itself.
    LogNormal,
    /// One of `values`, with optional `weights`.
    Choice,
}

impl DistributionKind {
    pub const NAMES: &'static str = "normal, truncated_normal, uniform, log_normal, choice";
}

/// `[[monte_carlo.dispersion]]`: one scene value, by its path, drawn from a distribution.
/// Values are in the scene's own units (degrees for `_deg` keys).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DispersionSpec {
    /// `aircraft.NAME.dotted.field` or `fleet[0].…` (initial, inputs, autopilot).
    pub path: String,
    pub distribution: DistributionKind,
    #[serde(default)]
    pub mean: Option<f64>,
    #[serde(default)]
    pub std: Option<f64>,
    #[serde(default)]
    pub min: Option<f64>,
    #[serde(default)]
    pub max: Option<f64>,
    #[serde(default)]
    pub values: Option<Vec<f64>>,
    #[serde(default)]
    pub weights: Option<Vec<f64>>,
}

/// `[[monte_carlo.correlation]]`: the correlation of the standard normals behind two
/// dispersions (a Gaussian copula).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CorrelationSpec {
    pub paths: [String; 2],
    pub coefficient: f64,
}

/// What a declared outcome measures.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum OutcomeKind {
    /// First time |h − value| ≤ tolerance (m) at or after `after_s`.
    TimeToAltitude,
    /// First time |V − value| ≤ tolerance (m/s, true airspeed).
    TimeToAirspeed,
    /// First time |wrap(ψ − value)| ≤ tolerance (degrees).
    TimeToHeading,
    /// Largest value of a state variable (`quantity`, a name of `STATE_FIELDS`; an old symbol
    /// such as `h_m` is read as its field).
    Max,
    /// Smallest value of a state variable.
    Min,
}

impl OutcomeKind {
    pub const NAMES: &'static str = "time_to_altitude, time_to_airspeed, time_to_heading, max, min";
}

/// `[[monte_carlo.outcome]]`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct OutcomeSpec {
    pub name: String,
    pub kind: OutcomeKind,
    #[serde(default)]
    pub value: Option<f64>,
    #[serde(default)]
    pub tolerance: Option<f64>,
    #[serde(default)]
    pub after_s: f64,
    #[serde(default)]
    pub quantity: Option<String>,
}
