//! skyfleet's own protobuf messages and their schemas (binary `FileDescriptorSet`s).
//!
//! MCAP's `protobuf` schema encoding wants the fully qualified message name as the schema
//! name and a serialized `google.protobuf.FileDescriptorSet` as the schema data
//! (<https://mcap.dev/spec/registry#protobuf>). The structs below are encoded with prost; the
//! descriptors are built from the field tables next to them, and `tests/suite/mcap.rs` decodes every
//! recorded message dynamically with the descriptor stored in the file, so the two cannot drift.
//!
//! Field names carry their SI unit; angles are radians (`AircraftState` repeats them in
//! degrees, `_deg` and `_degps`, for the viewers' plots). Message `.proto` equivalents are in
//! `docs/recording.md`.

use prost::Message;
use prost_types::field_descriptor_proto::{Label, Type};
use prost_types::{DescriptorProto, FieldDescriptorProto, FileDescriptorProto, FileDescriptorSet};

/// The protobuf package of every skyfleet message.
pub const PACKAGE: &str = "skyfleet";

/// A message type recorded with its own schema.
pub trait SkyfleetMessage: Message + Default {
    /// Message name without the package, e.g. `FleetState`.
    const SHORT_NAME: &'static str;
    /// (field name, number, type, repeated) in field-number order.
    const FIELDS: &'static [FieldSpec];

    /// Fully qualified name, e.g. `skyfleet.FleetState` (the MCAP schema name).
    fn full_name() -> String {
        format!("{PACKAGE}.{}", Self::SHORT_NAME)
    }

    /// The binary `FileDescriptorSet` describing this message (the MCAP schema data).
    fn descriptor_set() -> Vec<u8> {
        descriptor_set(Self::SHORT_NAME, Self::FIELDS)
    }
}

/// One field of a message descriptor.
#[derive(Clone, Copy, Debug)]
pub struct FieldSpec {
    pub name: &'static str,
    pub number: i32,
    pub kind: Type,
    pub repeated: bool,
}

const fn scalar(name: &'static str, number: i32, kind: Type) -> FieldSpec {
    FieldSpec { name, number, kind, repeated: false }
}

const fn repeated(name: &'static str, number: i32, kind: Type) -> FieldSpec {
    FieldSpec { name, number, kind, repeated: true }
}

/// A one-file `FileDescriptorSet` (proto3, package `skyfleet`) holding one message.
fn descriptor_set(short_name: &str, fields: &[FieldSpec]) -> Vec<u8> {
    let field = fields
        .iter()
        .map(|spec| FieldDescriptorProto {
            name: Some(spec.name.to_string()),
            number: Some(spec.number),
            label: Some(if spec.repeated { Label::Repeated } else { Label::Optional } as i32),
            r#type: Some(spec.kind as i32),
            json_name: Some(spec.name.to_string()),
            ..Default::default()
        })
        .collect();
    let file = FileDescriptorProto {
        name: Some(format!("{PACKAGE}/{short_name}.proto")),
        package: Some(PACKAGE.to_string()),
        message_type: vec![DescriptorProto { name: Some(short_name.to_string()), field, ..Default::default() }],
        syntax: Some("proto3".to_string()),
        ..Default::default()
    };
    FileDescriptorSet { file: vec![file] }.encode_to_vec()
}

/// The whole fleet at one logged instant, as a struct of arrays (entry i of every array is
/// the same aircraft; aircraft in id order). Single precision: this topic feeds viewers and
/// fleet-wide plots (7 significant digits: 1 cm at 100 km); full precision is on the watch
/// list's `AircraftState`.
#[derive(Clone, PartialEq, Message)]
pub struct FleetState {
    /// Simulated time t_k, s.
    #[prost(double, tag = 1)]
    pub time_s: f64,
    /// Step index k.
    #[prost(uint64, tag = 2)]
    pub step_index: u64,
    /// Aircraft id (spawn order).
    #[prost(uint32, repeated, tag = 3)]
    pub id: Vec<u32>,
    /// e: East position in the scene's local frame, m.
    #[prost(float, repeated, tag = 4)]
    pub east_m: Vec<f32>,
    /// n: North position, m.
    #[prost(float, repeated, tag = 5)]
    pub north_m: Vec<f32>,
    /// h: geometric altitude, m.
    #[prost(float, repeated, tag = 6)]
    pub altitude_m: Vec<f32>,
    /// V: true airspeed, m/s.
    #[prost(float, repeated, tag = 7)]
    pub airspeed_mps: Vec<f32>,
    /// Mach number (eq 1.78).
    #[prost(float, repeated, tag = 8)]
    pub mach: Vec<f32>,
    /// Calibrated airspeed (eq 1.79), m/s.
    #[prost(float, repeated, tag = 9)]
    pub calibrated_airspeed_mps: Vec<f32>,
    /// γ1: bank angle, rad.
    #[prost(float, repeated, tag = 10)]
    pub bank_rad: Vec<f32>,
    /// γ2: flight-path angle, rad.
    #[prost(float, repeated, tag = 11)]
    pub flight_path_rad: Vec<f32>,
    /// γ3: heading from North towards East, rad.
    #[prost(float, repeated, tag = 12)]
    pub heading_rad: Vec<f32>,
    /// α: angle of attack, rad.
    #[prost(float, repeated, tag = 13)]
    pub alpha_rad: Vec<f32>,
    /// p: roll rate about the velocity vector, rad/s.
    #[prost(float, repeated, tag = 14)]
    pub roll_rate_radps: Vec<f32>,
    /// q: pitch rate, rad/s.
    #[prost(float, repeated, tag = 15)]
    pub pitch_rate_radps: Vec<f32>,
    /// ω: referred engine speed, nondimensional.
    #[prost(float, repeated, tag = 16)]
    pub engine_speed: Vec<f32>,
    /// Nett thrust of all engines, N.
    #[prost(float, repeated, tag = 17)]
    pub thrust_n: Vec<f32>,
    /// Fuel flow of all engines, kg/s.
    #[prost(float, repeated, tag = 18)]
    pub fuel_flow_kgps: Vec<f32>,
    /// Flight status: 0 flying, 1 landed (ground contact), 2 limit exceeded (Mach ≥ 1),
    /// 3 diverged, 4 above the ceiling (H > 20 km), 5 airspeed not positive (V ≤ 0).
    #[prost(uint32, repeated, tag = 19)]
    pub status: Vec<u32>,
}

impl SkyfleetMessage for FleetState {
    const SHORT_NAME: &'static str = "FleetState";
    const FIELDS: &'static [FieldSpec] = &[
        scalar("time_s", 1, Type::Double),
        scalar("step_index", 2, Type::Uint64),
        repeated("id", 3, Type::Uint32),
        repeated("east_m", 4, Type::Float),
        repeated("north_m", 5, Type::Float),
        repeated("altitude_m", 6, Type::Float),
        repeated("airspeed_mps", 7, Type::Float),
        repeated("mach", 8, Type::Float),
        repeated("calibrated_airspeed_mps", 9, Type::Float),
        repeated("bank_rad", 10, Type::Float),
        repeated("flight_path_rad", 11, Type::Float),
        repeated("heading_rad", 12, Type::Float),
        repeated("alpha_rad", 13, Type::Float),
        repeated("roll_rate_radps", 14, Type::Float),
        repeated("pitch_rate_radps", 15, Type::Float),
        repeated("engine_speed", 16, Type::Float),
        repeated("thrust_n", 17, Type::Float),
        repeated("fuel_flow_kgps", 18, Type::Float),
        repeated("status", 19, Type::Uint32),
    ];
}

impl FleetState {
    /// Clears every array, keeping the capacity (no allocation on the next fill).
    pub fn clear_arrays(&mut self) {
        for column in [
            &mut self.east_m,
            &mut self.north_m,
            &mut self.altitude_m,
            &mut self.airspeed_mps,
            &mut self.mach,
            &mut self.calibrated_airspeed_mps,
            &mut self.bank_rad,
            &mut self.flight_path_rad,
            &mut self.heading_rad,
            &mut self.alpha_rad,
            &mut self.roll_rate_radps,
            &mut self.pitch_rate_radps,
            &mut self.engine_speed,
            &mut self.thrust_n,
            &mut self.fuel_flow_kgps,
        ] {
            column.clear();
        }
        self.id.clear();
        self.status.clear();
    }

    /// Number of aircraft in the snapshot.
    pub fn len(&self) -> usize {
        self.id.len()
    }

    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }
}

/// One watched aircraft at one logged instant, in full precision: every state of x, every
/// input of u and the visible outputs of Table 1.2 (Flight Environment, Propulsion and
/// Aerodynamics blocks) with the air data of eqs 1.75–1.79.
#[derive(Clone, Copy, PartialEq, Message)]
pub struct AircraftState {
    /// Simulated time t_k, s.
    #[prost(double, tag = 1)]
    pub time_s: f64,
    #[prost(uint64, tag = 2)]
    pub step_index: u64,
    #[prost(uint32, tag = 3)]
    pub id: u32,
    /// 0 flying, 1 landed, 2 limit exceeded, 3 diverged, 4 above ceiling, 5 airspeed not
    /// positive.
    #[prost(uint32, tag = 4)]
    pub status: u32,
    /// Validity warnings seen so far: bit 1 high Mach, 2 engine below range, 3 |α| beyond
    /// validity (bit 0, once above ceiling, is unused: that now stops the aircraft).
    #[prost(uint32, tag = 5)]
    pub warnings: u32,
    // x = [V, γ1, γ2, γ3, p, q, α, e, n, h, ω]
    #[prost(double, tag = 6)]
    pub airspeed_mps: f64,
    #[prost(double, tag = 7)]
    pub bank_rad: f64,
    #[prost(double, tag = 8)]
    pub flight_path_rad: f64,
    #[prost(double, tag = 9)]
    pub heading_rad: f64,
    #[prost(double, tag = 10)]
    pub roll_rate_radps: f64,
    #[prost(double, tag = 11)]
    pub pitch_rate_radps: f64,
    #[prost(double, tag = 12)]
    pub alpha_rad: f64,
    #[prost(double, tag = 13)]
    pub east_m: f64,
    #[prost(double, tag = 14)]
    pub north_m: f64,
    #[prost(double, tag = 15)]
    pub altitude_m: f64,
    #[prost(double, tag = 16)]
    pub engine_speed: f64,
    // u = [f, δ_T, δ_A, δ_F]
    #[prost(double, tag = 17)]
    pub fuel_demand: f64,
    #[prost(double, tag = 18)]
    pub tail_rad: f64,
    #[prost(double, tag = 19)]
    pub aileron_rad: f64,
    #[prost(double, tag = 20)]
    pub flap_rad: f64,
    // Flight Environment block (eqs 1.10–1.17)
    #[prost(double, tag = 21)]
    pub geopotential_altitude_m: f64,
    #[prost(double, tag = 22)]
    pub temperature_k: f64,
    #[prost(double, tag = 23)]
    pub pressure_pa: f64,
    #[prost(double, tag = 24)]
    pub density_kgpm3: f64,
    #[prost(double, tag = 25)]
    pub speed_of_sound_mps: f64,
    #[prost(double, tag = 26)]
    pub gravity_mps2: f64,
    /// δ = P/P0.
    #[prost(double, tag = 27)]
    pub pressure_ratio: f64,
    /// θ = T/T0.
    #[prost(double, tag = 28)]
    pub temperature_ratio: f64,
    /// σ = ρ/ρ0.
    #[prost(double, tag = 29)]
    pub density_ratio: f64,
    // Air data (eqs 1.75–1.79)
    #[prost(double, tag = 30)]
    pub mach: f64,
    #[prost(double, tag = 31)]
    pub dynamic_pressure_pa: f64,
    #[prost(double, tag = 32)]
    pub equivalent_airspeed_mps: f64,
    #[prost(double, tag = 33)]
    pub calibrated_airspeed_mps: f64,
    // Propulsion block (eqs 1.18–1.37)
    #[prost(double, tag = 34)]
    pub thrust_n: f64,
    #[prost(double, tag = 35)]
    pub fuel_flow_kgps: f64,
    // Aerodynamics block (eqs 1.38–1.74)
    #[prost(double, tag = 36)]
    pub lift_n: f64,
    #[prost(double, tag = 37)]
    pub drag_n: f64,
    #[prost(double, tag = 38)]
    pub pitching_moment_nm: f64,
    #[prost(double, tag = 39)]
    pub rolling_moment_nm: f64,
    #[prost(double, tag = 40)]
    pub lift_coefficient: f64,
    #[prost(double, tag = 41)]
    pub alpha_dot_radps: f64,
    // The angles again in degrees, for the viewers' plots (a person reads degrees there).
    #[prost(double, tag = 42)]
    pub bank_deg: f64,
    #[prost(double, tag = 43)]
    pub flight_path_deg: f64,
    #[prost(double, tag = 44)]
    pub heading_deg: f64,
    #[prost(double, tag = 45)]
    pub alpha_deg: f64,
    #[prost(double, tag = 46)]
    pub roll_rate_degps: f64,
    #[prost(double, tag = 47)]
    pub pitch_rate_degps: f64,
    #[prost(double, tag = 48)]
    pub tail_deg: f64,
    #[prost(double, tag = 49)]
    pub aileron_deg: f64,
    #[prost(double, tag = 50)]
    pub flap_deg: f64,
}

impl SkyfleetMessage for AircraftState {
    const SHORT_NAME: &'static str = "AircraftState";
    const FIELDS: &'static [FieldSpec] = &[
        scalar("time_s", 1, Type::Double),
        scalar("step_index", 2, Type::Uint64),
        scalar("id", 3, Type::Uint32),
        scalar("status", 4, Type::Uint32),
        scalar("warnings", 5, Type::Uint32),
        scalar("airspeed_mps", 6, Type::Double),
        scalar("bank_rad", 7, Type::Double),
        scalar("flight_path_rad", 8, Type::Double),
        scalar("heading_rad", 9, Type::Double),
        scalar("roll_rate_radps", 10, Type::Double),
        scalar("pitch_rate_radps", 11, Type::Double),
        scalar("alpha_rad", 12, Type::Double),
        scalar("east_m", 13, Type::Double),
        scalar("north_m", 14, Type::Double),
        scalar("altitude_m", 15, Type::Double),
        scalar("engine_speed", 16, Type::Double),
        scalar("fuel_demand", 17, Type::Double),
        scalar("tail_rad", 18, Type::Double),
        scalar("aileron_rad", 19, Type::Double),
        scalar("flap_rad", 20, Type::Double),
        scalar("geopotential_altitude_m", 21, Type::Double),
        scalar("temperature_k", 22, Type::Double),
        scalar("pressure_pa", 23, Type::Double),
        scalar("density_kgpm3", 24, Type::Double),
        scalar("speed_of_sound_mps", 25, Type::Double),
        scalar("gravity_mps2", 26, Type::Double),
        scalar("pressure_ratio", 27, Type::Double),
        scalar("temperature_ratio", 28, Type::Double),
        scalar("density_ratio", 29, Type::Double),
        scalar("mach", 30, Type::Double),
        scalar("dynamic_pressure_pa", 31, Type::Double),
        scalar("equivalent_airspeed_mps", 32, Type::Double),
        scalar("calibrated_airspeed_mps", 33, Type::Double),
        scalar("thrust_n", 34, Type::Double),
        scalar("fuel_flow_kgps", 35, Type::Double),
        scalar("lift_n", 36, Type::Double),
        scalar("drag_n", 37, Type::Double),
        scalar("pitching_moment_nm", 38, Type::Double),
        scalar("rolling_moment_nm", 39, Type::Double),
        scalar("lift_coefficient", 40, Type::Double),
        scalar("alpha_dot_radps", 41, Type::Double),
        scalar("bank_deg", 42, Type::Double),
        scalar("flight_path_deg", 43, Type::Double),
        scalar("heading_deg", 44, Type::Double),
        scalar("alpha_deg", 45, Type::Double),
        scalar("roll_rate_degps", 46, Type::Double),
        scalar("pitch_rate_degps", 47, Type::Double),
        scalar("tail_deg", 48, Type::Double),
        scalar("aileron_deg", 49, Type::Double),
        scalar("flap_deg", 50, Type::Double),
    ];
}

/// One fleet event (ground contact, validity limit or warning, divergence) with the
/// aircraft's state when it happened.
#[derive(Clone, PartialEq, Message)]
pub struct Event {
    /// When it happened (ground contact: interpolated within the step), s.
    #[prost(double, tag = 1)]
    pub time_s: f64,
    #[prost(uint32, tag = 2)]
    pub id: u32,
    /// snake_case kind: ground_contact, limit_exceeded, diverged, above_ceiling,
    /// airspeed_not_positive (these stop the aircraft), high_mach, engine_below_range,
    /// alpha_beyond_validity (warnings).
    #[prost(string, tag = 3)]
    pub kind: String,
    /// True when the aircraft stopped (frozen) because of it; false for warnings.
    #[prost(bool, tag = 4)]
    pub stops_aircraft: bool,
    #[prost(double, tag = 5)]
    pub east_m: f64,
    #[prost(double, tag = 6)]
    pub north_m: f64,
    #[prost(double, tag = 7)]
    pub altitude_m: f64,
    #[prost(double, tag = 8)]
    pub airspeed_mps: f64,
}

impl SkyfleetMessage for Event {
    const SHORT_NAME: &'static str = "Event";
    const FIELDS: &'static [FieldSpec] = &[
        scalar("time_s", 1, Type::Double),
        scalar("id", 2, Type::Uint32),
        scalar("kind", 3, Type::String),
        scalar("stops_aircraft", 4, Type::Bool),
        scalar("east_m", 5, Type::Double),
        scalar("north_m", 6, Type::Double),
        scalar("altitude_m", 7, Type::Double),
        scalar("airspeed_mps", 8, Type::Double),
    ];
}
