//! Piloted aircraft in the fleet: the plans fly inside the step's pass (the air read from the
//! first stage's terms, eight aircraft at a time) and, on observation ticks, in the Controls
//! set. Every path gives each aircraft the bits of the one-aircraft `step::advance_lane`:
//! - `every_instruction_set_flies_the_scalar_pilot_bits`: the batch kernel on every
//!   instruction set against `advance_lane` aircraft by aircraft, for a mixed fleet (four
//!   plans, held aircraft, two models whose atmospheres differ above 11 km).
//! - `pilots_fly_the_same_bits_in_the_pass_and_in_the_controls_set`: the ECS fleet with 1
//!   and 2 threads, observing every third tick (the Controls set flies the pilots) or never
//!   (the pass does), against the scalar reference, in which a plan stops with its
//!   aircraft: one flown into the ground keeps the controls and memory it landed with. The
//!   plain loop of the benchmarks (`plain_loop::PlainFleet`) flies the same bits.

use std::path::Path;

use skyfleet::pilot::autopilot::{AutopilotGains, ControlScaling};
use skyfleet::pilot::{Autopilot, AutopilotMemory, AutopilotTargets, ControlChannel, ControlPlan, Pilot, PlanEntry, Shape, Signal};
use skyfleet::integrator::Integrator;
use skyfleet::maths::lanes::InstructionSet;
use skyfleet::model::airspeed::SpeedSpec;
use skyfleet::model::environment::TropopausePressure;
use skyfleet::model::{AircraftDefinition, Controls, FlightModel, State};
use skyfleet::step::{self, FlightStatus, Health, Lane};
use skyfleet::systems::pilots::Piloting;
use skyfleet::systems::{Aircraft, ControlInputs, Fleet, FleetConfig, Status};
use skyfleet::trim::closed_form_level_trim;

const DT_S: f64 = 0.01;
const STEPS: usize = 400;
const COUNT: usize = 45;

/// The transport with the printed (0) and the derived (1) tropopause pressure.
fn models() -> [FlightModel; 2] {
    let definition = AircraftDefinition::from_file(Path::new("scenes/aircraft/transport.toml")).expect("shipped aircraft loads");
    let mut derived = definition.clone();
    derived.options.environment.tropopause_pressure = TropopausePressure::Derived;
    [FlightModel::new(&definition).expect("valid"), FlightModel::new(&derived).expect("valid")]
}

/// Four plans: altitude, CAS and heading hold; a descent at a vertical speed holding Mach
/// with a bank target; TAS hold under a tail doublet with a target change at 1.5 s; open
/// loop only (an aileron step).
fn plans(model: &FlightModel, trim: &(State, Controls)) -> Vec<PlanEntry> {
    let (state, base) = *trim;
    let scaling = ControlScaling::for_model(model, &state, &base);
    let autopilot = |targets: AutopilotTargets, schedule| Autopilot {
        targets,
        schedule,
        max_vertical_speed_mps: 10.0,
        bank_limit_rad: 0.5,
        gains: AutopilotGains::default(),
    };
    let climb = AutopilotTargets { altitude_m: Some(state.altitude_m + 300.0), airspeed: Some(SpeedSpec::Cas(120.0)), heading_rad: Some(1.0), ..Default::default() };
    let descent = AutopilotTargets { vertical_speed_mps: Some(-40.0), airspeed: Some(SpeedSpec::Mach(0.7)), bank_rad: Some(0.3), ..Default::default() };
    let tas = AutopilotTargets { airspeed: Some(SpeedSpec::Tas(state.airspeed_mps + 5.0)), ..Default::default() };
    let change = skyfleet::pilot::TargetChange { at_s: 1.5, targets: AutopilotTargets { airspeed: Some(SpeedSpec::Eas(118.0)), ..Default::default() } };
    let signal = |channel, shape, amplitude| Signal { channel, shape, start_s: 0.5, amplitude, duration_s: 2.0, period_s: 1.0 };
    let plan = |signals, autopilot| PlanEntry { plan: ControlPlan { base, signals, autopilot }, scaling };
    vec![
        plan(vec![], Some(autopilot(climb, vec![]))),
        plan(vec![], Some(autopilot(descent, vec![]))),
        plan(vec![signal(ControlChannel::Tail, Shape::Doublet, 0.01)], Some(autopilot(tas, vec![change]))),
        plan(vec![signal(ControlChannel::Aileron, Shape::Step, 0.02)], None),
    ]
}

/// One aircraft of the test fleet.
#[derive(Clone, Debug)]
struct Row {
    model: usize,
    state: State,
    controls: Controls,
    plan: Option<usize>,
    memory: AutopilotMemory,
    health: Health,
}

/// 45 aircraft (the §-trim at 9 km moved up) at 10 900 m and 11 500 m, the two models in
/// turns of four (every plan flies both), the second where the models' pressures differ; every fifth held; one diving from 40 m into the ground under the descent plan, one with
/// a NaN airspeed, one already landed.
fn fleet(trim: &(State, Controls)) -> Vec<Row> {
    (0..COUNT)
        .map(|index| {
            let model = (index / 4) % 2;
            let altitude_m = if model == 0 { 10_900.0 } else { 11_500.0 } + 3.0 * index as f64;
            let mut row = Row {
                model,
                state: State { altitude_m, airspeed_mps: trim.0.airspeed_mps + 0.5 * index as f64, ..trim.0 },
                controls: trim.1,
                plan: (index % 5 != 4).then_some(index % 4),
                memory: AutopilotMemory::default(),
                health: Health::default(),
            };
            match index {
                9 => (row.state.altitude_m, row.state.flight_path_rad, row.plan) = (40.0, -0.3, Some(1)),
                17 => row.state.airspeed_mps = f64::NAN,
                25 => row.health.status = FlightStatus::Landed,
                _ => {}
            }
            row
        })
        .collect()
}

fn setup() -> ([FlightModel; 2], Vec<PlanEntry>, Vec<Row>) {
    let models = models();
    let point = closed_form_level_trim(&models[0], 9000.0, SpeedSpec::Mach(0.7)).expect("trim exists");
    let trim = (point.state, point.controls);
    (models, plans(&models[0], &trim), fleet(&trim))
}

fn lanes<'a>(models: &'a [FlightModel; 2], plans: &'a [PlanEntry], rows: &'a mut [Row]) -> impl Iterator<Item = Lane<'a>> {
    rows.iter_mut().map(|row| Lane {
        model: &models[row.model],
        state: &mut row.state,
        controls: &mut row.controls,
        pilot: row.plan.map(|plan| Pilot { plan: &plans[plan], memory: &mut row.memory }),
        health: &mut row.health,
    })
}

/// The scalar reference: `advance_lane` aircraft by aircraft.
fn scalar_run(models: &[FlightModel; 2], plans: &[PlanEntry], mut rows: Vec<Row>) -> Vec<Row> {
    for index in 0..STEPS {
        for lane in lanes(models, plans, &mut rows) {
            step::advance_lane(Integrator::Rk4, DT_S, index as f64 * DT_S, lane);
        }
    }
    rows
}

/// State, controls, memory and health of each aircraft, as bits.
fn bits(rows: &[Row]) -> Vec<Vec<u64>> {
    rows.iter()
        .map(|row| {
            let memory = [row.memory.flight_path_integral_rad_s, row.memory.speed_integral_m, row.memory.vertical_speed_command_mps];
            let controls = [row.controls.fuel_demand, row.controls.tail_rad, row.controls.aileron_rad, row.controls.flap_rad];
            let health = [row.health.status as u64, row.health.warnings as u64, row.health.status_time_s.to_bits()];
            row.state.to_array().iter().chain(&controls).chain(&memory).map(|v| v.to_bits()).chain(health).collect()
        })
        .collect()
}

/// The reference run flew what the fleet was built to test.
fn check_reference(start: &[Row], end: &[Row]) {
    assert_eq!(end[9].health.status, FlightStatus::Landed, "the descent reached the ground");
    assert_eq!(end[17].health.status, FlightStatus::Diverged, "the NaN aircraft is flagged");
    assert_eq!(end[25].state.to_array().map(f64::to_bits), start[25].state.to_array().map(f64::to_bits), "landed stays");
    // CAS and EAS holds there work in the speed loop's range (not pinned to a fuel limit),
    // so their conversion at the model's own pressure shows in the bits.
    let holding = |row: &&Row| row.model == 1 && matches!(row.plan, Some(0 | 2)) && row.state.altitude_m > 11_000.0;
    let in_range = |row: &&Row| row.controls.fuel_demand > 0.14 && row.controls.fuel_demand < 0.99;
    let fuel: Vec<_> = end.iter().filter(holding).map(|row| row.controls.fuel_demand).collect();
    assert!(end.iter().filter(holding).filter(in_range).count() >= 4, "derived-pressure CAS/EAS holds above 11 km: fuel {fuel:?}");
    for (index, (end, start)) in end.iter().zip(start).enumerate().filter(|(_, (row, _))| row.plan.is_some() && row.health.status == FlightStatus::Flying) {
        assert_ne!(end.controls, start.controls, "aircraft {index}: its plan moved the controls");
    }
    let held = end.iter().zip(start).filter(|(row, _)| row.plan.is_none());
    assert!(held.clone().count() >= 8 && held.into_iter().all(|(end, start)| end.controls == start.controls), "held aircraft hold");
}

#[test]
fn every_instruction_set_flies_the_scalar_pilot_bits() {
    let (models, plans, start) = setup();
    let reference = scalar_run(&models, &plans, start.clone());
    check_reference(&start, &reference);
    for set in InstructionSet::ALL.into_iter().filter(|set| set.is_available()) {
        let mut rows = start.clone();
        for index in 0..STEPS {
            step::advance_all_on(set, Integrator::Rk4, DT_S, index as f64 * DT_S, lanes(&models, &plans, &mut rows));
        }
        assert_eq!(bits(&rows), bits(&reference), "{} kernel", set.name());
    }
}

/// The test fleet in the ECS engine; its rows after the run.
fn fly_fleet(threads: usize, observe_every: u64, start: &[Row], models: &[FlightModel; 2], plans: &[PlanEntry]) -> Vec<Row> {
    let config = FleetConfig { threads, observe_every, parallel_threshold: 16, chunk_size: 20, dt_s: DT_S, ..FleetConfig::default() };
    let mut fleet = Fleet::new(config).expect("fleet builds");
    let model_refs = models.map(|model| fleet.add_model(model));
    let plan_ids: Vec<u32> = plans.iter().map(|plan| fleet.add_plan(plan.clone())).collect();
    let spawned = start.iter().map(|row| (model_refs[row.model], row.state, row.controls, row.plan.map(|plan| plan_ids[plan])));
    fleet.spawn_planned(spawned);
    let landed = fleet.world_mut().query::<(&Aircraft, &mut Status)>().iter_mut(fleet.world_mut()).find(|(a, _)| a.id.0 == 25);
    landed.expect("aircraft 25 exists").1.health.status = FlightStatus::Landed;
    fleet.run(STEPS as u64);
    let world = fleet.world_mut();
    let controls: Vec<(u32, Controls)> = world.query::<(&Aircraft, &ControlInputs)>().iter(world).map(|(a, u)| (a.id.0, u.0)).collect();
    let memories: Vec<(u32, AutopilotMemory)> = world.query::<(&Aircraft, &Piloting)>().iter(world).map(|(a, p)| (a.id.0, p.memory)).collect();
    let states = fleet.states();
    start
        .iter()
        .zip(states)
        .map(|(row, (id, state, health))| Row {
            state,
            health,
            controls: controls.iter().find(|(other, _)| *other == id.0).expect("every aircraft has controls").1,
            memory: memories.iter().find(|(other, _)| *other == id.0).map_or_else(AutopilotMemory::default, |found| found.1),
            ..row.clone()
        })
        .collect()
}

#[test]
fn pilots_fly_the_same_bits_in_the_pass_and_in_the_controls_set() {
    let (models, plans, start) = setup();
    let reference = bits(&scalar_run(&models, &plans, start.clone()));
    for threads in [1, 2] {
        for observe_every in [0, 3] {
            let rows = fly_fleet(threads, observe_every, &start, &models, &plans);
            assert_eq!(bits(&rows), reference, "{threads} thread(s), observing every {observe_every} ticks");
        }
    }
}

#[test]
fn the_plain_loop_flies_the_same_pilot_bits() {
    use skyfleet::plain_loop::PlainFleet;
    let (models, plans, start) = setup();
    let reference = scalar_run(&models, &plans, start.clone());
    // Reversed, the first aircraft pushed holds its controls (aircraft 44): the plain loop
    // keeps no pilot rows until the first flown one arrives.
    for (threads, reversed) in [(1, false), (2, false), (2, true)] {
        let order: Vec<usize> = if reversed { (0..COUNT).rev().collect() } else { (0..COUNT).collect() };
        let mut plain = PlainFleet::new(models[0], DT_S, Integrator::Rk4, threads, 12);
        assert_eq!(plain.add_model(models[1]), 1);
        for plan in &plans {
            plain.add_plan(plan.clone());
        }
        for &index in &order {
            let row = &start[index];
            plain.push_flown(row.model as u32, row.state, row.controls, row.plan.map(|plan| plan as u32));
            if row.health.status == FlightStatus::Landed {
                plain.health.last_mut().expect("just pushed").status = FlightStatus::Landed;
            }
        }
        (0..STEPS).for_each(|_| plain.step());
        assert_eq!(plain.pilots.len(), COUNT);
        let mut rows = start.clone();
        for (slot, &index) in order.iter().enumerate() {
            rows[index].state = plain.states[slot];
            rows[index].controls = plain.controls[slot];
            rows[index].memory = plain.pilots[slot].map_or_else(AutopilotMemory::default, |(_, memory)| memory);
            rows[index].health = plain.health[slot];
        }
        assert_eq!(bits(&rows), bits(&reference), "{threads} thread(s), reversed: {reversed}");
    }
    // A fleet that only holds its controls keeps no pilot rows at all.
    let mut held = PlainFleet::new(models[0], DT_S, Integrator::Rk4, 1, 12);
    held.push(start[4].state, start[4].controls);
    held.step();
    assert!(held.pilots.is_empty() && held.states[0] != start[4].state);
}
