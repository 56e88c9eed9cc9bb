//! Scheduled input signals: steps, ramps, pulses, doublets and sinusoids, added to the base
//! controls. Values in SI (radians for surfaces, referred fuel-flow units for fuel).

use std::f64::consts::TAU;

/// Which input a signal drives.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ControlChannel {
    /// Fuel demand f.
    Fuel,
    /// All-moving tail δ_T.
    Tail,
    /// Aileron δ_A.
    Aileron,
    /// Flap δ_F.
    Flap,
}

/// The form of a signal in time.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Shape {
    /// amplitude from start on.
    Step,
    /// 0 → amplitude linearly over duration, then held.
    Ramp,
    /// amplitude for duration, then 0.
    Pulse,
    /// +amplitude for duration/2, −amplitude for duration/2, then 0.
    Doublet,
    /// amplitude · sin(2π (t − start)/period) for duration (0: forever).
    Sine,
}

/// One scheduled signal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Signal {
    pub channel: ControlChannel,
    pub shape: Shape,
    pub start_s: f64,
    /// SI: rad for surfaces, nondimensional for fuel.
    pub amplitude: f64,
    pub duration_s: f64,
    pub period_s: f64,
}

impl Signal {
    /// The signal's value at time t.
    pub fn value(&self, time_s: f64) -> f64 {
        let elapsed = time_s - self.start_s;
        if elapsed < 0.0 {
            return 0.0;
        }
        let within = elapsed < self.duration_s;
        match self.shape {
            Shape::Step => self.amplitude,
            Shape::Ramp if within => self.amplitude * elapsed / self.duration_s,
            Shape::Ramp => self.amplitude,
            Shape::Pulse if within => self.amplitude,
            Shape::Doublet if within && elapsed < 0.5 * self.duration_s => self.amplitude,
            Shape::Doublet if within => -self.amplitude,
            Shape::Sine if within || self.duration_s == 0.0 => self.amplitude * crate::maths::sin_cos(TAU * elapsed / self.period_s).0,
            Shape::Pulse | Shape::Doublet | Shape::Sine => 0.0,
        }
    }
}
