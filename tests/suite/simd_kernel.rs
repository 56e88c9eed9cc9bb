//! The fleet kernel's vector lanes against the scalar model: every instruction set this CPU
//! has gives every aircraft exactly the bits of the one-aircraft `step::advance`, including
//! aircraft whose arguments leave the fast ranges of the maths (the lanes' fallbacks).

use skyfleet::integrator::Integrator;
use skyfleet::maths::lanes::InstructionSet;
use skyfleet::model::airspeed::SpeedSpec;
use skyfleet::model::{Controls, FlightModel, State};
use skyfleet::plain_loop::dispersed_cruise;
use skyfleet::step::{self, FlightStatus, Health, Lane};
use skyfleet::trim::closed_form_level_trim;
use crate::common;
use common::{transport};

/// 45 aircraft (not a multiple of the 8 lanes): a dispersed cruise, plus one in the
/// stratosphere, one with a heading far beyond the trigonometric reduction, one with a NaN
/// airspeed, one already landed, one diving into the ground within the run.
fn fleet(model: &FlightModel) -> Vec<(State, Controls, Health)> {
    let trim = closed_form_level_trim(model, 9000.0, SpeedSpec::Mach(0.7)).unwrap();
    let mut fleet: Vec<_> =
        dispersed_cruise(&trim.state, &trim.controls, 40).into_iter().map(|(x, u)| (x, u, Health::default())).collect();
    let special = [
        State { altitude_m: 12_500.0, ..trim.state },
        State { heading_rad: 3.0e6, ..trim.state },
        State { airspeed_mps: f64::NAN, ..trim.state },
        State { altitude_m: 0.0, ..trim.state },
        State { altitude_m: 30.0, flight_path_rad: -0.5, ..trim.state },
    ];
    for (index, state) in special.into_iter().enumerate() {
        let health = if index == 3 { Health { status: FlightStatus::Landed, ..Health::default() } } else { Health::default() };
        fleet.insert(7 * index + 3, (state, trim.controls, health));
    }
    // Deflected surfaces (the control terms' sines run in lanes too), some beyond the limits.
    for (index, (_, controls, _)) in fleet.iter_mut().enumerate().filter(|(index, _)| index % 3 == 1) {
        controls.aileron_rad = 0.02 * (index as f64 - 20.0);
        controls.flap_rad = if index % 2 == 0 { 0.15 } else { -0.03 * index as f64 };
    }
    fleet
}

fn run(model: &FlightModel, steps: usize, mut step: impl FnMut(&mut [(State, Controls, Health)], f64)) -> Vec<(State, Controls, Health)> {
    let mut aircraft = fleet(model);
    for index in 0..steps {
        step(&mut aircraft, index as f64 * 0.01);
    }
    aircraft
}

fn bits(fleet: &[(State, Controls, Health)]) -> Vec<(Vec<u64>, FlightStatus, u8, u64)> {
    fleet
        .iter()
        .map(|(x, _, h)| (x.to_array().iter().map(|v| v.to_bits()).collect(), h.status, h.warnings, h.status_time_s.to_bits()))
        .collect()
}

#[test]
fn every_instruction_set_gives_the_scalar_bits() {
    let model = transport();
    let scalar = run(&model, 300, |fleet, time_s| {
        for (x, u, h) in fleet.iter_mut() {
            step::advance(&model, Integrator::Rk4, 0.01, time_s, x, u, h);
        }
    });
    let statuses: Vec<_> = scalar.iter().map(|(_, _, h)| h.status).collect();
    assert!(statuses.contains(&FlightStatus::Diverged), "the NaN aircraft is flagged: {statuses:?}");
    assert!(statuses.iter().filter(|s| **s == FlightStatus::Landed).count() == 2, "{statuses:?}");
    assert!(scalar.iter().any(|(x, _, _)| x.altitude_m > 12_000.0), "the stratosphere aircraft flew");
    for set in InstructionSet::ALL.into_iter().filter(|set| set.is_available()) {
        for integrator in [Integrator::Rk4, Integrator::Rk2, Integrator::Euler] {
            let reference = if integrator == Integrator::Rk4 {
                bits(&scalar)
            } else {
                bits(&run(&model, 300, |fleet, time_s| {
                    for (x, u, h) in fleet.iter_mut() {
                        step::advance(&model, integrator, 0.01, time_s, x, u, h);
                    }
                }))
            };
            let lanes = run(&model, 300, |fleet, time_s| {
                let lanes = fleet.iter_mut().map(|(state, controls, health)| Lane { model: &model, state, controls, pilot: None, health });
                step::advance_all_on(set, integrator, 0.01, time_s, lanes);
            });
            assert_eq!(bits(&lanes), reference, "{} kernel, {integrator:?}", set.name());
        }
    }
}

/// Models that differ in their numbers (gathered into lanes) and in their equations' switches
/// (a batch that mixes switches flies one by one).
fn mixed_models() -> Vec<FlightModel> {
    mixed_models_weighing(1.0)
}

/// [`mixed_models`] with every mass scaled by `mass_factor`.
fn mixed_models_weighing(mass_factor: f64) -> Vec<FlightModel> {
    use skyfleet::model::aircraft::{BankKinematics, DragLift};
    use skyfleet::model::environment::{GravityModel, TropopausePressure};
    use skyfleet::model::propulsion::ThrustModel;
    let transport = common::transport_definition();
    let bizjet = common::aircraft("bizjet");
    let mut switched = transport.clone();
    switched.options.tail_q_term = true;
    switched.options.downwash_mach_factor = true;
    switched.options.drag_lift = DragLift::Wing;
    switched.options.bank_kinematics = BankKinematics::Exact;
    switched.options.environment.gravity = GravityModel::InverseSquare;
    switched.options.environment.tropopause_pressure = TropopausePressure::Derived;
    let mut turbofan = transport.clone();
    turbofan.engine.thrust_model = ThrustModel::BartelYoungHowe { bypass_ratio: 5.0, variant: Default::default() };
    let mut definitions = [transport, bizjet, switched, turbofan];
    definitions.iter_mut().for_each(|definition| definition.mass_kg *= mass_factor);
    definitions.iter().map(common::model_of).collect()
}

/// The lanes of a fleet whose aircraft `i` flies `models[kinds[i]]`, holding its controls.
fn mixed_lanes<'a>(fleet: &'a mut [(State, Controls, Health)], kinds: &'a [usize], models: &'a [FlightModel]) -> impl Iterator<Item = Lane<'a>> {
    fleet.iter_mut().zip(kinds).map(|((state, controls, health), kind)| Lane { model: &models[*kind], state, controls, pilot: None, health })
}

#[test]
fn mixed_fleets_give_every_aircraft_its_scalar_bits() {
    let models = mixed_models();
    assert!(models[0].batch_key() == models[1].batch_key(), "transport and bizjet share a batch (gathered constants)");
    assert!(models[0].batch_key() != models[2].batch_key() && models[0].batch_key() != models[3].batch_key());
    // Runs of 8 of one kind (16 transports, 8 bizjets, 8 switched, 8 turbofans: whole
    // batches of each), then every kind interleaved (mixed batches).
    let runs = [0, 0, 1, 2, 3].into_iter().flat_map(|kind| std::iter::repeat_n(kind, 8));
    let kinds: Vec<usize> = runs.chain((0..40).map(|index| [0, 1, 0, 2, 3, 1][index % 6])).collect();
    let run_fleet = |advance: &dyn Fn(&mut [(State, Controls, Health)], f64)| {
        let mut fleet = fleet(&models[0]);
        fleet.extend(fleet.clone());
        fleet.truncate(kinds.len());
        for index in 0..200 {
            advance(&mut fleet, index as f64 * 0.01);
        }
        fleet
    };
    let scalar = run_fleet(&|fleet, time_s| {
        for ((x, u, h), kind) in fleet.iter_mut().zip(&kinds) {
            step::advance(&models[*kind], Integrator::Rk4, 0.01, time_s, x, u, h);
        }
    });
    let flying = scalar.iter().filter(|(_, _, h)| h.status == FlightStatus::Flying).count();
    assert!(flying > 60, "{flying} of {} still flying", scalar.len());
    let by_kind = |kind: usize| scalar.iter().zip(&kinds).filter(|(_, k)| **k == kind).map(|((x, _, _), _)| x.airspeed_mps).sum::<f64>();
    assert!(by_kind(0) != by_kind(2), "the switches change the flight");
    for set in InstructionSet::ALL.into_iter().filter(|set| set.is_available()) {
        let lanes = run_fleet(&|fleet, time_s| {
            step::advance_all_on(set, Integrator::Rk4, 0.01, time_s, mixed_lanes(fleet, &kinds, &models));
        });
        assert_eq!(bits(&lanes), bits(&scalar), "{} kernel, mixed fleet", set.name());
    }
}

/// The engine's Step pass keeps the gathered constants of batches that mix models from tick
/// to tick (`step::advance_all_kept`). Every aircraft still gets its scalar bits: while the
/// batches shift as aircraft stop (a kept slot then meets other aircraft), and when the
/// fleet flies other models from tick 100 on (clones elsewhere in memory, heavier), which
/// the slots must not mistake for the models they kept.
#[test]
fn kept_lane_constants_follow_their_batches_and_their_models() {
    let (light, heavy) = (mixed_models(), mixed_models_weighing(1.2));
    let kinds: Vec<usize> = (0..45).map(|index| [0, 1, 0, 0, 1, 2, 3, 1][index % 8]).collect();
    let models_at = |index: usize| if index < 100 { &light } else { &heavy };
    let scalar = run(&light[0], 200, |fleet, time_s| {
        let models = models_at((time_s / 0.01).round() as usize);
        for ((x, u, h), kind) in fleet.iter_mut().zip(&kinds) {
            step::advance(&models[*kind], Integrator::Rk4, 0.01, time_s, x, u, h);
        }
    });
    let stopped = scalar.iter().filter(|(_, _, h)| h.status != FlightStatus::Flying).count();
    assert!((3..40).contains(&stopped), "{stopped} of {} stopped: the batches shift", scalar.len());
    let unkept = run(&light[0], 200, |fleet, time_s| {
        for (x, u, h) in fleet.iter_mut() {
            step::advance(&light[0], Integrator::Rk4, 0.01, time_s, x, u, h);
        }
    });
    assert!(bits(&scalar) != bits(&unkept), "the mixed and heavier models change the flight");
    for set in InstructionSet::ALL.into_iter().filter(|set| set.is_available()) {
        let mut slots: Vec<step::LaneSlot> = (0..kinds.len().div_ceil(16)).map(|_| step::LaneSlot::default()).collect();
        let kept = run(&light[0], 200, |fleet, time_s| {
            let models = models_at((time_s / 0.01).round() as usize);
            step::advance_all_kept(set, Integrator::Rk4, 0.01, time_s, mixed_lanes(fleet, &kinds, models), &mut slots);
        });
        assert_eq!(bits(&kept), bits(&scalar), "{} kernel, kept constants", set.name());
    }
}

#[test]
fn environment_variable_choice_never_exceeds_the_cpu() {
    for request in [None, Some("baseline"), Some("avx2"), Some("avx512"), Some("nonsense")] {
        let set = InstructionSet::chosen(request);
        assert!(set.is_available(), "{request:?} chose {set:?}");
    }
    assert_eq!(InstructionSet::chosen(Some("baseline")), InstructionSet::Baseline);
}

/// A `SKYFLEET_SIMD` the program does not know is a one-line input error naming the
/// variable, the value and the allowed ones, before any work; a known one picks the set the
/// run reports (a typo such as `avx-512` used to fly the default set without a word).
#[test]
fn an_unknown_simd_request_is_refused_and_a_known_one_is_reported() {
    let bench = |value: &str| {
        std::process::Command::new(common::skyfleet_binary())
            .env("SKYFLEET_SIMD", value)
            .args(["bench", "--aircraft", "32", "--steps", "4", "--no-baseline", "--json"])
            .output()
            .expect("skyfleet runs")
    };
    for typo in ["avx-512", "AVX2", ""] {
        let output = bench(typo);
        crate::common::assert_input_error(&output, &["SKYFLEET_SIMD", &format!("'{typo}'"), "baseline, avx2 or avx512"]);
        assert!(output.stdout.is_empty(), "{typo:?}: nothing run");
    }
    let baseline = bench("baseline");
    assert!(baseline.status.success(), "{}", String::from_utf8_lossy(&baseline.stderr));
    let report: serde_json::Value = serde_json::from_slice(&baseline.stdout).expect("JSON");
    assert_eq!(report["instruction_set"], "baseline");
    assert_eq!(InstructionSet::requested(Some("avx2")), Ok(Some(InstructionSet::Avx2)));
    assert_eq!(InstructionSet::requested(None), Ok(None));
    assert!(InstructionSet::requested(Some("sse")).is_err());
}

/// With no request (or an unknown one, which the CLI and the Python module refuse before
/// calling it), the kernel runs on the widest set the CPU has: with
/// the whole derivative in lanes, AVX-512 (half the registers per batch) measured faster
/// than AVX2 (README, "Throughput"), so nothing the CPU offers is left unused by default.
#[test]
fn the_default_is_the_widest_set_the_cpu_has() {
    let widest = InstructionSet::ALL.into_iter().rev().find(|set| set.is_available()).unwrap();
    assert_eq!(InstructionSet::chosen(None), widest);
    assert_eq!(InstructionSet::chosen(Some("nonsense")), widest);
    assert!(InstructionSet::chosen(Some("avx2")) <= InstructionSet::Avx2);
}

/// [`true_airspeeds_of`] as a kernel compiled per instruction set (as the step runs it).
struct Conversions<'a> {
    targets: &'a [Option<skyfleet::model::airspeed::SpeedTarget>; skyfleet::maths::lanes::LANES],
    atmospheres: &'a [skyfleet::model::environment::Atmosphere; skyfleet::maths::lanes::LANES],
}

impl skyfleet::maths::lanes::LaneKernel for Conversions<'_> {
    type Output = [f64; skyfleet::maths::lanes::LANES];
    #[inline(always)]
    fn run(self) -> Self::Output {
        skyfleet::pilot::autopilot::true_airspeeds_of(self.targets, self.atmospheres)
    }
}

#[test]
fn autopilot_airspeed_lanes_give_the_scalar_conversion_bits() {
    use skyfleet::maths::lanes::{LANES, run_on};
    use skyfleet::model::airspeed::SpeedTarget;
    use skyfleet::model::environment;
    let specs = [SpeedSpec::Cas(130.0), SpeedSpec::Tas(210.0), SpeedSpec::Eas(140.0), SpeedSpec::Mach(0.72)];
    for set in InstructionSet::ALL.into_iter().filter(|set| set.is_available()) {
        for offset in 0..4 {
            let targets: [Option<SpeedTarget>; LANES] =
                std::array::from_fn(|lane| (lane != 5).then(|| SpeedTarget::new(specs[(lane + offset) % specs.len()])));
            let altitudes_m: [f64; LANES] = std::array::from_fn(|lane| 1500.0 * lane as f64 + 700.0 * offset as f64);
            let atmospheres = altitudes_m.map(|altitude_m| environment::evaluate(altitude_m, &Default::default()).atmosphere);
            let lanes = run_on(set, Conversions { targets: &targets, atmospheres: &atmospheres });
            for lane in 0..LANES {
                match targets[lane] {
                    None => assert!(lanes[lane].is_nan()),
                    Some(target) => {
                        let scalar = target.true_airspeed_mps(&atmospheres[lane]);
                        assert_eq!(lanes[lane].to_bits(), scalar.to_bits(), "{} lane {lane}: {target:?} at {} m", set.name(), altitudes_m[lane]);
                    }
                }
            }
        }
    }
    // And the conversion is the one the chapter's airspeeds invert: CAS 130 m/s at 9 km.
    let atmosphere = environment::evaluate(9000.0, &Default::default()).atmosphere;
    let tas = SpeedTarget::new(SpeedSpec::Cas(130.0)).true_airspeed_mps(&atmosphere);
    let back = skyfleet::model::airspeed::airspeeds(tas, &atmosphere).calibrated_airspeed_mps;
    assert!((back - 130.0).abs() < 1e-9, "CAS round trip {back}");
}

#[test]
fn model_evaluation_lanes_give_the_scalar_bits() {
    use skyfleet::maths::lanes::{LANES, run_on};
    use skyfleet::model::PhysicsLanes;
    let model = transport();
    let fleet = fleet(&model);
    let deflected = fleet.iter().filter(|(_, u, _)| u.aileron_rad != 0.0 && u.flap_rad != 0.0).count();
    assert!(deflected >= 10, "{deflected} aircraft with deflected ailerons and flaps");
    for set in InstructionSet::ALL.into_iter().filter(|set| set.is_available()) {
        for batch in fleet.chunks_exact(LANES) {
            let lanes = run_on(set, PhysicsLanes {
                models: [&model; LANES],
                states: std::array::from_fn(|lane| &batch[lane].0),
                controls: std::array::from_fn(|lane| &batch[lane].1),
                kept: None,
            });
            for (lane, (x, u, _)) in batch.iter().enumerate() {
                // Debug prints every f64 exactly (shortest round trip), NaN and −0 included.
                assert_eq!(format!("{:?}", lanes[lane]), format!("{:?}", model.physics(x, u)), "{} lane {lane}", set.name());
            }
        }
    }
}

#[test]
fn trackers_followed_in_lanes_end_with_the_bits_of_one_by_one_updates() {
    use skyfleet::montecarlo::tracker::{OutcomeTracker, TrackerSettings, TrackingStep, Watch, WatchKind};
    use skyfleet::systems::SteppedRows;
    use skyfleet::systems::{Aircraft, AircraftId, ControlInputs, FlightState, ModelRef, SimClock, Status};
    let model = transport();
    let mut fleet = fleet(&model);
    let watches = || vec![Watch::time_to(WatchKind::Altitude, 9000.0, 0.5, 0.0), Watch::extreme(WatchKind::Max(1))];
    let mut one_by_one: Vec<_> = fleet.iter().map(|(x, u, _)| OutcomeTracker::new(&model, x, u, watches())).collect();
    let mut followed = one_by_one.clone();
    let aircraft: Vec<_> = (0..fleet.len() as u32).map(|id| Aircraft { id: AircraftId(id), model: ModelRef(0) }).collect();
    let mut clock = SimClock { step_index: 0, dt_s: 0.01, integrator: Integrator::Rk4, observe_every: 0, observe_aerodynamics: false };
    for step_index in 0..300 {
        clock.step_index = step_index;
        for (x, u, h) in fleet.iter_mut() {
            step::advance(&model, Integrator::Rk4, 0.01, clock.time_s(), x, u, h);
        }
        let tracking = TrackingStep::at(&clock, &TrackerSettings { evaluate_every: 7 });
        let states: Vec<_> = fleet.iter().map(|(x, _, _)| FlightState(*x)).collect();
        let controls: Vec<_> = fleet.iter().map(|(_, u, _)| ControlInputs(*u)).collect();
        let statuses: Vec<_> = fleet.iter().map(|(_, _, h)| Status { health: *h, ..Status::default() }).collect();
        let rows = SteppedRows { models: &[model], kept: &[], states: &states, controls: &controls, aircraft: &aircraft, statuses: &statuses };
        tracking.follow(&rows, &mut followed);
        for (tracker, (x, u, h)) in one_by_one.iter_mut().zip(&fleet) {
            tracker.update(&model, x, u, h, tracking.step_end_s, tracking.evaluate);
        }
    }
    assert!(followed.iter().any(|t| t.max_load_factor.is_finite() && t.fuel_used_kg > 0.0), "the trackers evaluated the model");
    assert!(followed.iter().filter(|t| t.watches[0].result.is_finite()).count() < fleet.len(), "not every watch fired");
    for (index, (lanes, scalar)) in followed.iter().zip(&one_by_one).enumerate() {
        assert_eq!(format!("{lanes:?}"), format!("{scalar:?}"), "sample {index}");
    }
}

/// A tracker stops testing the watches that can no longer change (first times it found,
/// targets that are NaN) and tests its first two open first times from probes beside its
/// every-step fields; its outcomes are still what the whole trajectory gives: first times
/// and extremes worked out here from every step's state, for more watches than the
/// tracker's set of open ones has bits (the rest are updated every step), in seven orders,
/// so that each kind of first time gets a probe in some tracker.
#[test]
fn trackers_find_every_first_time_and_extreme_of_the_trajectory() {
    use skyfleet::montecarlo::tracker::{OutcomeTracker, Watch, WatchKind};
    use skyfleet::model::fields::STATE_FIELDS;
    let model = transport();
    let mut fleet = fleet(&model);
    let altitude_index = STATE_FIELDS.iter().position(|&name| name == "altitude_m").unwrap();
    let start_m = fleet[0].0.altitude_m;
    // Per 7: found at t = 0 (by some), found later (by the aircraft diving into the ground),
    // never found (NaN target), an airspeed after a start time, a heading (for every other
    // k given a full turn, 2π, above the aircraft's: found only through the wrap to ±π), an
    // extreme of each kind.
    let heading_turns = |k: usize| if k % 2 == 0 { std::f64::consts::TAU } else { 0.0 };
    let watches = |k: usize| -> Vec<Watch> {
        let offset_m = 0.05 * k as f64;
        vec![
            Watch::time_to(WatchKind::Altitude, start_m, 50.0, 0.0),
            Watch::time_to(WatchKind::Altitude, 20.0 + offset_m, 2.0, 0.0),
            Watch::time_to(WatchKind::Altitude, f64::NAN, 0.2, 0.0),
            Watch::time_to(WatchKind::Airspeed, fleet_speed(&model) + offset_m, 0.3, 1.0 + 0.01 * k as f64),
            Watch::time_to(WatchKind::Heading, 0.02 * k as f64 + heading_turns(k), 0.01, 0.5),
            Watch::extreme(WatchKind::Max(altitude_index)),
            Watch::extreme(WatchKind::Min(k % STATE_FIELDS.len())),
        ]
    };
    let list: Vec<Watch> = (0..11).flat_map(watches).collect();
    assert!(list.len() > 32, "{} watches: more than the open set's bits", list.len());
    // Tracker j's list starts at kind j % 7 (the list is whole sevens).
    let rotation = |sample: usize| sample % 7;
    let lists: Vec<Vec<Watch>> = (0..fleet.len()).map(|sample| [&list[rotation(sample)..], &list[..rotation(sample)]].concat()).collect();
    let mut trackers: Vec<_> = fleet.iter().zip(&lists).map(|((x, u, _), list)| OutcomeTracker::new(&model, x, u, list.clone())).collect();
    let mut trajectories: Vec<Vec<(f64, State)>> = fleet.iter().map(|(x, _, _)| vec![(0.0, *x)]).collect();
    for step_index in 0..300 {
        let step_end_s = (step_index + 1) as f64 * 0.01;
        for ((tracker, (x, u, h)), trajectory) in trackers.iter_mut().zip(fleet.iter_mut()).zip(&mut trajectories) {
            let was_flying = h.status == FlightStatus::Flying;
            step::advance(&model, Integrator::Rk4, 0.01, step_index as f64 * 0.01, x, u, h);
            tracker.update(&model, x, u, h, step_end_s, step_index % 7 == 0);
            if was_flying {
                trajectory.push((if h.status == FlightStatus::Flying { step_end_s } else { h.status_time_s.min(step_end_s) }, *x));
            }
        }
    }
    let mut found = [0usize; 7];
    for (sample, (tracker, trajectory)) in trackers.iter().zip(&trajectories).enumerate() {
        for (index, watch) in lists[sample].iter().enumerate() {
            let expected = match watch.kind {
                WatchKind::Max(field) => trajectory.iter().map(|(_, x)| x.to_array()[field]).fold(f64::NAN, f64::max),
                WatchKind::Min(field) => trajectory.iter().map(|(_, x)| x.to_array()[field]).fold(f64::NAN, f64::min),
                kind => {
                    let error = |x: &State| match kind {
                        WatchKind::Altitude => x.altitude_m - watch.value,
                        WatchKind::Airspeed => x.airspeed_mps - watch.value,
                        _ => skyfleet::pilot::autopilot::wrap_pi(x.heading_rad - watch.value),
                    };
                    let first = trajectory.iter().find(|(t, x)| *t >= watch.after_s && error(x).abs() <= watch.tolerance);
                    first.map_or(f64::NAN, |(t, _)| *t)
                }
            };
            let result = tracker.watches[index].result;
            assert_eq!(result.to_bits(), expected.to_bits(), "sample {sample}, watch {index} ({:?}): {result} against {expected}", watch.kind);
            found[(index + rotation(sample)) % 7] += usize::from(result.is_finite());
        }
    }
    // Each kind of watch was exercised: found by some samples, and the later altitude by not all.
    assert!(trackers.len() >= 7, "every order flown");
    let samples = trackers.len() * 11;
    assert!(found[0] > 0 && found[1] > 0 && found[1] < samples && found[3] > 0 && found[4] > 0, "{found:?} of {samples}");
    assert_eq!(found[2], 0, "a NaN target is never reached");
}

/// Airspeed of the fleet's trim (its aircraft disperse about it).
fn fleet_speed(model: &FlightModel) -> f64 {
    closed_form_level_trim(model, 9000.0, SpeedSpec::Mach(0.7)).unwrap().state.airspeed_mps
}

/// A dispersed study's trackers evaluate the model with the constants the Step pass kept for
/// their batch (every sample its own model). They still end with the bits of one-by-one
/// updates, the airspeed-target watch (which reads the air out of the lanes) included.
#[test]
fn trackers_on_the_steps_kept_constants_end_with_one_by_one_bits() {
    use skyfleet::model::airspeed::{SpeedSpec, SpeedTarget};
    use skyfleet::montecarlo::tracker::{OutcomeTracker, TrackerSettings, TrackingStep, Watch, WatchKind};
    use skyfleet::systems::SteppedRows;
    use skyfleet::systems::{Aircraft, AircraftId, ControlInputs, FlightState, ModelRef, SimClock, Status};
    let mut fleet = fleet(&transport());
    let models: Vec<FlightModel> = (0..fleet.len())
        .map(|index| {
            let mut definition = common::transport_definition();
            definition.mass_kg *= 1.0 + 0.02 * (index % 5) as f64;
            common::model_of(&definition)
        })
        .collect();
    let watches = || {
        let target = SpeedTarget::new(SpeedSpec::Mach(0.7));
        vec![Watch::time_to(WatchKind::SpeedTarget(target), 0.0, 0.5, 0.0), Watch::time_to(WatchKind::Altitude, 9000.0, 0.5, 0.0)]
    };
    let mut one_by_one: Vec<_> = fleet.iter().zip(&models).map(|((x, u, _), model)| OutcomeTracker::new(model, x, u, watches())).collect();
    let mut followed = one_by_one.clone();
    let aircraft: Vec<_> = (0..fleet.len() as u32).map(|id| Aircraft { id: AircraftId(id), model: ModelRef(id) }).collect();
    let mut slots: Vec<step::LaneSlot> = (0..fleet.len().div_ceil(16)).map(|_| step::LaneSlot::default()).collect();
    let mut clock = SimClock { step_index: 0, dt_s: 0.01, integrator: Integrator::Rk4, observe_every: 0, observe_aerodynamics: false };
    let set = InstructionSet::detected();
    for step_index in 0..300 {
        clock.step_index = step_index;
        let lanes = fleet.iter_mut().zip(&models).map(|((state, controls, health), model)| Lane { model, state, controls, pilot: None, health });
        step::advance_all_kept(set, Integrator::Rk4, 0.01, clock.time_s(), lanes, &mut slots);
        let tracking = TrackingStep::at(&clock, &TrackerSettings { evaluate_every: 7 });
        let states: Vec<_> = fleet.iter().map(|(x, _, _)| FlightState(*x)).collect();
        let controls: Vec<_> = fleet.iter().map(|(_, u, _)| ControlInputs(*u)).collect();
        let statuses: Vec<_> = fleet.iter().map(|(_, _, h)| Status { health: *h, ..Status::default() }).collect();
        let rows = SteppedRows { models: &models, kept: &slots, states: &states, controls: &controls, aircraft: &aircraft, statuses: &statuses };
        tracking.follow(&rows, &mut followed);
        for ((tracker, (x, u, h)), model) in one_by_one.iter_mut().zip(&fleet).zip(&models) {
            tracker.update(model, x, u, h, tracking.step_end_s, tracking.evaluate);
        }
    }
    assert!(followed.iter().any(|t| t.watches[0].result.is_finite()), "some airspeed target was met");
    assert!(followed.iter().any(|t| t.max_load_factor.is_finite() && t.fuel_used_kg > 0.0), "the trackers evaluated the model");
    for (index, (lanes, scalar)) in followed.iter().zip(&one_by_one).enumerate() {
        assert_eq!(format!("{lanes:?}"), format!("{scalar:?}"), "sample {index}");
    }
}

/// Every field of an observation's block outputs, as bits.
fn output_bits(observation: &skyfleet::systems::Observation) -> Vec<u64> {
    let e = &observation.environment;
    let a = observation.aero.unwrap_or_default();
    let p = &observation.propulsion.0;
    [
        e.geopotential_altitude_m,
        e.temperature_k,
        e.pressure_pa,
        e.density_kgpm3,
        e.speed_of_sound_mps,
        e.gravity_mps2,
        e.mach,
        e.dynamic_pressure_pa,
        e.equivalent_airspeed_mps,
        e.calibrated_airspeed_mps,
        a.lift_n,
        a.drag_n,
        a.pitching_moment_nm,
        a.rolling_moment_nm,
        a.lift_coefficient,
        a.alpha_dot_radps,
        p.thrust_total_n,
        p.fuel_flow_total_kgps,
    ]
    .map(f64::to_bits)
    .to_vec()
}

#[test]
fn observations_in_lanes_on_the_pool_give_every_aircraft_its_bridges_bits() {
    use skyfleet::systems::observe::block_outputs;
    use skyfleet::systems::{Fleet, FleetConfig, PropulsionOut};
    let models = mixed_models();
    // Mixed batches, the special aircraft (NaN airspeed, landed, stratosphere), 45 + 45
    // rows: parts of 20 rows on two workers, so batches start off the lane grid and every
    // part has a remainder.
    let mut aircraft = fleet(&models[0]);
    aircraft.extend(fleet(&models[0]));
    let config = FleetConfig { threads: 2, observe_every: 1, parallel_threshold: 16, chunk_size: 20, ..FleetConfig::default() };
    let kinds: Vec<usize> = (0..aircraft.len()).map(|index| if index < 24 { 0 } else { [0, 1, 0, 2, 3, 1][index % 6] }).collect();
    let engine_with = |config: FleetConfig| {
        let mut engine = Fleet::new(config).unwrap();
        let refs: Vec<_> = models.iter().map(|model| engine.add_model(model.clone())).collect();
        engine.spawn(aircraft.iter().zip(&kinds).map(|((x, u, _), kind)| (refs[*kind], *x, *u)));
        engine
    };
    let mut engine = engine_with(config);
    // A recorder's fleet: the same outputs but the aerodynamics, which it does not observe.
    let mut without_aero = engine_with(FleetConfig { observe_aerodynamics: false, ..config });
    for _ in 0..3 {
        engine.step();
        without_aero.step();
        let observations = engine.observations();
        let partial = without_aero.observations();
        assert!(observations.iter().all(|observation| observation.aero.is_some()));
        assert!(partial.iter().all(|observation| observation.aero.is_none()), "AeroOut observed though turned off");
        let with_aero_left_out: Vec<_> = observations.iter().map(|o| skyfleet::systems::Observation { aero: None, ..*o }).collect();
        assert_eq!(partial.iter().map(output_bits).collect::<Vec<_>>(), with_aero_left_out.iter().map(output_bits).collect::<Vec<_>>());
        assert_eq!(observations.len(), aircraft.len());
        for (observation, kind) in observations.iter().zip(&kinds) {
            let bridges = block_outputs(&models[*kind], &observation.state, &observation.controls);
            let expected = skyfleet::systems::Observation {
                environment: bridges.environment,
                aero: Some(bridges.aero),
                propulsion: PropulsionOut(bridges.propulsion.0),
                ..*observation
            };
            assert_eq!(output_bits(observation), output_bits(&expected), "aircraft {:?}", observation.aircraft);
        }
        let mach = observations[0].environment.mach;
        assert!(mach > 0.6 && mach < 0.8, "observed Mach {mach}");
    }
}

#[test]
fn a_watch_list_in_lanes_gets_every_aircraft_its_bridges_bits() {
    use skyfleet::systems::observe::{block_outputs, listed_block_outputs};
    let models = mixed_models();
    // 45 aircraft with the special ones (NaN airspeed, landed, stratosphere), models mixed
    // within batches, in an order that is not the fleet's: two whole batches and a remainder.
    let aircraft = fleet(&models[0]);
    let order: Vec<usize> = (0..aircraft.len()).map(|i| (i * 17) % aircraft.len()).collect();
    let rows: Vec<_> = order.iter().map(|&i| (&models[[0, 1, 0, 2, 3, 1][i % 6]], &aircraft[i].0, &aircraft[i].1)).collect();
    let mut outputs = vec![None; 3];
    for count in [rows.len(), 16, 5, 0] {
        listed_block_outputs(&rows[..count], &mut outputs);
        assert_eq!(outputs.len(), count);
        for (index, ((model, x, u), lanes)) in rows.iter().zip(&outputs).enumerate() {
            let expected = block_outputs(model, x, u);
            assert_eq!(format!("{:?}", lanes.expect("every listed aircraft")), format!("{expected:?}"), "aircraft {index} of {count}");
        }
    }
    assert!(outputs.is_empty());
}
