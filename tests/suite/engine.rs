//! The fleet engine (bevy_ecs schedule, fused RK4, events) against known solutions, the
//! SPEC_NOTES §8 invariants I1, I4, I5, I7, I11, determinism and fault isolation.



use bevy_ecs::prelude::*;
use skyfleet::integrator::{Integrator, step_with};
use skyfleet::model::airspeed::SpeedSpec;
use skyfleet::model::environment::G0_MPS2;
use skyfleet::model::{Controls, FlightModel, State};
use skyfleet::plain_loop::dispersed_cruise;
use skyfleet::step::FlightStatus;
use skyfleet::systems::{EventKind, Fleet, FleetConfig, FleetError, FleetPlugin, FlightSet, FlightState};
use skyfleet::trim::newton::{NewtonSettings, NewtonStop, solve};
use skyfleet::trim::{TrimRequest, closed_form_level_trim, trim};
use crate::common;
use common::{transport, transport_definition};

/// The §6 trim: h = 5000 m geometric, M 0.6.
fn cruise_trim(model: &FlightModel) -> (State, Controls) {
    let point = closed_form_level_trim(model, 5000.0, SpeedSpec::Mach(0.6)).expect("§6 trim exists");
    (point.state, point.controls)
}

fn single_fleet(model: FlightModel, state: State, controls: Controls, dt_s: f64) -> Fleet {
    let mut fleet = Fleet::new(FleetConfig { dt_s, ..FleetConfig::default() }).expect("fleet builds");
    let model_ref = fleet.add_model(model);
    fleet.spawn([(model_ref, state, controls)]);
    fleet
}

fn only_state(fleet: &mut Fleet) -> State {
    fleet.states()[0].1
}

#[test]
fn rk4_rk2_euler_converge_at_their_order_on_a_known_solution() {
    // ẋ_i = −(i+1) x_i: exact x_i(t) = e^{−(i+1)t}.
    let rate = |x: &State| {
        let a = x.to_array();
        State::from_array(std::array::from_fn(|i| -((i + 1) as f64) * a[i]))
    };
    let initial = State::from_array([1.0; 11]);
    let error_at = |method: Integrator, dt: f64| {
        let steps = (1.0 / dt).round() as usize;
        let mut x = initial;
        for _ in 0..steps {
            x = step_with(method, &x, dt, rate);
        }
        let a = x.to_array();
        (0..11).map(|i| (a[i] - (-((i + 1) as f64)).exp()).abs()).fold(0.0, f64::max)
    };
    for (method, order) in [(Integrator::Euler, 1.0), (Integrator::Rk2, 2.0), (Integrator::Rk4, 4.0)] {
        let observed = (error_at(method, 0.01) / error_at(method, 0.005)).log2();
        assert!((observed - order).abs() < 0.15, "{method:?}: observed order {observed}, expected {order}");
    }
}

#[test]
fn rk4_on_the_flight_model_converges_at_fourth_order() {
    let model = transport();
    let (mut state, controls) = cruise_trim(&model);
    state.alpha_rad += 0.02;
    state.bank_rad = 0.3;
    let fly = |dt: f64| {
        let steps = (4.0 / dt).round() as usize;
        let mut x = state;
        for _ in 0..steps {
            x = Integrator::Rk4.step(&model, &x, &controls, dt);
        }
        x
    };
    let reference = fly(0.0025);
    let error = |dt: f64| (fly(dt).alpha_rad - reference.alpha_rad).abs();
    let observed = (error(0.04) / error(0.02)).log2();
    assert!((observed - 4.0).abs() < 0.3, "observed order {observed}");
}

#[test]
fn i1_the_section_6_trim_holds_for_120_seconds_in_the_fleet() {
    let model = transport();
    let (state, controls) = cruise_trim(&model);
    let mut fleet = single_fleet(model, state, controls, 0.01);
    fleet.run(12_000);
    let end = only_state(&mut fleet);
    // SPEC_NOTES I1 reached 1e-9..1e-10 with DOP853 at rtol 1e-11; fixed-step RK4 from the
    // closed-form trim (|ẋ| ~ 1e-15) drifts only by round-off over 12 000 steps.
    assert!((end.airspeed_mps - state.airspeed_mps).abs() < 1e-8, "ΔV = {}", end.airspeed_mps - state.airspeed_mps);
    assert!((end.altitude_m - state.altitude_m).abs() < 1e-7, "Δh = {}", end.altitude_m - state.altitude_m);
    assert!((end.alpha_rad - state.alpha_rad).abs() < 1e-10, "Δα = {}", end.alpha_rad - state.alpha_rad);
    assert!(end.flight_path_rad.abs() < 1e-10, "γ2 = {}", end.flight_path_rad);
    let distance = end.north_m - state.north_m;
    assert!((distance - state.airspeed_mps * 120.0).abs() < 1e-5, "distance {distance}");
    assert!((fleet.time_s() - 120.0).abs() < 1e-9);
}

#[test]
fn i4_coordinated_30_degree_turn_has_heading_rate_g_tan_phi_over_v() {
    let model = transport();
    let bank = 30f64.to_radians();
    let request = TrimRequest::level(5000.0, SpeedSpec::Mach(0.6)).with_bank(bank);
    let point = trim(&model, &request).expect("30° turn trims");
    let mut fleet = single_fleet(model, point.state, point.controls, 0.01);
    fleet.run(6000);
    let end = only_state(&mut fleet);
    let v = point.state.airspeed_mps;
    let expected_rate = G0_MPS2 * bank.tan() / v;
    let observed_rate = (end.heading_rad - point.state.heading_rad) / 60.0;
    assert!((observed_rate / expected_rate - 1.0).abs() < 1e-8, "{observed_rate} vs {expected_rate}");
    assert!((end.altitude_m - point.state.altitude_m).abs() < 1e-6, "Δh {}", end.altitude_m - point.state.altitude_m);
    assert!((end.airspeed_mps - v).abs() < 1e-8);
    // I18: after a whole number of seconds on a circle of radius V²/(g tanφ) about its centre.
    let radius = v * v / (G0_MPS2 * bank.tan());
    let centre_east = point.state.east_m + radius * point.state.heading_rad.cos();
    let centre_north = point.state.north_m - radius * point.state.heading_rad.sin();
    let distance = ((end.east_m - centre_east).powi(2) + (end.north_m - centre_north).powi(2)).sqrt();
    assert!((distance / radius - 1.0).abs() < 1e-7, "track radius {distance} vs {radius}");
}

/// The transport with engines of negligible thrust (N ≈ 1e-9 of the real ones): a glider.
fn glider() -> FlightModel {
    let mut definition = transport_definition();
    definition.engine.max_gross_thrust_n = 1e-6;
    definition.engine.max_mass_flow_kgps = 1e-9;
    FlightModel::new(&definition).expect("glider is valid")
}

#[test]
fn i5_zero_thrust_glide_descends_at_the_spec_glide_angle_and_sink_rate() {
    let model = glider();
    let (level, controls) = cruise_trim(&transport());
    // Unknowns α, δ_T, γ2; residuals V̇, γ̇2, q̇ at the §6 speed and height with N ≈ 0.
    let glide = |z: &[f64; 3]| State { alpha_rad: z[0], flight_path_rad: z[2], ..level };
    let glide_controls = |z: &[f64; 3]| Controls { tail_rad: z[1], fuel_demand: 0.135, ..controls };
    let residual = |z: &[f64; 3]| {
        let d = model.derivative(&glide(z), &glide_controls(z));
        [d.airspeed_mps, d.flight_path_rad * 100.0, d.pitch_rate_radps * 100.0]
    };
    let settings = NewtonSettings {
        difference_steps: [1e-7; 3],
        max_steps: [0.05; 3],
        lower_bounds: [-0.3, -0.3, -0.5],
        upper_bounds: [0.3, 0.3, 0.5],
        residual_tolerance: 1e-12,
        max_iterations: 50,
    };
    let result = solve(residual, [level.alpha_rad, controls.tail_rad, -0.05], &settings);
    assert_eq!(result.stop, NewtonStop::Converged, "{result:?}");
    let z = result.unknowns;
    // SPEC_NOTES I5: γ2 = −4.64776689°, sink 15.5842575 m/s.
    assert!((z[2].to_degrees() + 4.64776689).abs() < 1e-6, "γ2 = {}°", z[2].to_degrees());
    let start = glide(&z);
    let sink_now = -model.derivative(&start, &glide_controls(&z)).altitude_m;
    assert!((sink_now - 15.5842575).abs() < 1e-6, "ḣ = −{sink_now}");
    let mut fleet = single_fleet(model, start, glide_controls(&z), 0.01);
    fleet.run(100);
    let end = only_state(&mut fleet);
    let sink_mps = (start.altitude_m - end.altitude_m) / 1.0;
    // Over 1 s the glider sinks 16 m into air 0.2 % denser and begins a slow phugoid: the
    // mean sink rate moves by about 2e-3 m/s.
    assert!((sink_mps - 15.5842575).abs() < 5e-3, "sink {sink_mps}");
    assert!((end.airspeed_mps - start.airspeed_mps).abs() < 1e-3, "V̇ ≈ 0 in the glide");
}

#[test]
fn i7_engine_step_response_matches_the_spec_table() {
    let model = transport();
    let (mut state, _) = cruise_trim(&model);
    state.engine_speed = 0.325;
    let controls = Controls { fuel_demand: 1.0, ..Controls::default() };
    let mut fleet = single_fleet(model, state, controls, 0.01);
    let mut omega_at = Vec::new();
    for (until_s, expected) in [(1.0, 0.46), (2.0, 0.595), (4.5, 0.9325), (5.0, 0.975168138), (6.0, 0.996639373), (8.0, 0.999938448)] {
        while fleet.time_s() < until_s - 1e-9 {
            fleet.step();
        }
        omega_at.push((until_s, only_state(&mut fleet).engine_speed, expected));
    }
    for (t, omega, expected) in omega_at {
        // Rate-limited ramp: exact. Past the limiter's release (4.5 s, a kink inside no step
        // because 4.5 is a step boundary), RK4 on the exponential is accurate to ~1e-10.
        assert!((omega - expected).abs() < 1e-8, "ω({t}) = {omega}, expected {expected}");
    }
}

#[test]
fn i11_roll_mode_time_constant_and_aileron_steady_rate() {
    let model = transport();
    let (state, controls) = cruise_trim(&model);
    // Aileron step of 10°: SPEC_NOTES I11 simulated p(0.3 s) = −0.68647 rad/s.
    let aileron = Controls { aileron_rad: 10f64.to_radians(), ..controls };
    let mut fleet = single_fleet(model, state, aileron, 0.001);
    fleet.run(300);
    let p = only_state(&mut fleet).roll_rate_radps;
    assert!((p + 0.68647).abs() < 2e-4, "p(0.3 s) = {p}");
    // Free decay from p0: p(τ_roll) = p0/e with τ_roll = 0.294746 s (formula, V/M coupling aside).
    let start = State { roll_rate_radps: 0.05, ..state };
    let mut decay = single_fleet(model, start, controls, 0.001);
    decay.run(295);
    let ratio = only_state(&mut decay).roll_rate_radps / 0.05;
    assert!((ratio - (-1f64).exp()).abs() < 2e-3, "p(τ)/p0 = {ratio}");
}

fn dispersed(count: usize) -> (FlightModel, Vec<(State, Controls)>) {
    let model = transport();
    let (state, controls) = cruise_trim(&model);
    let mut fleet = dispersed_cruise(&state, &controls, count);
    for (index, (_, controls)) in fleet.iter_mut().enumerate() {
        controls.aileron_rad = 0.01 * ((index % 7) as f64 - 3.0);
    }
    (model, fleet)
}

fn fly_dispersed(threads: usize, count: usize, steps: u64) -> Vec<[u64; 11]> {
    fly_dispersed_with(FleetConfig { threads, parallel_threshold: 64, chunk_size: 37, ..FleetConfig::default() }, count, steps)
}

/// The dispersed fleet of `count` flown `steps` steps by a fleet of `config`; its states' bits.
fn fly_dispersed_with(config: FleetConfig, count: usize, steps: u64) -> Vec<[u64; 11]> {
    fly_dispersed_by(config, count, |fleet| fleet.run(steps))
}

/// The dispersed fleet of `count` flown by `fly` in a fleet of `config`; its states' bits.
fn fly_dispersed_by(config: FleetConfig, count: usize, fly: impl FnOnce(&mut Fleet)) -> Vec<[u64; 11]> {
    let (model, aircraft) = dispersed(count);
    let mut fleet = Fleet::new(config).expect("fleet");
    let model_ref = fleet.add_model(model);
    fleet.spawn(aircraft.into_iter().map(|(s, c)| (model_ref, s, c)));
    fly(&mut fleet);
    fleet.states().into_iter().map(|(_, s, _)| s.to_array().map(f64::to_bits)).collect()
}

#[test]
fn determinism_one_and_two_threads_give_bit_identical_states() {
    let one = fly_dispersed(1, 1500, 150);
    let two = fly_dispersed(2, 1500, 150);
    let again = fly_dispersed(2, 1500, 150);
    assert_eq!(one.len(), 1500);
    assert!(one == two, "1 vs 2 threads differ");
    assert!(two == again, "two runs with 2 threads differ");
    // `run` flies all its ticks on the pool; `step` hands the pool one tick at a time;
    // `run_while` stops where it is told to and resumes with the same bits.
    let config = FleetConfig { threads: 2, parallel_threshold: 64, chunk_size: 37, ..FleetConfig::default() };
    let stepwise = fly_dispersed_by(config, 1500, |fleet| (0..150).for_each(|_| fleet.step()));
    assert!(stepwise == two, "one tick at a time differs from run");
    let resumed = fly_dispersed_by(config, 1500, |fleet| {
        assert_eq!(fleet.run_while(150, |done| done < 40), 40);
        assert_eq!(fleet.time_s(), 40.0 * 0.01);
        assert_eq!(fleet.run_while(110, |_| true), 110);
    });
    assert!(resumed == two, "stopping at 40 ticks and resuming differs");
    let (_, aircraft) = dispersed(1500);
    assert!(one[0] != aircraft[0].0.to_array().map(f64::to_bits), "the fleet moved");
}

/// A task size below one batch of the kernel (`FleetConfig::chunk_size` is the library
/// user's to choose) must still split the fleet, not recurse forever: halving a part of
/// one batch at a whole batch gave the same part back, and the worker's stack overflowed
/// (the process aborted). Every chunk size gives the one-thread bits, observed or not.
#[test]
fn task_sizes_below_one_batch_step_the_fleet_with_one_threads_bits() {
    let fly = |threads: usize, chunk_size: usize, observe_every: u64| {
        let config = FleetConfig { threads, parallel_threshold: 16, chunk_size, observe_every, ..FleetConfig::default() };
        fly_dispersed_with(config, 203, 12)
    };
    let reference = fly(1, 512, 0);
    for chunk_size in [1, 3, 7, 12, 17] {
        for observe_every in [0, 1] {
            assert!(fly(2, chunk_size, observe_every) == reference, "chunk size {chunk_size}, observed every {observe_every}");
        }
    }
}

#[test]
fn ground_contact_and_nan_injection_affect_only_their_aircraft() {
    let (model, mut aircraft) = dispersed(200);
    aircraft.truncate(200);
    // Aircraft 3: 20 m above ground, descending steeply → ground contact.
    aircraft[3].0.altitude_m = 20.0;
    aircraft[3].0.flight_path_rad = -0.2;
    let run = |inject: bool| {
        let config = FleetConfig { threads: 2, parallel_threshold: 16, chunk_size: 16, ..FleetConfig::default() };
        let mut fleet = Fleet::new(config).expect("fleet");
        let model_ref = fleet.add_model(model);
        fleet.spawn(aircraft.iter().map(|(s, c)| (model_ref, *s, *c)));
        fleet.run(50);
        if inject {
            let mut query = fleet.world_mut().query::<(&skyfleet::systems::Aircraft, &mut FlightState)>();
            for (id, mut state) in query.iter_mut(fleet.world_mut()) {
                if id.id.0 == 7 {
                    state.0.alpha_rad = f64::NAN;
                }
            }
        }
        fleet.run(150);
        fleet
    };
    let mut clean = run(false);
    let mut faulty = run(true);
    let clean_states = clean.states();
    let faulty_states = faulty.states();
    for (index, (clean_row, faulty_row)) in clean_states.iter().zip(&faulty_states).enumerate() {
        if index == 7 {
            assert_eq!(faulty_row.2.status, FlightStatus::Diverged);
            assert_eq!(clean_row.2.status, FlightStatus::Flying);
            assert!(faulty_row.1.airspeed_mps.is_finite(), "last finite state is kept");
            continue;
        }
        assert_eq!(clean_row.1.to_array().map(f64::to_bits), faulty_row.1.to_array().map(f64::to_bits), "aircraft {index}");
        let expected = if index == 3 { FlightStatus::Landed } else { FlightStatus::Flying };
        assert_eq!(faulty_row.2.status, expected, "aircraft {index}");
    }
    let landed = &faulty_states[3];
    assert_eq!(landed.1.altitude_m, 0.0);
    // Descending ~ V sin 0.2 ≈ 38 m/s from 20 m: contact within the first second.
    assert!(landed.2.status_time_s > 0.3 && landed.2.status_time_s < 1.0, "contact at {}", landed.2.status_time_s);
    let counts = faulty.event_counts(5);
    assert_eq!(counts.count(EventKind::GroundContact), 1);
    assert_eq!(counts.count(EventKind::Diverged), 1);
    let diverged = faulty.events().iter().find(|e| e.kind == EventKind::Diverged).expect("logged");
    assert_eq!(diverged.aircraft.0, 7);
    assert!((diverged.time_s - 0.51).abs() < 1e-9, "diverged at {}", diverged.time_s);
    assert_eq!(clean.event_counts(5).count(EventKind::Diverged), 0);
}

#[test]
fn validity_warnings_are_recorded_once_and_flight_continues() {
    let model = transport();
    let (state, controls) = cruise_trim(&model);
    let high_alpha = State { alpha_rad: 0.35, ..state };
    let fast = State { airspeed_mps: 0.87 * 320.5, ..state };
    let slow_engine = State { engine_speed: 0.2, ..state };
    let mut fleet = Fleet::new(FleetConfig::default()).expect("fleet");
    let model_ref = fleet.add_model(model);
    fleet.spawn([(model_ref, high_alpha, controls), (model_ref, fast, controls), (model_ref, slow_engine, controls)]);
    fleet.run(20);
    let kinds: Vec<(u32, EventKind)> = fleet.events().iter().map(|e| (e.aircraft.0, e.kind)).collect();
    assert_eq!(kinds, vec![(0, EventKind::AlphaBeyondValidity), (1, EventKind::HighMach), (2, EventKind::EngineBelowRange)]);
    assert!(fleet.states().iter().all(|(_, _, health)| health.status == FlightStatus::Flying));
}

/// #16 item 4: above the 20 km ceiling (SPEC_NOTES §2.2 on eq 1.10) is no longer a warning
/// the aircraft flies on with: it stops there, frozen at its last state.
#[test]
fn above_the_ceiling_stops_the_aircraft() {
    let model = transport();
    let (state, controls) = cruise_trim(&model);
    let high = State { altitude_m: 20_080.0, ..state };
    let mut fleet = single_fleet(model, high, controls, 0.01);
    fleet.run(20);
    let (_, end, health) = fleet.states()[0];
    assert_eq!(health.status, FlightStatus::AboveCeiling);
    assert_eq!(end, high);
    assert_eq!(fleet.events().iter().map(|e| e.kind).collect::<Vec<_>>(), vec![EventKind::AboveCeiling]);
}

#[test]
fn mach_one_is_a_hard_limit_that_freezes_the_aircraft() {
    let model = transport();
    let (state, controls) = cruise_trim(&model);
    // Above Mach 1 at 5 km (a = 320.545 m/s); wave drag slows it by ~0.3 m/s per step, so
    // the first step still ends beyond the limit.
    let supersonic = State { airspeed_mps: 1.01 * 320.545407, ..state };
    let mut fleet = single_fleet(model, supersonic, controls, 0.01);
    fleet.run(20);
    let (_, end, health) = fleet.states()[0];
    assert_eq!(health.status, FlightStatus::LimitExceeded);
    assert!(end.airspeed_mps.is_finite());
    assert_eq!(fleet.event_counts(1).count(EventKind::LimitExceeded), 1);
}

#[derive(Component)]
struct Probe(f64);

fn writer_one(mut query: Query<&mut Probe>) {
    for mut probe in &mut query {
        probe.0 += 1.0;
    }
}

fn writer_two(mut query: Query<&mut Probe>) {
    for mut probe in &mut query {
        probe.0 *= 2.0;
    }
}

/// Adds two systems that write the same component: ordered through the chained sets, or
/// both in one set with no order between them.
struct ProbePlugin {
    ordered: bool,
}

impl FleetPlugin for ProbePlugin {
    const NAME: &'static str = "probe";

    fn build(self, _: &mut World, schedule: &mut Schedule) {
        if self.ordered {
            schedule.add_systems(writer_one.in_set(FlightSet::Pilots));
            schedule.add_systems(writer_two.in_set(FlightSet::Output));
        } else {
            schedule.add_systems((writer_one, writer_two).in_set(FlightSet::Pilots));
        }
    }
}

#[test]
fn an_undeclared_order_between_conflicting_systems_is_an_error() {
    let mut good = Fleet::new(FleetConfig::default()).expect("fleet");
    good.add_plugin(ProbePlugin { ordered: true }).expect("ordered through the chained sets");
    let mut bad = Fleet::new(FleetConfig::default()).expect("fleet");
    let Err(error) = bad.add_plugin(ProbePlugin { ordered: false }) else { panic!("ambiguity must be an error") };
    let FleetError::Plugin { plugin, message } = &error else { panic!("not a plugin error: {error}") };
    assert_eq!(*plugin, "probe");
    assert!(message.contains("writer_one") && message.contains("writer_two"), "{message}");
    assert!(error.to_string().starts_with("the fleet schedule with the probe: "), "{error}");
}

/// #16 item 3: a diverging aircraft freezes at a state that every recorded type (the fleet
/// snapshot's float32 columns among them) holds as a finite number.
#[test]
fn a_state_beyond_float32_stops_the_aircraft_at_the_last_recordable_state() {
    let model = transport();
    let (mut state, controls) = cruise_trim(&model);
    // Euler: γ1 grows by dt·p past float32's largest value, with every other value sane.
    state.bank_rad = f64::from(f32::MAX);
    state.roll_rate_radps = 1e37;
    let before = state;
    let mut health = skyfleet::step::Health::default();
    let change = skyfleet::step::advance(&model, Integrator::Euler, 1.0, 0.0, &mut state, &controls, &mut health);
    assert!(change.status_changed, "{health:?} {state:?}");
    assert_eq!(health.status, FlightStatus::Diverged);
    assert_eq!(state, before, "frozen at the last state every recorded type holds");
    assert!(state.to_array().iter().all(|v| (*v as f32).is_finite()));
}
