//! Propulsion block: the simple jet engine (eqs 1.18–1.31, 1.36–1.37) with n engines, and
//! the selectable Bartel–Young thrust lapse with Howe TSFC (eqs 1.32–1.35, see
//! [`super::thrust_lapse`]).
//!
//! Physics (outputs from state) and dynamics (ω̇) are separate functions, as in Figure 1.18.
//! All quantities per engine unless the name says `total`.

use super::environment::A0_MPS;
use super::thrust_lapse::{self, LapseVariant};
use crate::maths::Real;

/// Flight-idle referred speed (SPEC_NOTES §2.3 decision: the model is valid for ω ≥ 0.325).
pub const IDLE_SPEED: f64 = 0.325;
/// Referred fuel-flow demand at flight idle: f(0.325) = 0.135 (eq 1.26).
pub const IDLE_FUEL_DEMAND: f64 = 0.135;
/// Highest referred fuel-flow demand (f at ω = 1).
pub const MAX_FUEL_DEMAND: f64 = 1.0;

/// Which thrust and fuel-flow model an engine uses.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ThrustModel {
    /// The chapter's dynamic engine: N/δ = x Xmax − q Qmax a0 M (eq 1.29), F from eq 1.26.
    Simple,
    /// Eq 1.34 thrust lapse × N_TO × x(ω) as throttle (SPEC_NOTES §2.4 gap), with Howe
    /// TSFC (eq 1.35) for fuel flow. N_TO is `max_gross_thrust_n`.
    BartelYoungHowe {
        bypass_ratio: f64,
        #[serde(default)]
        variant: LapseVariant,
    },
}

/// One engine type and how many of them the aircraft carries.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EngineDefinition {
    /// Number of engines n_eng (SPEC_NOTES §0 #17: N_total = n_eng · N_engine).
    pub count: u32,
    /// X_max: sea-level-static maximum gross thrust per engine, N.
    pub max_gross_thrust_n: f64,
    /// Q_max: sea-level-static maximum intake mass flow per engine, kg/s.
    pub max_mass_flow_kgps: f64,
    /// F_max: sea-level-static maximum fuel flow per engine, kg/s.
    pub max_fuel_flow_kgps: f64,
    /// Ω_max: maximum shaft speed, rpm (output only).
    pub max_speed_rpm: f64,
    /// τ: engine time constant of eq 1.37, s (chapter: 0.5).
    pub time_constant_s: f64,
    /// A: rate limit of eq 1.37, 1/s (SPEC_NOTES: idle→max in 5 s gives 0.135).
    pub rate_limit_per_s: f64,
    /// Thrust model; the chapter's simple engine by default.
    #[serde(default = "default_thrust_model")]
    pub thrust_model: ThrustModel,
}

fn default_thrust_model() -> ThrustModel {
    ThrustModel::Simple
}

/// Which thrust model an engine uses, without its numbers: an option a batch of aircraft
/// shares (a branch, not a select).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ThrustKind {
    Simple,
    BartelYoungHowe,
}

/// The numbers of an [`EngineDefinition`] the Propulsion and Motion blocks use, with the
/// state-independent parts of eqs 1.33 and 1.35 evaluated once per aircraft (the same
/// operations as [`thrust_lapse::lapse_coefficients`] and [`thrust_lapse::howe_tsfc_mg_per_ns`],
/// so the same bits). `EngineConstants<F64s>` holds a batch's engines, one per lane.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EngineConstants<R = f64> {
    pub thrust_kind: Option<ThrustKind>,
    /// n_eng as a number.
    pub count: R,
    pub max_gross_thrust_n: R,
    pub max_mass_flow_kgps: R,
    pub max_fuel_flow_kgps: R,
    pub max_speed_rpm: R,
    pub time_constant_s: R,
    pub rate_limit_per_s: R,
    /// Bartel–Young/Howe only (0 for the simple engine): λ, and eq 1.33's k1 and k2.
    pub bypass_ratio: R,
    pub lapse_k1: R,
    pub lapse_k2: R,
    /// Eq 1.35's c2 (1 − 0.15λ^0.65) and 0.28 (1 + 0.063λ²).
    pub howe_base_mg_per_ns: R,
    pub howe_mach_factor: R,
}

impl EngineConstants {
    /// The constants of one engine type.
    pub fn new(engine: &EngineDefinition) -> Self {
        let (thrust_kind, bypass_ratio, variant) = match engine.thrust_model {
            ThrustModel::Simple => (ThrustKind::Simple, 0.0, LapseVariant::default()),
            ThrustModel::BartelYoungHowe { bypass_ratio, variant } => (ThrustKind::BartelYoungHowe, bypass_ratio, variant),
        };
        let lapse = thrust_lapse::lapse_coefficients(bypass_ratio, variant);
        let howe = thrust_lapse::HoweConstants::new(bypass_ratio);
        EngineConstants {
            thrust_kind: Some(thrust_kind),
            count: f64::from(engine.count),
            max_gross_thrust_n: engine.max_gross_thrust_n,
            max_mass_flow_kgps: engine.max_mass_flow_kgps,
            max_fuel_flow_kgps: engine.max_fuel_flow_kgps,
            max_speed_rpm: engine.max_speed_rpm,
            time_constant_s: engine.time_constant_s,
            rate_limit_per_s: engine.rate_limit_per_s,
            bypass_ratio,
            lapse_k1: lapse.k1,
            lapse_k2: lapse.k2,
            howe_base_mg_per_ns: howe.base_mg_per_ns,
            howe_mach_factor: howe.mach_factor,
        }
    }
}

impl<R> EngineConstants<R> {
    /// The thrust model (every constructed engine has one).
    #[inline(always)]
    pub fn kind(&self) -> ThrustKind {
        self.thrust_kind.unwrap_or(ThrustKind::Simple)
    }
}

// The engines of a batch, one per lane; they share a thrust model.
crate::lane_gather!(EngineConstants {
    count, max_gross_thrust_n, max_mass_flow_kgps, max_fuel_flow_kgps, max_speed_rpm, time_constant_s,
    rate_limit_per_s, bypass_ratio, lapse_k1, lapse_k2, howe_base_mg_per_ns, howe_mach_factor,
} shared { thrust_kind });

/// Eq 1.24: nondimensional referred intake mass flow q = 1.10ω − 0.10.
#[inline(always)]
pub fn mass_flow_ratio<R: Real>(speed: R) -> R {
    speed * 1.10 - 0.10
}

/// Eq 1.25: nondimensional referred gross thrust x = 1.95ω² − 1.20ω + 0.25.
#[inline(always)]
pub fn gross_thrust_ratio<R: Real>(speed: R) -> R {
    (speed * 1.95 - 1.20) * speed + 0.25
}

/// Eq 1.26: nondimensional referred fuel flow f = max(0.60ω − 0.06, 2.40ω − 1.40).
#[inline(always)]
pub fn fuel_flow_ratio<R: Real>(speed: R) -> R {
    (speed * 0.60 - 0.06).max(speed * 2.40 - 1.40)
}

/// Eq 1.36: referred speed demand ω_d = min((f + 0.06)/0.6, (f + 1.40)/2.40), the exact
/// inverse of eq 1.26. The demand is first clamped to the valid range [0.135, 1]
/// (SPEC_NOTES §2.3 decision), so ω_d ∈ [0.325, 1].
#[inline(always)]
pub fn speed_demand<R: Real>(fuel_demand: R) -> R {
    let f = fuel_demand.clamp(R::splat(IDLE_FUEL_DEMAND), R::splat(MAX_FUEL_DEMAND));
    ((f + 0.06) * (1.0 / 0.6)).min((f + 1.40) * (1.0 / 2.40))
}

/// Eq 1.37: dω/dt = sat_[−A, A]((ω_d − ω)/τ), 1/s.
#[inline(always)]
pub fn engine_speed_rate<R: Real>(speed_demand: R, speed: R, engine: &EngineConstants<R>) -> R {
    let unlimited = (speed_demand - speed) / engine.time_constant_s;
    unlimited.clamp(-engine.rate_limit_per_s, engine.rate_limit_per_s)
}

/// Eq 1.29 / 1.31 constant k = Q_max a0 / X_max, s/m · m/s (so k·M is nondimensional).
#[inline]
pub fn ram_drag_constant(engine: &EngineConstants) -> f64 {
    engine.max_mass_flow_kgps * A0_MPS / engine.max_gross_thrust_n
}

/// Eq 1.29: nett thrust of one simple engine, N/δ = x X_max − q Q_max a0 M_N, in N.
/// Negative at idle at speed (real idle drag; SPEC_NOTES says do not clamp).
#[inline(always)]
pub fn simple_nett_thrust_n<R: Real>(speed: R, mach: R, delta_rel: R, engine: &EngineConstants<R>) -> R {
    let gross = gross_thrust_ratio(speed) * engine.max_gross_thrust_n;
    let ram = mass_flow_ratio(speed) * engine.max_mass_flow_kgps * A0_MPS * mach;
    delta_rel * (gross - ram)
}

/// Physical (un-referred) quantities of one simple engine (eqs 1.19–1.23).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnginePhysical {
    /// Gross thrust X = δ x X_max, N (eq 1.20).
    pub gross_thrust_n: f64,
    /// Intake mass flow Q = q Q_max δ/√θ, kg/s (eq 1.19).
    pub mass_flow_kgps: f64,
    /// Fuel flow F = f Fmax δ √θ, kg/s (eq 1.21).
    pub fuel_flow_kgps: f64,
    /// Shaft speed Ω = ω Ω_max √θ, rpm (eq 1.22).
    pub shaft_speed_rpm: f64,
}

/// Eqs 1.19–1.23 inverted: physical engine quantities at referred speed ω.
pub fn simple_physical(speed: f64, delta_rel: f64, theta_rel: f64, engine: &EngineConstants) -> EnginePhysical {
    let sqrt_theta = theta_rel.sqrt();
    EnginePhysical {
        gross_thrust_n: delta_rel * gross_thrust_ratio(speed) * engine.max_gross_thrust_n,
        mass_flow_kgps: mass_flow_ratio(speed) * engine.max_mass_flow_kgps * delta_rel / sqrt_theta,
        fuel_flow_kgps: fuel_flow_ratio(speed) * engine.max_fuel_flow_kgps * delta_rel * sqrt_theta,
        shaft_speed_rpm: speed * engine.max_speed_rpm * sqrt_theta,
    }
}

/// Closed-form trim speed (SPEC_NOTES §4): ω solving eq 1.31 for a nett-thrust ratio
/// r = N/(δ X_max) at Mach M, on the physical (upper) branch:
/// ω = [b + √(b² − 7.8 c)]/3.9, b = 1.20 + 1.10 k M, c = 0.25 + 0.10 k M − r.
/// Returns `None` when no real root exists.
pub fn speed_for_thrust_ratio(thrust_ratio: f64, mach: f64, engine: &EngineConstants) -> Option<f64> {
    let k_mach = ram_drag_constant(engine) * mach;
    let b = 1.20 + 1.10 * k_mach;
    let c = 0.25 + 0.10 * k_mach - thrust_ratio;
    let discriminant = b * b - 7.8 * c;
    (discriminant >= 0.0).then(|| (b + discriminant.sqrt()) / 3.9)
}

/// Inputs of the Propulsion block (Figure 1.17: V via M_N, δ, θ from the environment; f
/// from outside; ω the state).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PropulsionInputs<R = f64> {
    pub speed: R,
    pub mach: R,
    pub delta_rel: R,
    pub theta_rel: R,
    pub sigma_rel: R,
}

/// Outputs of the Propulsion block, totals over all engines.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PropulsionOutputs<R = f64> {
    /// N: total nett thrust of all engines, N (the T of 1.5 and N of 1.7).
    pub thrust_total_n: R,
    /// Total fuel flow of all engines, kg/s.
    pub fuel_flow_total_kgps: R,
}

/// Propulsion physics: nett thrust and fuel flow of all engines (SPEC_NOTES §4 step 13).
#[inline(always)]
pub fn evaluate<R: Real>(inputs: &PropulsionInputs<R>, engine: &EngineConstants<R>) -> PropulsionOutputs<R> {
    let count = engine.count;
    match engine.kind() {
        ThrustKind::Simple => {
            let nett = simple_nett_thrust_n(inputs.speed, inputs.mach, inputs.delta_rel, engine);
            let fuel_ratio = fuel_flow_ratio(inputs.speed);
            let fuel = fuel_ratio * engine.max_fuel_flow_kgps * inputs.delta_rel * inputs.theta_rel.sqrt();
            PropulsionOutputs { thrust_total_n: count * nett, fuel_flow_total_kgps: count * fuel }
        }
        ThrustKind::BartelYoungHowe => {
            let lapse = thrust_lapse::thrust_ratio_with(engine.lapse_k1, engine.lapse_k2, inputs.mach, inputs.delta_rel);
            let nett = engine.max_gross_thrust_n * lapse * gross_thrust_ratio(inputs.speed);
            let howe = thrust_lapse::HoweConstants { base_mg_per_ns: engine.howe_base_mg_per_ns, mach_factor: engine.howe_mach_factor };
            let tsfc = howe.tsfc_mg_per_ns(inputs.mach, inputs.sigma_rel) * 1e-6;
            PropulsionOutputs { thrust_total_n: count * nett, fuel_flow_total_kgps: count * tsfc * nett.max(R::splat(0.0)) }
        }
    }
}

crate::lane_accessor!(PropulsionOutputs { thrust_total_n, fuel_flow_total_kgps });
