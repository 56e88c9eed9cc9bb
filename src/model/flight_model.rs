//! The executive of the Simple Flight Model (Figure 1.17, eqs 1.80–1.81): it orders the
//! blocks of one derivative evaluation exactly as SPEC_NOTES §4 and nothing else.
//!
//! `physics` is G of eq 1.80 ((v, y) from (u, x)); `dynamics` is H of eq 1.81 (ẋ from
//! (v, x)). The engine, trim, linearisation and tests all call these.

use super::aero::{self, AeroConstants, AeroInputs, AeroOutputs, ControlTerms};
use super::aircraft::{AircraftDefinition, AircraftError};
use super::environment::{self, AltitudeTerms, EnvironmentOptions, EnvironmentOutputs};
use super::motion::{self, FlightPathTrig, Interface, MotionConstants};
use super::propulsion::{self, EngineDefinition, PropulsionInputs, PropulsionOutputs};
use super::state::{Controls, State};
use crate::maths::lanes::{LANES, LaneKernel};

/// One aircraft, ready to evaluate: the definition's numbers with every state-independent
/// quantity precomputed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlightModel {
    pub environment: EnvironmentOptions,
    pub engine: EngineDefinition,
    pub aero: AeroConstants,
    pub motion: MotionConstants,
}

/// The visible outputs y (Table 1.2 plus the gaps SPEC_NOTES §2.10 lists).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outputs {
    pub environment: EnvironmentOutputs,
    /// M_N (eq 1.15).
    pub mach: f64,
    /// Q = ρV²/2, Pa (eq 1.38).
    pub dynamic_pressure_pa: f64,
    pub aero: AeroOutputs,
    pub propulsion: PropulsionOutputs,
    /// α̇ from the closed-form loop, rad/s.
    pub alpha_dot_radps: f64,
}

/// G's result: the interface v and the outputs y.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Physics {
    pub interface: Interface,
    pub outputs: Outputs,
}

/// The Flight Environment block's outputs with the two airspeed quantities every other
/// block reads (SPEC_NOTES §4 steps 1–2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlightEnvironment {
    pub outputs: EnvironmentOutputs,
    /// M_N (eq 1.15).
    pub mach: f64,
    /// Q = ρV²/2, Pa (eq 1.38).
    pub dynamic_pressure_pa: f64,
}

/// The controls u as the stages of one step use them: u-only terms evaluated once.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PreparedControls {
    pub aero: ControlTerms,
    /// ω_d of eq 1.36 (with f clamped to [0.135, 1]).
    pub engine_speed_demand: f64,
}

/// Every transcendental function one derivative evaluation needs, all of the state alone:
/// the flight-path trigonometry (eqs 1.5–1.9) and the altitude's terms (eqs 1.12, 1.14).
/// Evaluated before the blocks, so that a batch of aircraft computes them in vector lanes
/// ([`Self::for_lanes`]) and a single aircraft with the same scalar functions ([`Self::new`]),
/// with identical bits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StateTerms {
    pub trig: FlightPathTrig,
    pub altitude: AltitudeTerms,
}

impl StateTerms {
    #[inline(always)]
    pub fn new(x: &State) -> Self {
        StateTerms { trig: FlightPathTrig::new(x), altitude: AltitudeTerms::new(x.altitude_m) }
    }

    /// The terms of [`LANES`] states, lane by lane bit-identical to [`Self::new`].
    #[inline(always)]
    pub fn for_lanes(states: &[State; LANES]) -> [Self; LANES] {
        let trig = FlightPathTrig::for_lanes(states);
        let altitude = AltitudeTerms::for_lanes(&std::array::from_fn(|lane| states[lane].altitude_m));
        std::array::from_fn(|lane| StateTerms { trig: trig[lane], altitude: altitude[lane] })
    }
}

/// G (eq 1.80) of [`LANES`] aircraft as a kernel for [`crate::maths::lanes::run_on`]: their
/// state terms in vector lanes, then each aircraft's blocks. Lane by lane bit-identical to
/// [`FlightModel::physics`].
pub struct PhysicsLanes<'a> {
    pub models: [&'a FlightModel; LANES],
    pub states: [&'a State; LANES],
    pub controls: [&'a Controls; LANES],
}

impl LaneKernel for PhysicsLanes<'_> {
    type Output = [Physics; LANES];
    #[inline(always)]
    fn run(self) -> [Physics; LANES] {
        let states = self.states.map(|state| *state);
        let terms = StateTerms::for_lanes(&states);
        let prepared = FlightModel::prepare_lanes(self.models, self.controls);
        std::array::from_fn(|lane| self.models[lane].physics_with_terms(&states[lane], &prepared[lane], &terms[lane]))
    }
}

/// One full evaluation: y and ẋ.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Evaluation {
    pub outputs: Outputs,
    pub interface: Interface,
    pub derivative: State,
}

impl FlightModel {
    /// Validates the definition and precomputes its constants.
    pub fn new(aircraft: &AircraftDefinition) -> Result<Self, AircraftError> {
        aircraft.validate()?;
        Ok(FlightModel {
            environment: aircraft.options.environment,
            engine: aircraft.engine,
            aero: AeroConstants::new(aircraft),
            motion: MotionConstants::new(
                aircraft.mass_kg,
                aircraft.roll_inertia_kgm2,
                aircraft.pitch_inertia_kgm2,
                aircraft.options.bank_kinematics,
            ),
        })
    }

    /// The control inputs u with their state-independent terms evaluated (once per step).
    #[inline]
    pub fn prepare(&self, u: &Controls) -> PreparedControls {
        PreparedControls {
            aero: ControlTerms::new(&self.aero, u),
            engine_speed_demand: propulsion::speed_demand(u.fuel_demand),
        }
    }

    /// [`Self::prepare`] of [`LANES`] aircraft, the deflections' sines in vector lanes;
    /// lane by lane the same bits.
    #[inline(always)]
    pub fn prepare_lanes(models: [&FlightModel; LANES], controls: [&Controls; LANES]) -> [PreparedControls; LANES] {
        let aero = ControlTerms::for_lanes(models.map(|model| &model.aero), controls);
        std::array::from_fn(|lane| PreparedControls { aero: aero[lane], engine_speed_demand: propulsion::speed_demand(controls[lane].fuel_demand) })
    }

    /// G (eq 1.80), SPEC_NOTES §4 steps 1–13.
    #[inline]
    pub fn physics(&self, x: &State, u: &Controls) -> Physics {
        self.physics_with_terms(x, &self.prepare(u), &StateTerms::new(x))
    }

    #[inline(always)]
    fn physics_with_terms(&self, x: &State, u: &PreparedControls, terms: &StateTerms) -> Physics {
        let environment = self.environment_block_with(x, &terms.altitude);
        let (aero, alpha_dot_radps) = self.aerodynamics_block(x, u, &environment, &terms.trig);
        let propulsion = self.propulsion_block(x, &environment);
        let gravity = environment.outputs.gravity_mps2;
        let FlightEnvironment { outputs: environment, mach, dynamic_pressure_pa } = environment;
        Physics {
            interface: Interface {
                lift_n: aero.lift_n,
                drag_n: aero.drag_n,
                pitching_moment_nm: aero.pitching_moment_nm,
                rolling_moment_nm: aero.rolling_moment_nm,
                thrust_n: propulsion.thrust_total_n,
                gravity_mps2: gravity,
                engine_speed_demand: u.engine_speed_demand,
            },
            outputs: Outputs { environment, mach, dynamic_pressure_pa, aero, propulsion, alpha_dot_radps },
        }
    }

    /// Flight Environment block, SPEC_NOTES §4 steps 1–2: atmosphere, g, Q and M_N at x.
    #[inline(always)]
    pub fn environment_block(&self, x: &State) -> FlightEnvironment {
        self.environment_block_with(x, &AltitudeTerms::new(x.altitude_m))
    }

    /// [`Self::environment_block`] with the altitude's terms already computed.
    #[inline(always)]
    pub fn environment_block_with(&self, x: &State, terms: &AltitudeTerms) -> FlightEnvironment {
        let outputs = environment::evaluate_with(x.altitude_m, terms, &self.environment);
        let atmosphere = &outputs.atmosphere;
        let airspeed = x.airspeed_mps;
        FlightEnvironment {
            mach: environment::mach_number(airspeed, atmosphere.speed_of_sound_mps),
            dynamic_pressure_pa: 0.5 * atmosphere.density_kgpm3 * airspeed * airspeed,
            outputs,
        }
    }

    /// Propulsion block physics, SPEC_NOTES §4 step 13: N and fuel flow of all engines.
    #[inline(always)]
    pub fn propulsion_block(&self, x: &State, environment: &FlightEnvironment) -> PropulsionOutputs {
        let atmosphere = &environment.outputs.atmosphere;
        let inputs = PropulsionInputs {
            speed: x.engine_speed,
            mach: environment.mach,
            delta_rel: atmosphere.delta_rel,
            theta_rel: atmosphere.theta_rel,
            sigma_rel: atmosphere.sigma_rel,
        };
        propulsion::evaluate(&inputs, &self.engine)
    }

    /// Aerodynamics block, SPEC_NOTES §4 steps 3–12, with the α̇ loop of step 9 solved in
    /// closed form. Returns the forces and moments and α̇.
    #[inline(always)]
    pub fn aerodynamics_block(
        &self,
        x: &State,
        u: &PreparedControls,
        environment: &FlightEnvironment,
        trig: &FlightPathTrig,
    ) -> (AeroOutputs, f64) {
        let inputs = AeroInputs::at(x, environment.dynamic_pressure_pa, environment.mach, u.aero);
        let lift = aero::lift_before_lag(&self.aero, &inputs);
        let alpha_dot_radps = motion::alpha_dot_closed_form(
            x.pitch_rate_radps,
            lift.lift_no_lag_n,
            lift.lift_per_alpha_dot,
            self.motion.mass_kg,
            environment.outputs.gravity_mps2,
            lift.inverse_airspeed,
            trig,
        );
        (aero::forces(&self.aero, &inputs, &lift, alpha_dot_radps), alpha_dot_radps)
    }

    /// H (eq 1.81), SPEC_NOTES §4 step 14.
    #[inline]
    pub fn dynamics(&self, v: &Interface, x: &State) -> State {
        motion::state_derivative(&self.motion, &self.engine, v, x, &FlightPathTrig::new(x))
    }

    /// G then H: outputs and the state derivative, with the trigonometry shared.
    #[inline]
    pub fn evaluate(&self, x: &State, u: &Controls) -> Evaluation {
        self.evaluate_prepared(x, &self.prepare(u))
    }

    /// [`Self::evaluate`] with the controls already prepared (the integrator's stages).
    #[inline(always)]
    pub fn evaluate_prepared(&self, x: &State, u: &PreparedControls) -> Evaluation {
        self.evaluate_with_terms(x, u, &StateTerms::new(x))
    }

    /// [`Self::evaluate_prepared`] with the state's transcendental terms already computed.
    #[inline(always)]
    pub fn evaluate_with_terms(&self, x: &State, u: &PreparedControls, terms: &StateTerms) -> Evaluation {
        let physics = self.physics_with_terms(x, u, terms);
        let derivative = motion::state_derivative(&self.motion, &self.engine, &physics.interface, x, &terms.trig);
        Evaluation { outputs: physics.outputs, interface: physics.interface, derivative }
    }

    /// ẋ = f(x, u).
    #[inline]
    pub fn derivative(&self, x: &State, u: &Controls) -> State {
        self.evaluate(x, u).derivative
    }

    /// ẋ = f(x, u) with the controls already prepared.
    #[inline(always)]
    pub fn derivative_prepared(&self, x: &State, u: &PreparedControls) -> State {
        self.evaluate_prepared(x, u).derivative
    }

    /// ẋ with the controls prepared and the state's terms computed (the fleet kernel).
    #[inline(always)]
    pub fn derivative_with_terms(&self, x: &State, u: &PreparedControls, terms: &StateTerms) -> State {
        self.evaluate_with_terms(x, u, terms).derivative
    }

    /// Weight W = m g at an altitude, N.
    pub fn weight_n(&self, altitude_m: f64) -> f64 {
        self.motion.mass_kg * environment::gravity_mps2(altitude_m, self.environment.gravity)
    }
}
