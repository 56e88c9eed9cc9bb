//! The Observe sets: the visible outputs of Table 1.2 at t_k, on observation ticks only.
//! Each block's bridge calls that block of the model on the state (and u) at the start of
//! the tick, in the executive's order (SPEC_NOTES §4: environment, aerodynamics,
//! propulsion); [`block_outputs`] chains the same bridges for one aircraft, for the
//! recorder's watch samples. These outputs are for observers only: the step itself
//! computes every block at every stage inside `FlightModel::derivative`.
//!
//! Each set's system runs its block over the fleet as the step does: in parts on the
//! fleet's pool, each part [`LANES`] aircraft at a time through the same generic block
//! functions over `F64s` (`skyfleet_model::batch`), so every aircraft gets exactly the bits
//! of its bridge, which also serves the rest of a part and mixed batches.

use bevy_ecs::prelude::*;
use rayon::prelude::*;

use crate::components::*;
use skyfleet_model::aero::AeroOutputs;
use skyfleet_model::airspeed;
use skyfleet_model::batch::{self, RowKernel};
use skyfleet_model::maths::lanes::{InstructionSet, LANES};
use skyfleet_model::airspeed::Airspeeds;
use skyfleet_model::environment::EnvironmentOutputs;
use skyfleet_model::maths::{F64s, Gather, Real};
use skyfleet_model::flight_model::FlightEnvironment;
use skyfleet_model::motion::FlightPathTrig;
use skyfleet_model::{Controls, FlightModel, State};

/// Flight Environment block (eqs 1.10–1.17): atmosphere and g at h, then the air data at V
/// (eqs 1.75–1.79).
pub fn environment_outputs(model: &FlightModel, x: &State) -> EnvironmentOut {
    let (outputs, speeds) = environment_and_airspeeds(model, x);
    EnvironmentOut::new(&outputs, &speeds)
}

/// The environment block and the air data at V, for one aircraft or a batch in lanes.
#[inline(always)]
fn environment_and_airspeeds<R: Real>(model: &FlightModel<R>, x: &State<R>) -> (EnvironmentOutputs<R>, Airspeeds<R>) {
    let block = model.environment_block(x);
    let speeds = airspeed::airspeeds(x.airspeed_mps, &block.outputs.atmosphere);
    (block.outputs, speeds)
}

/// The environment as the other blocks read it, rebuilt from its outputs.
fn flight_environment(environment: &EnvironmentOut) -> FlightEnvironment {
    FlightEnvironment {
        outputs: environment.to_outputs(),
        mach: environment.mach,
        dynamic_pressure_pa: environment.dynamic_pressure_pa,
    }
}

/// Aerodynamics block (eqs 1.38–1.74): forces, moments and α̇ (closed-form loop) from x, u
/// and the environment.
pub fn aerodynamics_outputs(model: &FlightModel, x: &State, u: &Controls, environment: &EnvironmentOut) -> AeroOut {
    let (outputs, alpha_dot_radps) = aerodynamics_at(model, x, u, &flight_environment(environment));
    aero_out(&outputs, alpha_dot_radps)
}

/// The aerodynamics block and α̇ at x, u in an environment, for one aircraft or a batch.
#[inline(always)]
fn aerodynamics_at<R: Real>(model: &FlightModel<R>, x: &State<R>, u: &Controls<R>, environment: &FlightEnvironment<R>) -> (AeroOutputs<R>, R) {
    model.aerodynamics_block(x, &model.prepare(u), environment, &FlightPathTrig::new(x))
}

/// The component of the block's outputs and α̇.
#[inline(always)]
fn aero_out(outputs: &AeroOutputs, alpha_dot_radps: f64) -> AeroOut {
    AeroOut {
        lift_n: outputs.lift_n,
        drag_n: outputs.drag_n,
        pitching_moment_nm: outputs.pitching_moment_nm,
        rolling_moment_nm: outputs.rolling_moment_nm,
        lift_coefficient: outputs.lift_coefficient,
        alpha_dot_radps,
    }
}

/// Propulsion block (eqs 1.18–1.37): nett thrust and fuel flow from ω and the environment.
pub fn propulsion_outputs(model: &FlightModel, x: &State, environment: &EnvironmentOut) -> PropulsionOut {
    PropulsionOut(model.propulsion_block(x, &flight_environment(environment)))
}

/// One aircraft's observed block outputs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BlockOutputs {
    pub environment: EnvironmentOut,
    pub aero: AeroOut,
    pub propulsion: PropulsionOut,
}

/// Every block's outputs for one aircraft, through the same bridges as the Observe sets.
pub fn block_outputs(model: &FlightModel, x: &State, u: &Controls) -> BlockOutputs {
    let environment = environment_outputs(model, x);
    BlockOutputs {
        aero: aerodynamics_outputs(model, x, u, &environment),
        propulsion: propulsion_outputs(model, x, &environment),
        environment,
    }
}

/// [`block_outputs`] of each listed aircraft (the recorder's watch list), in lanes: `out[i]`
/// gets the bits of `block_outputs(rows[i])`, whatever the instruction set.
pub fn listed_block_outputs(rows: &[(&FlightModel, &State, &Controls)], out: &mut Vec<Option<BlockOutputs>>) {
    out.clear();
    out.resize(rows.len(), None);
    batch::compute_rows(InstructionSet::detected(), &ListedRows { rows }, 0, out);
}

/// [`ObserveSet::Environment`](crate::schedule::ObserveSet), in lanes on the pool.
pub fn observe_environment(models: Res<ModelTable>, workers: Res<WorkerPool>, mut query: Query<(&FlightState, &Aircraft, &mut EnvironmentOut)>) {
    for (states, aircraft, mut out) in query.contiguous_iter_mut().expect("fleet components use table storage") {
        fill_rows(&workers, &EnvironmentRows { rows: TableRows { models: &models.0, aircraft, states } }, &mut out);
    }
}

/// [`ObserveSet::Aerodynamics`](crate::schedule::ObserveSet), in lanes on the pool.
pub fn observe_aerodynamics(
    models: Res<ModelTable>,
    workers: Res<WorkerPool>,
    mut query: Query<(&FlightState, &ControlInputs, &Aircraft, &EnvironmentOut, &mut AeroOut)>,
) {
    for (states, controls, aircraft, environment, mut out) in query.contiguous_iter_mut().expect("fleet components use table storage") {
        fill_rows(&workers, &AeroRows { rows: TableRows { models: &models.0, aircraft, states }, controls, environment }, &mut out);
    }
}

/// [`ObserveSet::Propulsion`](crate::schedule::ObserveSet), in lanes on the pool.
pub fn observe_propulsion(
    models: Res<ModelTable>,
    workers: Res<WorkerPool>,
    mut query: Query<(&FlightState, &Aircraft, &EnvironmentOut, &mut PropulsionOut)>,
) {
    for (states, aircraft, environment, mut out) in query.contiguous_iter_mut().expect("fleet components use table storage") {
        fill_rows(&workers, &PropulsionRows { rows: TableRows { models: &models.0, aircraft, states }, environment }, &mut out);
    }
}

/// Fills one table's output column with `kernel`'s values: in parts on the pool above its
/// threshold, each part in batches of lanes ([`batch::compute_rows`]); the bits never
/// depend on the split or the instruction set.
fn fill_rows<K: RowKernel + Sync>(workers: &WorkerPool, kernel: &K, out: &mut [K::Out])
where
    K::Out: Send,
{
    let set = InstructionSet::detected();
    let Some(pool) = workers.pool.as_ref().filter(|_| out.len() >= workers.parallel_threshold) else {
        return batch::compute_rows(set, kernel, 0, out);
    };
    let chunk = workers.chunk_for(out.len());
    pool.install(|| out.par_chunks_mut(chunk).enumerate().for_each(|(part, values)| batch::compute_rows(set, kernel, part * chunk, values)));
}

/// The rows of one table every block reads: the model and x of each aircraft.
struct TableRows<'a> {
    models: &'a [FlightModel],
    aircraft: &'a [Aircraft],
    states: &'a [FlightState],
}

impl TableRows<'_> {
    #[inline(always)]
    fn model(&self, row: usize) -> &FlightModel {
        &self.models[self.aircraft[row].model.0 as usize]
    }

    #[inline(always)]
    fn states(&self, first_row: usize) -> State<F64s> {
        State::gather(std::array::from_fn(|lane| &self.states[first_row + lane].0))
    }
}

/// The environment as a batch of blocks reads it, rebuilt lane by lane from its outputs.
#[inline(always)]
fn flight_environments(environment: &[EnvironmentOut], first_row: usize) -> FlightEnvironment<F64s> {
    let each: [FlightEnvironment; LANES] = std::array::from_fn(|lane| flight_environment(&environment[first_row + lane]));
    Gather::gather(each.each_ref())
}

struct EnvironmentRows<'a> {
    rows: TableRows<'a>,
}

impl RowKernel for EnvironmentRows<'_> {
    type Out = EnvironmentOut;
    #[inline(always)]
    fn model(&self, row: usize) -> &FlightModel {
        self.rows.model(row)
    }
    fn one(&self, row: usize) -> EnvironmentOut {
        environment_outputs(self.model(row), &self.rows.states[row].0)
    }
    #[inline(always)]
    fn batch(&self, model: &FlightModel<F64s>, first_row: usize) -> [EnvironmentOut; LANES] {
        let x = self.rows.states(first_row);
        let (outputs, speeds) = environment_and_airspeeds(model, &x);
        std::array::from_fn(|lane| EnvironmentOut::new(&outputs.lane(lane), &speeds.lane(lane)))
    }
}

struct AeroRows<'a> {
    rows: TableRows<'a>,
    controls: &'a [ControlInputs],
    environment: &'a [EnvironmentOut],
}

impl RowKernel for AeroRows<'_> {
    type Out = AeroOut;
    #[inline(always)]
    fn model(&self, row: usize) -> &FlightModel {
        self.rows.model(row)
    }
    fn one(&self, row: usize) -> AeroOut {
        aerodynamics_outputs(self.model(row), &self.rows.states[row].0, &self.controls[row].0, &self.environment[row])
    }
    #[inline(always)]
    fn batch(&self, model: &FlightModel<F64s>, first_row: usize) -> [AeroOut; LANES] {
        let x = self.rows.states(first_row);
        let u = Controls::gather(std::array::from_fn(|lane| &self.controls[first_row + lane].0));
        let environment = flight_environments(self.environment, first_row);
        let (outputs, alpha_dot_radps) = aerodynamics_at(model, &x, &u, &environment);
        std::array::from_fn(|lane| aero_out(&outputs.lane(lane), alpha_dot_radps.lane(lane)))
    }
}

struct PropulsionRows<'a> {
    rows: TableRows<'a>,
    environment: &'a [EnvironmentOut],
}

impl RowKernel for PropulsionRows<'_> {
    type Out = PropulsionOut;
    #[inline(always)]
    fn model(&self, row: usize) -> &FlightModel {
        self.rows.model(row)
    }
    fn one(&self, row: usize) -> PropulsionOut {
        propulsion_outputs(self.model(row), &self.rows.states[row].0, &self.environment[row])
    }
    #[inline(always)]
    fn batch(&self, model: &FlightModel<F64s>, first_row: usize) -> [PropulsionOut; LANES] {
        let x = self.rows.states(first_row);
        let outputs = model.propulsion_block(&x, &flight_environments(self.environment, first_row));
        std::array::from_fn(|lane| PropulsionOut(outputs.lane(lane)))
    }
}

/// Listed aircraft, each with its model, x and u: every block of each.
struct ListedRows<'a, 'r> {
    rows: &'a [(&'r FlightModel, &'r State, &'r Controls)],
}

impl RowKernel for ListedRows<'_, '_> {
    type Out = Option<BlockOutputs>;
    #[inline(always)]
    fn model(&self, row: usize) -> &FlightModel {
        self.rows[row].0
    }
    fn one(&self, row: usize) -> Option<BlockOutputs> {
        let (model, x, u) = self.rows[row];
        Some(block_outputs(model, x, u))
    }
    /// The blocks in the bridges' order, each reading the environment as rebuilt from its
    /// outputs (as [`aerodynamics_outputs`] and [`propulsion_outputs`] do).
    #[inline(always)]
    fn batch(&self, model: &FlightModel<F64s>, first_row: usize) -> [Option<BlockOutputs>; LANES] {
        let rows = &self.rows[first_row..first_row + LANES];
        let x = State::gather(std::array::from_fn(|lane| rows[lane].1));
        let u = Controls::gather(std::array::from_fn(|lane| rows[lane].2));
        let (outputs, speeds) = environment_and_airspeeds(model, &x);
        let environment: [EnvironmentOut; LANES] = std::array::from_fn(|lane| EnvironmentOut::new(&outputs.lane(lane), &speeds.lane(lane)));
        let read_environment = flight_environments(&environment, 0);
        let (aero, alpha_dot_radps) = aerodynamics_at(model, &x, &u, &read_environment);
        let propulsion = model.propulsion_block(&x, &read_environment);
        std::array::from_fn(|lane| {
            Some(BlockOutputs {
                environment: environment[lane],
                aero: aero_out(&aero.lane(lane), alpha_dot_radps.lane(lane)),
                propulsion: PropulsionOut(propulsion.lane(lane)),
            })
        })
    }
}

/// [`ObserveSet::Motion`](crate::schedule::ObserveSet): x(t_k), captured before the step.
pub fn observe_motion(mut query: Query<(&FlightState, &mut MotionOutputs)>) {
    for (state, mut output) in &mut query {
        output.0 = state.0;
    }
}
