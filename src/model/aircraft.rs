//! The aircraft definition: everything the chapter leaves open (SPEC_NOTES §3), loaded from
//! TOML with serde and validated so that a bad value becomes a typed error naming the field,
//! the value and the allowed range, never a panic or a NaN downstream.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::airfoil::section_slope_ratio;
use super::environment::EnvironmentOptions;
use super::propulsion::{EngineDefinition, ThrustModel};

/// A rectangular lifting surface (wing or tail). Give the area and exactly one of span or
/// aspect ratio.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SurfaceDefinition {
    /// S: planform area, m².
    pub area_m2: f64,
    /// A: aspect ratio b²/S.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub aspect_ratio: Option<f64>,
    /// b: span, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub span_m: Option<f64>,
    /// t/c: thickness-to-chord ratio (eq 1.40).
    pub thickness_ratio: f64,
}

/// Where the surfaces sit (SPEC_NOTES §1 sign conventions, §3).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LayoutDefinition {
    /// l: wing quarter-chord to tail quarter-chord, m (eq 1.52).
    pub wing_to_tail_m: f64,
    /// l_W: wing quarter-chord ahead of the CG, m (> 0 ahead). l_T = l − l_W.
    pub wing_ahead_of_cg_m: f64,
    /// h: tail height above the wing chord plane, m (downwash only, eq 1.52).
    pub tail_height_m: f64,
}

/// Whole-aircraft drag polar (eqs 1.42–1.45).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DragDefinition {
    /// C_D0: zero-lift drag coefficient, reference S_W (chapter: 0.02).
    pub zero_lift: f64,
    /// πe: the product of π and Oswald's efficiency (chapter: 2.5).
    pub pi_e: f64,
    /// k_T: Korn technology factor of eq 1.45 (0.87 conventional, ~0.95 supercritical).
    pub korn_factor: f64,
}

/// A trailing-edge control surface on the wing: a plain flap (both sides, deflected together)
/// or ailerons (both sides, deflected antisymmetrically). Spans as fractions η = 2y/b.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControlSurfaceDefinition {
    /// η_I: inboard end, fraction of the semi-span.
    pub inner_eta: f64,
    /// η_O: outboard end, fraction of the semi-span.
    pub outer_eta: f64,
    /// c_F/c: control chord over wing chord, in (0, 1).
    pub chord_ratio: f64,
    /// Largest deflection either way, rad; commands are clamped to it.
    pub max_deflection_rad: f64,
}

/// Largest tail rotation δ_T either way, rad.
fn default_tail_limit_rad() -> f64 {
    0.35
}

/// Length the downwash travels before it reaches the tail (eq 1.51, SPEC_NOTES §2.6).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DownwashLag {
    /// t′ = l/V, wing to tail (default; the downwash starts at the wing).
    #[default]
    WingToTail,
    /// t′ = l_T/V, CG to tail, as printed.
    CgToTail,
}

/// Which lift coefficient enters the induced and wave drag (eqs 1.43, 1.45; SPEC_NOTES §2.5).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DragLift {
    /// C_L = L_total/(Q S_W): one whole-aircraft polar (default).
    #[default]
    Total,
    /// C_L = C_LW: wing only, tail induced drag ignored.
    Wing,
}

/// Bank-angle kinematics (SPEC_NOTES §0 #10).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BankKinematics {
    /// γ̇1 = p, as printed in eq 1.8 (default).
    #[default]
    AsPrinted,
    /// γ̇1 = p + γ̇3 sin γ2, the exact wind-axis relation.
    Exact,
}

/// Model options: the choices SPEC_NOTES §3 leaves selectable. Defaults are chapter-pure.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ModelOptions {
    #[serde(flatten)]
    pub environment: EnvironmentOptions,
    /// Adds the non-chapter pitch-damping term α_T += q l_T/V (eq 1.50 gap).
    pub tail_q_term: bool,
    pub downwash_lag: DownwashLag,
    /// Multiplies ε_α by a_W(M)/a_W(0) (DATCOM Mach factor, absent in eq 1.52).
    pub downwash_mach_factor: bool,
    pub drag_lift: DragLift,
    pub bank_kinematics: BankKinematics,
}

/// One aircraft type: the complete parameter set of the Simple Flight Model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AircraftDefinition {
    pub name: String,
    #[serde(default)]
    pub description: String,
    /// m: mass, kg (constant, eq 1.3).
    pub mass_kg: f64,
    /// J1: moment of inertia about the velocity vector, kg·m² (eq 1.8).
    pub roll_inertia_kgm2: f64,
    /// J2: moment of inertia in pitch, kg·m² (eq 1.8).
    pub pitch_inertia_kgm2: f64,
    /// Largest all-moving-tail rotation either way, rad.
    #[serde(default = "default_tail_limit_rad")]
    pub tail_max_deflection_rad: f64,
    pub wing: SurfaceDefinition,
    pub tail: SurfaceDefinition,
    pub layout: LayoutDefinition,
    pub drag: DragDefinition,
    pub engine: EngineDefinition,
    pub flap: ControlSurfaceDefinition,
    pub aileron: ControlSurfaceDefinition,
    #[serde(default)]
    pub options: ModelOptions,
}

/// Why an aircraft definition was rejected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AircraftError {
    #[error("cannot read aircraft file {path}: {reason}")]
    Unreadable { path: String, reason: String },
    #[error("{path}: {message}")]
    Syntax { path: String, message: String },
    #[error("{field} = {value} is outside the allowed range {range}")]
    OutOfRange { field: String, value: f64, range: String },
    #[error("{field}: {reason}")]
    Inconsistent { field: String, reason: String },
}

impl AircraftError {
    /// The dotted field at fault (`wing.area_m2`), when the error is about one field.
    pub fn field(&self) -> Option<&str> {
        match self {
            AircraftError::OutOfRange { field, .. } | AircraftError::Inconsistent { field, .. } => Some(field),
            _ => None,
        }
    }
}

/// An allowed interval for one field, with its bounds open or closed.
#[derive(Clone, Copy, Debug)]
pub struct Range {
    pub low: f64,
    pub high: f64,
    pub low_open: bool,
    pub high_open: bool,
    pub unit: &'static str,
}

impl Range {
    /// (low, high]
    pub const fn above(low: f64, high: f64, unit: &'static str) -> Self {
        Range { low, high, low_open: true, high_open: false, unit }
    }
    /// [low, high]
    pub const fn closed(low: f64, high: f64, unit: &'static str) -> Self {
        Range { low, high, low_open: false, high_open: false, unit }
    }
    /// (low, high)
    pub const fn open(low: f64, high: f64, unit: &'static str) -> Self {
        Range { low, high, low_open: true, high_open: true, unit }
    }

    pub fn contains(&self, value: f64) -> bool {
        let above_low = if self.low_open { value > self.low } else { value >= self.low };
        let below_high = if self.high_open { value < self.high } else { value <= self.high };
        value.is_finite() && above_low && below_high
    }

    /// Checks `value`, naming `field` in the error.
    pub fn check(&self, field: &str, value: f64) -> Result<(), AircraftError> {
        if self.contains(value) {
            return Ok(());
        }
        Err(AircraftError::OutOfRange { field: field.to_string(), value, range: self.to_string() })
    }
}

impl std::fmt::Display for Range {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let open = if self.low_open { '(' } else { '[' };
        let close = if self.high_open { ')' } else { ']' };
        write!(f, "{open}{}, {}{close}", self.low, self.high)?;
        if !self.unit.is_empty() {
            write!(f, " {}", self.unit)?;
        }
        Ok(())
    }
}

impl SurfaceDefinition {
    /// Aspect ratio, from the given one or from b²/S.
    pub fn aspect_ratio(&self) -> f64 {
        match (self.aspect_ratio, self.span_m) {
            (Some(aspect), _) => aspect,
            (None, Some(span)) => span * span / self.area_m2,
            (None, None) => f64::NAN,
        }
    }

    /// Span b = √(A S), m.
    pub fn span_m(&self) -> f64 {
        self.span_m.unwrap_or_else(|| (self.aspect_ratio() * self.area_m2).sqrt())
    }

    /// Mean (rectangular) chord c = S/b, m.
    pub fn chord_m(&self) -> f64 {
        self.area_m2 / self.span_m()
    }

    fn validate(&self, name: &str, aspect_limit: f64) -> Result<(), AircraftError> {
        Range::above(0.0, 5000.0, "m²").check(&format!("{name}.area_m2"), self.area_m2)?;
        match (self.aspect_ratio, self.span_m) {
            (Some(_), Some(_)) | (None, None) => {
                return Err(AircraftError::Inconsistent {
                    field: name.to_string(),
                    reason: "give exactly one of aspect_ratio or span_m".to_string(),
                });
            }
            (Some(aspect), None) => Range::closed(0.5, aspect_limit, "").check(&format!("{name}.aspect_ratio"), aspect)?,
            (None, Some(span)) => Range::above(0.0, 200.0, "m").check(&format!("{name}.span_m"), span)?,
        }
        Range::closed(0.5, aspect_limit, "").check(&format!("{name}.aspect_ratio (from span_m)"), self.aspect_ratio())?;
        Range::above(0.0, 0.25, "").check(&format!("{name}.thickness_ratio"), self.thickness_ratio)
    }
}

impl ControlSurfaceDefinition {
    fn validate(&self, name: &str) -> Result<(), AircraftError> {
        Range::closed(0.0, 1.0, "").check(&format!("{name}.inner_eta"), self.inner_eta)?;
        Range::closed(0.0, 1.0, "").check(&format!("{name}.outer_eta"), self.outer_eta)?;
        if self.outer_eta <= self.inner_eta {
            return Err(AircraftError::Inconsistent {
                field: format!("{name}.outer_eta"),
                reason: format!(
                    "outer_eta = {} must be greater than inner_eta = {} (span inverted or empty)",
                    self.outer_eta, self.inner_eta
                ),
            });
        }
        Range::open(0.0, 1.0, "").check(&format!("{name}.chord_ratio"), self.chord_ratio)?;
        Range::closed(0.0, 0.7, "rad").check(&format!("{name}.max_deflection_rad"), self.max_deflection_rad)
    }
}

fn validate_engine(engine: &EngineDefinition) -> Result<(), AircraftError> {
    if !(1..=8).contains(&engine.count) {
        return Err(AircraftError::OutOfRange {
            field: "engine.count".into(),
            value: f64::from(engine.count),
            range: "[1, 8]".into(),
        });
    }
    Range::above(0.0, 1e6, "N").check("engine.max_gross_thrust_n", engine.max_gross_thrust_n)?;
    Range::above(0.0, 2000.0, "kg/s").check("engine.max_mass_flow_kgps", engine.max_mass_flow_kgps)?;
    Range::above(0.0, 50.0, "kg/s").check("engine.max_fuel_flow_kgps", engine.max_fuel_flow_kgps)?;
    Range::above(0.0, 1e6, "rpm").check("engine.max_speed_rpm", engine.max_speed_rpm)?;
    Range::closed(0.01, 60.0, "s").check("engine.time_constant_s", engine.time_constant_s)?;
    Range::closed(0.001, 10.0, "1/s").check("engine.rate_limit_per_s", engine.rate_limit_per_s)?;
    if let ThrustModel::BartelYoungHowe { bypass_ratio, .. } = engine.thrust_model {
        Range::closed(0.0, 20.0, "").check("engine.thrust_model.bypass_ratio", bypass_ratio)?;
    }
    Ok(())
}

impl AircraftDefinition {
    /// Reads and validates a TOML aircraft file.
    pub fn from_file(path: &Path) -> Result<Self, AircraftError> {
        let text = crate::input_file::read_text(path, crate::input_file::MAX_SCENE_BYTES).map_err(|error| AircraftError::Unreadable {
            path: path.display().to_string(),
            reason: error.to_string(),
        })?;
        Self::from_toml_str(&text, &path.display().to_string())
    }

    /// Parses and validates TOML text; `origin` names the source in errors.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self, AircraftError> {
        let definition: Self = toml::from_str(text)
            .map_err(|error| AircraftError::Syntax { path: origin.to_string(), message: error.to_string() })?;
        definition.validate()?;
        Ok(definition)
    }

    /// l_T = l − l_W: tail quarter-chord behind the CG, m.
    pub fn tail_behind_cg_m(&self) -> f64 {
        self.layout.wing_to_tail_m - self.layout.wing_ahead_of_cg_m
    }

    /// Checks every field against its allowed range; see SPEC_NOTES §3 for the meanings.
    pub fn validate(&self) -> Result<(), AircraftError> {
        Range::above(0.0, 1e6, "kg").check("mass_kg", self.mass_kg)?;
        Range::above(0.0, 1e10, "kg·m²").check("roll_inertia_kgm2", self.roll_inertia_kgm2)?;
        Range::above(0.0, 1e10, "kg·m²").check("pitch_inertia_kgm2", self.pitch_inertia_kgm2)?;
        Range::closed(0.0, 0.7, "rad").check("tail_max_deflection_rad", self.tail_max_deflection_rad)?;
        // Eq 1.57 is meaningful only for A ≤ 14κ (f ≤ 1; SPEC_NOTES §2.7).
        let wing_aspect_limit = 14.0 * section_slope_ratio(self.wing.thickness_ratio.clamp(0.0, 0.25));
        self.wing.validate("wing", wing_aspect_limit)?;
        self.tail.validate("tail", 20.0)?;
        self.validate_layout()?;
        self.validate_mass_properties()?;
        Range::closed(0.0, 0.5, "").check("drag.zero_lift", self.drag.zero_lift)?;
        Range::closed(0.5, 10.0, "").check("drag.pi_e", self.drag.pi_e)?;
        Range::closed(0.7, 1.0, "").check("drag.korn_factor", self.drag.korn_factor)?;
        validate_engine(&self.engine)?;
        self.flap.validate("flap")?;
        self.aileron.validate("aileron")
    }

    /// Mass and inertias that an aircraft can have: the wing loading m/S_W of anything
    /// from a glider to a fighter, and radii of gyration √(J/m) that are a fraction of the
    /// aircraft's size (roll: of the wing span; pitch: of the wing-to-tail distance). Values
    /// outside make the model's dynamics meaningless (a roll inertia of 10⁻⁶ kg·m² diverges
    /// at the first aileron input).
    fn validate_mass_properties(&self) -> Result<(), AircraftError> {
        let wing_loading = self.mass_kg / self.wing.area_m2;
        if !(5.0..=2000.0).contains(&wing_loading) {
            let reason = format!("wing loading m/S = {} kg/m² is outside [5, 2000] kg/m² (from gliders to fighters)", figures(wing_loading));
            return Err(AircraftError::Inconsistent { field: "mass_kg".into(), reason });
        }
        let span = self.wing.span_m();
        let length = self.layout.wing_to_tail_m;
        let gyration = [
            ("roll_inertia_kgm2", "J1", self.roll_inertia_kgm2, (0.01, 0.5), "the wing span b", span),
            ("pitch_inertia_kgm2", "J2", self.pitch_inertia_kgm2, (0.02, 2.0), "the wing-to-tail distance l", length),
        ];
        for (field, symbol, inertia, (low, high), size_name, size_m) in gyration {
            let radius_m = (inertia / self.mass_kg).sqrt();
            if !(low * size_m..=high * size_m).contains(&radius_m) {
                let reason = format!(
                    "radius of gyration √({symbol}/m) = {} m is outside [{}, {}] m ({low} to {high} of {size_name} = {} m)",
                    figures(radius_m),
                    figures(low * size_m),
                    figures(high * size_m),
                    figures(size_m)
                );
                return Err(AircraftError::Inconsistent { field: field.into(), reason });
            }
        }
        Ok(())
    }

    fn validate_layout(&self) -> Result<(), AircraftError> {
        let length = self.layout.wing_to_tail_m;
        Range::above(0.0, 200.0, "m").check("layout.wing_to_tail_m", length)?;
        Range::open(-length, length, "m").check("layout.wing_ahead_of_cg_m", self.layout.wing_ahead_of_cg_m)?;
        let span = self.wing.span_m();
        Range::open(-span, span, "m (|h| < wing span)").check("layout.tail_height_m", self.layout.tail_height_m)
    }
}

/// `value` to three significant figures, for messages.
fn figures(value: f64) -> String {
    format!("{:.2e}", value).parse::<f64>().map_or_else(|_| value.to_string(), |rounded| rounded.to_string())
}
