//! The executive of the Simple Flight Model (Figure 1.17, eqs 1.80–1.81): it orders the
//! blocks of one derivative evaluation exactly as SPEC_NOTES §4 and nothing else.
//!
//! `physics` is G of eq 1.80 ((v, y) from (u, x)); `dynamics` is H of eq 1.81 (ẋ from
//! (v, x)). The engine, trim, linearisation and tests all call these.

use super::aero::{self, AeroConstants, AeroInputs, AeroOutputs, ControlTerms};
use super::aircraft::{AircraftDefinition, AircraftError, BankKinematics, DragLift};
use super::environment::{self, AltitudeTerms, EnvironmentOptions, EnvironmentOutputs};
use super::motion::{self, FlightPathTrig, Interface, MotionConstants};
use super::propulsion::{self, EngineConstants, PropulsionInputs, PropulsionOutputs, ThrustKind};
use super::state::{Controls, State};
use crate::maths::lanes::{LANES, LaneKernel};
use crate::maths::{F64s, Gather, Real};

/// One aircraft, ready to evaluate: the definition's numbers with every state-independent
/// quantity precomputed. `FlightModel<F64s>` is a batch of [`LANES`] aircraft that share
/// their [`BatchKey`], one per lane ([`FlightModel::gather`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlightModel<R = f64> {
    pub environment: EnvironmentOptions,
    pub engine: EngineConstants<R>,
    pub aero: AeroConstants<R>,
    pub motion: MotionConstants<R>,
}

/// The switches of a model that choose *which* equations run (not their numbers): what the
/// aircraft of one vector batch must share, so that they stay branches in the kernel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BatchKey {
    pub environment: EnvironmentOptions,
    pub thrust: ThrustKind,
    pub downwash_mach_factor: bool,
    pub tail_q_term: bool,
    pub drag_lift: DragLift,
    pub bank_kinematics: BankKinematics,
}

/// The visible outputs y (Table 1.2 plus the gaps SPEC_NOTES §2.10 lists).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Outputs<R = f64> {
    pub environment: EnvironmentOutputs<R>,
    /// M_N (eq 1.15).
    pub mach: R,
    /// Q = ρV²/2, Pa (eq 1.38).
    pub dynamic_pressure_pa: R,
    pub aero: AeroOutputs<R>,
    pub propulsion: PropulsionOutputs<R>,
    /// α̇ from the closed-form loop, rad/s.
    pub alpha_dot_radps: R,
}

/// G's result: the interface v and the outputs y.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Physics<R = f64> {
    pub interface: Interface<R>,
    pub outputs: Outputs<R>,
}

crate::lane_accessor!(Outputs { environment, mach, dynamic_pressure_pa, aero, propulsion, alpha_dot_radps });
crate::lane_accessor!(Physics { interface, outputs });

/// The Flight Environment block's outputs with the two airspeed quantities every other
/// block reads (SPEC_NOTES §4 steps 1–2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlightEnvironment<R = f64> {
    pub outputs: EnvironmentOutputs<R>,
    /// M_N (eq 1.15).
    pub mach: R,
    /// Q = ρV²/2, Pa (eq 1.38).
    pub dynamic_pressure_pa: R,
}

crate::lane_gather!(FlightEnvironment { outputs, mach, dynamic_pressure_pa });

/// The controls u as the stages of one step use them: u-only terms evaluated once.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PreparedControls<R = f64> {
    pub aero: ControlTerms<R>,
    /// ω_d of eq 1.36 (with f clamped to [0.135, 1]).
    pub engine_speed_demand: R,
}

/// Every transcendental function one derivative evaluation needs, all of the state alone:
/// the flight-path trigonometry (eqs 1.5–1.9) and the altitude's terms (eqs 1.12, 1.14).
/// Evaluated before the blocks, so that the pilots of a batch read the air at x_k from the
/// same terms the first stage uses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StateTerms<R = f64> {
    pub trig: FlightPathTrig<R>,
    pub altitude: AltitudeTerms<R>,
}

impl<R: Real> StateTerms<R> {
    #[inline(always)]
    pub fn new(x: &State<R>) -> Self {
        StateTerms { trig: FlightPathTrig::new(x), altitude: AltitudeTerms::new(x.altitude_m) }
    }
}

/// G (eq 1.80) of [`LANES`] aircraft as a kernel for [`crate::maths::lanes::run_on`], in
/// vector lanes when they share their options (else one by one). Lane by lane
/// bit-identical to [`FlightModel::physics`].
pub struct PhysicsLanes<'a> {
    pub models: [&'a FlightModel; LANES],
    pub states: [&'a State; LANES],
    pub controls: [&'a Controls; LANES],
    /// The models' constants already in lanes (kept by the step for this batch), if any;
    /// else they are gathered.
    pub kept: Option<&'a FlightModel<F64s>>,
}

impl PhysicsLanes<'_> {
    /// G of the batch in lanes, or `None` when its models do not share their options (then
    /// each must be evaluated on its own). For kernels that read only part of G.
    #[inline(always)]
    pub fn in_lanes(&self) -> Option<Physics<F64s>> {
        let gathered;
        let model = match self.kept {
            Some(model) => model,
            None => {
                gathered = FlightModel::gather(self.models)?;
                &gathered
            }
        };
        Some(model.physics(&State::gather(self.states), &Controls::gather(self.controls)))
    }

    /// G of aircraft `lane` on its own.
    #[inline(always)]
    pub fn one(&self, lane: usize) -> Physics {
        self.models[lane].physics(self.states[lane], self.controls[lane])
    }
}

impl LaneKernel for PhysicsLanes<'_> {
    type Output = [Physics; LANES];
    #[inline(always)]
    fn run(self) -> [Physics; LANES] {
        match self.in_lanes() {
            Some(physics) => std::array::from_fn(|lane| physics.lane(lane)),
            None => std::array::from_fn(|lane| self.one(lane)),
        }
    }
}

/// One full evaluation: y and ẋ.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Evaluation<R = f64> {
    pub outputs: Outputs<R>,
    pub interface: Interface<R>,
    pub derivative: State<R>,
}

impl FlightModel<F64s> {
    /// The models of a batch, one per lane, or `None` when they do not share their
    /// [`BatchKey`] (then each must be evaluated on its own).
    #[inline(always)]
    pub fn gather(models: [&FlightModel; LANES]) -> Option<Self> {
        let key = models[0].batch_key();
        if models.iter().any(|model| model.batch_key() != key) {
            return None;
        }
        Some(FlightModel {
            environment: models[0].environment,
            engine: Gather::gather(models.map(|model| &model.engine)),
            aero: Gather::gather(models.map(|model| &model.aero)),
            motion: Gather::gather(models.map(|model| &model.motion)),
        })
    }
}

impl FlightModel {
    /// Validates the definition and precomputes its constants.
    pub fn new(aircraft: &AircraftDefinition) -> Result<Self, AircraftError> {
        aircraft.validate()?;
        Ok(FlightModel {
            environment: aircraft.options.environment,
            engine: EngineConstants::new(&aircraft.engine),
            aero: AeroConstants::new(aircraft),
            motion: MotionConstants::new(
                aircraft.mass_kg,
                aircraft.roll_inertia_kgm2,
                aircraft.pitch_inertia_kgm2,
                aircraft.options.bank_kinematics,
            ),
        })
    }

    /// The switches this model's equations run with.
    pub fn batch_key(&self) -> BatchKey {
        BatchKey {
            environment: self.environment,
            thrust: self.engine.kind(),
            downwash_mach_factor: self.aero.downwash_mach_factor,
            tail_q_term: self.aero.tail_q_term,
            drag_lift: self.aero.drag_lift,
            bank_kinematics: self.motion.bank_kinematics,
        }
    }

    /// Weight W = m g at an altitude, N.
    pub fn weight_n(&self, altitude_m: f64) -> f64 {
        self.motion.mass_kg * environment::gravity_mps2(altitude_m, self.environment.gravity)
    }
}

impl<R: Real> FlightModel<R> {
    /// The control inputs u with their state-independent terms evaluated (once per step).
    #[inline(always)]
    pub fn prepare(&self, u: &Controls<R>) -> PreparedControls<R> {
        PreparedControls {
            aero: ControlTerms::new(&self.aero, u),
            engine_speed_demand: propulsion::speed_demand(u.fuel_demand),
        }
    }

    /// G (eq 1.80), SPEC_NOTES §4 steps 1–13.
    #[inline(always)]
    pub fn physics(&self, x: &State<R>, u: &Controls<R>) -> Physics<R> {
        self.physics_with_terms(x, &self.prepare(u), &StateTerms::new(x))
    }

    #[inline(always)]
    fn physics_with_terms(&self, x: &State<R>, u: &PreparedControls<R>, terms: &StateTerms<R>) -> Physics<R> {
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
    pub fn environment_block(&self, x: &State<R>) -> FlightEnvironment<R> {
        self.environment_block_with(x, &AltitudeTerms::new(x.altitude_m))
    }

    /// [`Self::environment_block`] with the altitude's terms already computed.
    #[inline(always)]
    pub fn environment_block_with(&self, x: &State<R>, terms: &AltitudeTerms<R>) -> FlightEnvironment<R> {
        let outputs = environment::evaluate_with(x.altitude_m, terms, &self.environment);
        let atmosphere = &outputs.atmosphere;
        let airspeed = x.airspeed_mps;
        FlightEnvironment {
            mach: environment::mach_number(airspeed, atmosphere.speed_of_sound_mps),
            dynamic_pressure_pa: atmosphere.density_kgpm3 * 0.5 * airspeed * airspeed,
            outputs,
        }
    }

    /// Propulsion block physics, SPEC_NOTES §4 step 13: N and fuel flow of all engines.
    #[inline(always)]
    pub fn propulsion_block(&self, x: &State<R>, environment: &FlightEnvironment<R>) -> PropulsionOutputs<R> {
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
        x: &State<R>,
        u: &PreparedControls<R>,
        environment: &FlightEnvironment<R>,
        trig: &FlightPathTrig<R>,
    ) -> (AeroOutputs<R>, R) {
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
    #[inline(always)]
    pub fn dynamics(&self, v: &Interface<R>, x: &State<R>) -> State<R> {
        motion::state_derivative(&self.motion, &self.engine, v, x, &FlightPathTrig::new(x))
    }

    /// G then H: outputs and the state derivative, with the trigonometry shared.
    #[inline(always)]
    pub fn evaluate(&self, x: &State<R>, u: &Controls<R>) -> Evaluation<R> {
        self.evaluate_prepared(x, &self.prepare(u))
    }

    /// [`Self::evaluate`] with the controls already prepared (the integrator's stages).
    #[inline(always)]
    pub fn evaluate_prepared(&self, x: &State<R>, u: &PreparedControls<R>) -> Evaluation<R> {
        self.evaluate_with_terms(x, u, &StateTerms::new(x))
    }

    /// [`Self::evaluate_prepared`] with the state's transcendental terms already computed.
    #[inline(always)]
    pub fn evaluate_with_terms(&self, x: &State<R>, u: &PreparedControls<R>, terms: &StateTerms<R>) -> Evaluation<R> {
        let physics = self.physics_with_terms(x, u, terms);
        let derivative = motion::state_derivative(&self.motion, &self.engine, &physics.interface, x, &terms.trig);
        Evaluation { outputs: physics.outputs, interface: physics.interface, derivative }
    }

    /// ẋ = f(x, u).
    #[inline(always)]
    pub fn derivative(&self, x: &State<R>, u: &Controls<R>) -> State<R> {
        self.evaluate(x, u).derivative
    }

    /// ẋ = f(x, u) with the controls already prepared.
    #[inline(always)]
    pub fn derivative_prepared(&self, x: &State<R>, u: &PreparedControls<R>) -> State<R> {
        self.evaluate_prepared(x, u).derivative
    }

    /// ẋ with the controls prepared and the state's terms computed (the fleet kernel).
    #[inline(always)]
    pub fn derivative_with_terms(&self, x: &State<R>, u: &PreparedControls<R>, terms: &StateTerms<R>) -> State<R> {
        self.evaluate_with_terms(x, u, terms).derivative
    }
}
