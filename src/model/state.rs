//! The state vector x and input vector u of the Simple Flight Model (eqs 1.1–1.9, 1.36).
//!
//! x = [V, γ1, γ2, γ3, p, q, α, e, n, h, ω], u = [f, δ_T, δ_A, δ_F]. SI units, radians.

/// Number of states in x.
pub const STATE_COUNT: usize = 11;
/// Number of inputs in u.
pub const CONTROL_COUNT: usize = 4;

/// Names of the states in x order, with units, for tables and CSV headers.
pub const STATE_NAMES: [&str; STATE_COUNT] = [
    "V_mps", "gamma1_rad", "gamma2_rad", "gamma3_rad", "p_radps", "q_radps", "alpha_rad", "e_m", "n_m",
    "h_m", "omega",
];
/// Names of the inputs in u order.
pub const CONTROL_NAMES: [&str; CONTROL_COUNT] = ["f", "delta_T_rad", "delta_A_rad", "delta_F_rad"];

/// The state x. The same layout holds the derivative ẋ (each field then per second).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C)]
pub struct State {
    /// V: true airspeed, m/s.
    pub airspeed_mps: f64,
    /// γ1: bank angle about the velocity vector, rad (> 0 right wing down).
    pub bank_rad: f64,
    /// γ2: flight-path angle, rad (> 0 climbing).
    pub flight_path_rad: f64,
    /// γ3: heading (track) angle from North towards East, rad.
    pub heading_rad: f64,
    /// p: roll rate about the velocity vector, rad/s.
    pub roll_rate_radps: f64,
    /// q: pitch rate, rad/s.
    pub pitch_rate_radps: f64,
    /// α: angle of attack, rad.
    pub alpha_rad: f64,
    /// e: East position in the local flat-Earth frame, m.
    pub east_m: f64,
    /// n: North position, m.
    pub north_m: f64,
    /// h: geometric altitude, up, m.
    pub altitude_m: f64,
    /// ω: referred engine speed, nondimensional (Ω/(Ω_max √θ)).
    pub engine_speed: f64,
}

impl State {
    /// x as an array in the chapter's order.
    #[inline]
    pub fn to_array(&self) -> [f64; STATE_COUNT] {
        [
            self.airspeed_mps,
            self.bank_rad,
            self.flight_path_rad,
            self.heading_rad,
            self.roll_rate_radps,
            self.pitch_rate_radps,
            self.alpha_rad,
            self.east_m,
            self.north_m,
            self.altitude_m,
            self.engine_speed,
        ]
    }

    /// x from an array in the chapter's order.
    #[inline]
    pub fn from_array(x: [f64; STATE_COUNT]) -> Self {
        let [airspeed_mps, bank_rad, flight_path_rad, heading_rad, roll_rate_radps, pitch_rate_radps, alpha_rad, east_m, north_m, altitude_m, engine_speed] = x;
        Self {
            airspeed_mps,
            bank_rad,
            flight_path_rad,
            heading_rad,
            roll_rate_radps,
            pitch_rate_radps,
            alpha_rad,
            east_m,
            north_m,
            altitude_m,
            engine_speed,
        }
    }

    /// self + scale · rate, componentwise (one integrator stage).
    #[inline]
    pub fn add_scaled(&self, rate: &State, scale: f64) -> State {
        let (x, r) = (self.to_array(), rate.to_array());
        State::from_array(std::array::from_fn(|i| x[i] + scale * r[i]))
    }

    /// True when every component is finite.
    #[inline]
    pub fn is_finite(&self) -> bool {
        self.to_array().iter().all(|v| v.is_finite())
    }

    /// True when every component is finite in every type it is recorded as (the fleet
    /// snapshot's float32 columns among them): within ±3.4·10³⁸, and so not NaN or infinite.
    #[inline]
    pub fn is_recordable(&self) -> bool {
        self.to_array().iter().all(|value| value.abs() <= f64::from(f32::MAX))
    }
}

/// The control inputs u (external to the model).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C)]
pub struct Controls {
    /// f: referred nondimensional fuel-flow demand (eq 1.36), clamped to [0.135, 1] inside.
    pub fuel_demand: f64,
    /// δ_T: all-moving tail rotation, rad (> 0 trailing edge down, nose-down moment).
    pub tail_rad: f64,
    /// δ_A: aileron deflection, rad (> 0 starboard TE down, rolls left).
    pub aileron_rad: f64,
    /// δ_F: flap deflection, rad (> 0 TE down).
    pub flap_rad: f64,
}

impl Controls {
    /// u as an array in the chapter's order.
    pub fn to_array(&self) -> [f64; CONTROL_COUNT] {
        [self.fuel_demand, self.tail_rad, self.aileron_rad, self.flap_rad]
    }

    /// u from an array in the chapter's order.
    pub fn from_array(u: [f64; CONTROL_COUNT]) -> Self {
        let [fuel_demand, tail_rad, aileron_rad, flap_rad] = u;
        Self { fuel_demand, tail_rad, aileron_rad, flap_rad }
    }
}
