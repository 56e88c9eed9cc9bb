//! The SPEC_NOTES §6 steady level-flight trim of the transport aircraft, through the full
//! `FlightModel` loaded from scenes/aircraft/transport.toml, plus the roll example of §8-I11.
//!
//! Residual tolerances. The trim inputs are printed to 9 s.f., so each carries a rounding
//! error of up to half a unit in its last digit: ΔV ≤ 5e-7 m/s, Δα ≤ 5e-11 rad,
//! Δδ_T ≤ 5e-12 rad, Δω ≤ 5e-10, Δf ≤ 5e-10. The §7 Jacobian (A_lon and the δ_T column of B)
//! turns these into bounds on the residuals of an exact trim:
//! - V̇: |−0.0122|·5e-7 + |−6.78|·5e-11 + |3.88|·5e-10 + |−1.11|·5e-12 ≈ 8.4e-9 m/s²
//! - γ̇2 and α̇: 6.3e-4·5e-7 + 1.16·5e-11 + 0.19·5e-12 ≈ 3.7e-10 rad/s
//! - q̇: 3.1e-4·5e-7 + 1.34·5e-11 + 9.9·5e-12 ≈ 2.7e-10 rad/s²
//! - ω̇ = (ω_d(f) − ω)/τ: (5e-10/2.4 + 5e-10)/0.5 ≈ 1.4e-9 /s
//!
//! The asserted limits are about twice these bounds (a genuine model error, e.g. a 1e-6
//! relative error in drag, would give V̇ ≈ 8e-7 m/s², a hundred times the limit). For the
//! 30° turn the angles are printed in degrees to 8 and 7 s.f. (Δ ≤ 5e-8° = 8.7e-10 rad), so
//! those limits are scaled up accordingly. Tabulated outputs are compared at the printed
//! precision widened by the input rounding (≤ 2e-9 relative), i.e. 1e-8 relative.

use std::f64::consts::PI;
use std::path::PathBuf;

use skyfleet::model::aero::{self, AeroInputs, ControlTerms, lift_slope};
use skyfleet::model::aircraft::DragLift;
use skyfleet::model::environment::{self as env, GravityModel};
use skyfleet::model::propulsion;
use skyfleet::model::{AircraftDefinition, Controls, Evaluation, FlightModel, State};

fn aircraft_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes/aircraft").join(name)
}

fn transport_definition() -> AircraftDefinition {
    AircraftDefinition::from_file(&aircraft_path("transport.toml")).expect("transport.toml loads")
}

fn transport() -> FlightModel {
    FlightModel::new(&transport_definition()).expect("transport.toml is valid")
}

#[track_caller]
fn rel(actual: f64, expected: f64, tol: f64, what: &str) {
    let scale = expected.abs().max(f64::MIN_POSITIVE);
    assert!(
        (actual - expected).abs() <= tol * scale,
        "{what}: model {actual:.15e}, expected {expected:.12e}, rel diff {:.3e} > {tol:.1e}",
        (actual - expected).abs() / scale
    );
}

#[track_caller]
fn small(value: f64, limit: f64, what: &str) {
    assert!(value.abs() <= limit, "{what} = {value:.3e}, limit {limit:.1e}");
}

/// The trimmed state: level, wings level, no rates.
fn level_state(altitude_m: f64, airspeed_mps: f64, alpha_rad: f64, omega: f64) -> State {
    State { airspeed_mps, altitude_m, alpha_rad, engine_speed: omega, ..State::default() }
}

fn controls(fuel_demand: f64, tail_rad: f64) -> Controls {
    Controls { fuel_demand, tail_rad, ..Controls::default() }
}

/// The residual checks of the level trim (limits derived in the module comment).
#[track_caller]
fn assert_level_trim_residuals(e: &Evaluation, scale: f64) {
    let d = &e.derivative;
    small(d.airspeed_mps, 2e-8 * scale, "V dot (m/s^2)");
    small(d.flight_path_rad, 1e-9 * scale, "gamma2 dot (rad/s)");
    small(d.pitch_rate_radps, 1e-9 * scale, "q dot (rad/s^2)");
    small(d.alpha_rad, 1e-9 * scale, "alpha dot (rad/s)");
    small(d.engine_speed, 3e-9, "omega dot (1/s)");
    // Wings level, no roll input: these are exactly zero.
    assert_eq!(d.bank_rad, 0.0, "gamma1 dot");
    assert_eq!(d.heading_rad, 0.0, "gamma3 dot");
    assert_eq!(d.roll_rate_radps, 0.0, "p dot");
    assert_eq!(d.altitude_m, 0.0, "h dot");
    assert_eq!(d.east_m, 0.0, "e dot");
    rel(d.north_m, e.outputs.mach * e.outputs.environment.atmosphere.speed_of_sound_mps, 1e-14, "n dot = V (heading North)");
    rel(e.outputs.alpha_dot_radps, d.alpha_rad, 1e-6, "loop alpha dot vs derivative");
}

/// Wing and tail slopes from the aerodynamics phase 1 at an evaluation's flight condition.
fn slopes(model: &FlightModel, x: &State, u: &Controls, e: &Evaluation) -> (f64, f64) {
    let inputs = AeroInputs::at(x, e.outputs.dynamic_pressure_pa, e.outputs.mach, ControlTerms::new(&model.aero, u));
    let lift = aero::lift_before_lag(&model.aero, &inputs);
    (lift.wing_slope_per_rad, lift.tail_slope_per_rad)
}

const V_TRIM: f64 = 192.327244;
const ALPHA_TRIM: f64 = 0.0448622163;
const TAIL_TRIM: f64 = -0.00704650395;
const OMEGA_TRIM: f64 = 0.859842595;
const F_TRIM: f64 = 0.663622227;

#[test]
fn definition_matches_spec_aircraft() {
    let model = transport();
    let a = &model.aero;
    rel(a.wing_span_m, 27.5680975, 5e-9, "b_W");
    rel(a.wing_chord_m, 3.44601219, 5e-9, "c_W");
    rel(a.tail_aspect_ratio, 4.0, 1e-15, "A_T");
    rel(a.tail_behind_cg_m, 13.5, 1e-15, "l_T");
    assert_eq!(model.engine.count, 3.0);
    // Tail volume coefficient V̄_T = l_T S_T/(S_W c_W) = 0.990.
    rel(a.tail_behind_cg_m * a.tail_area_m2 / (a.wing_area_m2 * a.wing_chord_m), 0.990, 5e-4, "tail volume");
}

#[test]
fn level_trim_default_gravity() {
    let model = transport();
    let x = level_state(5000.0, V_TRIM, ALPHA_TRIM, OMEGA_TRIM);
    let u = controls(F_TRIM, TAIL_TRIM);
    // f = f(ω) on the upper branch of 1.26.
    // |Δf| ≤ 2.4·5e-10 (ω rounding through the 2.4ω − 1.4 branch) + 5e-10 (f rounding).
    small(propulsion::fuel_flow_ratio(OMEGA_TRIM) - F_TRIM, 1.7e-9, "f(omega) - f");
    let e = model.evaluate(&x, &u);
    assert_level_trim_residuals(&e, 1.0);

    let o = &e.outputs;
    let atm = &o.environment.atmosphere;
    rel(atm.geopotential_altitude_m, 4996.07027, 1e-9, "H");
    rel(atm.density_kgpm3, 0.736428613, 1e-9, "rho");
    rel(o.mach, 0.6, 5e-9, "M_N");
    rel(o.dynamic_pressure_pa, 13620.1621, 1e-8, "Q");
    let weight = model.weight_n(5000.0);
    rel(weight, 392266.0, 1e-12, "W");
    rel(e.interface.lift_n, weight, 1e-8, "L = W");
    let (a_w, a_t) = slopes(&model, &x, &u, &e);
    rel(a_w, 6.08186212, 1e-8, "a_W");
    rel(a_t, 4.50457325, 1e-8, "a_T");
    rel(model.aero.downwash_gradient, 0.249112899, 1e-8, "eps_alpha");
    rel(o.aero.wing_lift_coefficient, 0.272845814, 1e-8, "C_LW");
    rel(o.aero.tail_lift_coefficient, 0.120001631, 1e-8, "C_LT");
    rel(o.aero.lift_coefficient, 0.303162016, 1e-8, "C_L");
    rel(o.aero.critical_mach, 0.631883798, 1e-8, "Mcrit");
    assert!(o.aero.critical_mach > o.mach, "C_Dw = 0 at trim");
    rel(o.aero.drag_coefficient, 0.0245953604, 1e-8, "C_D");
    rel(o.aero.drag_n, 31824.3155, 1e-8, "D");
    rel(o.propulsion.thrust_total_n, 31824.3155, 1e-8, "N total = D");
    rel(o.aero.lift_n / o.aero.drag_n, 12.3259839, 1e-8, "L/D");
    // Per engine: N, r = N/(δ Xmax), k = Qmax a0 M/Xmax.
    let per_engine = o.propulsion.thrust_total_n / 3.0;
    rel(per_engine, 10608.1052, 1e-8, "N per engine");
    rel(per_engine / (atm.delta_rel * model.engine.max_gross_thrust_n), 0.361584666, 1e-8, "r");
    rel(propulsion::ram_drag_constant(&model.engine) * o.mach, 0.352668315, 1e-8, "k M");
    // The closed-form trim ω (SPEC §4) from this r and M reproduces the printed ω.
    let r = per_engine / (atm.delta_rel * model.engine.max_gross_thrust_n);
    let w = propulsion::speed_for_thrust_ratio(r, o.mach, &model.engine).expect("real root");
    rel(w, OMEGA_TRIM, 1e-8, "omega from 1.31");
    let phys = propulsion::simple_physical(OMEGA_TRIM, atm.delta_rel, atm.theta_rel, &model.engine);
    // Ω printed with 7 s.f. (7289.483 rpm), SFC with 7 s.f. (101.8424 (kg/h)/kN).
    rel(phys.shaft_speed_rpm, 7289.483, 1e-7, "Omega rpm");
    let fuel_per_engine = o.propulsion.fuel_flow_total_kgps / 3.0;
    rel(fuel_per_engine, 0.300098509, 1e-8, "F per engine");
    rel(phys.fuel_flow_kgps, fuel_per_engine, 1e-12, "F physical");
    rel(fuel_per_engine * 3600.0 / (per_engine / 1000.0), 101.8424, 1e-6, "SFC (kg/h)/kN");
}

#[test]
fn level_trim_inverse_square_gravity() {
    let mut definition = transport_definition();
    definition.options.environment.gravity = GravityModel::InverseSquare;
    let model = FlightModel::new(&definition).unwrap();
    let x = level_state(5000.0, V_TRIM, 0.0447917255, 0.859722418);
    let u = controls(0.663333804, -0.00703543197);
    small(propulsion::fuel_flow_ratio(x.engine_speed) - u.fuel_demand, 1.7e-9, "f(omega) - f");
    let e = model.evaluate(&x, &u);
    assert_level_trim_residuals(&e, 1.0);
    let o = &e.outputs;
    rel(o.environment.gravity_mps2, 9.79124108, 1e-9, "g(h)");
    rel(model.weight_n(5000.0), 391649.643, 1e-8, "W");
    rel(e.interface.lift_n, 391649.643, 1e-8, "L = W");
    rel(o.aero.wing_lift_coefficient, 0.272417099, 1e-8, "C_LW");
    rel(o.aero.tail_lift_coefficient, 0.119813076, 1e-8, "C_LT");
    rel(o.aero.lift_coefficient, 0.302685665, 1e-8, "C_L");
    rel(o.aero.critical_mach, 0.631931433, 1e-8, "Mcrit");
    rel(o.aero.drag_coefficient, 0.0245809306, 1e-8, "C_D");
    rel(o.aero.drag_n, 31805.6446, 1e-8, "D");
    rel(o.aero.lift_n / o.aero.drag_n, 12.3138408, 1e-8, "L/D");
    let per_engine = o.propulsion.thrust_total_n / 3.0;
    rel(per_engine, 10601.8815, 1e-8, "N per engine");
    let atm = &o.environment.atmosphere;
    rel(per_engine / (atm.delta_rel * model.engine.max_gross_thrust_n), 0.361372529, 1e-8, "r");
    let phys = propulsion::simple_physical(x.engine_speed, atm.delta_rel, atm.theta_rel, &model.engine);
    rel(phys.shaft_speed_rpm, 7288.465, 1e-7, "Omega rpm");
    let fuel_per_engine = o.propulsion.fuel_flow_total_kgps / 3.0;
    rel(fuel_per_engine, 0.29996808, 1e-8, "F per engine");
    rel(fuel_per_engine * 3600.0 / (per_engine / 1000.0), 101.8579, 1e-6, "SFC");
    // a_W, a_T and ε_α are the same as with g0 (same Mach).
    let (a_w, a_t) = slopes(&model, &x, &u, &e);
    rel(a_w, 6.08186212, 1e-8, "a_W");
    rel(a_t, 4.50457325, 1e-8, "a_T");
}

#[test]
fn level_trim_at_geopotential_5000() {
    let model = transport();
    let h = env::geometric_from_geopotential_m(5000.0);
    rel(h, 5003.93591, 1e-9, "h");
    let omega = 0.859882803;
    let x = level_state(h, 192.317637, 0.0448857803, omega);
    // f is not printed for this variant: use f(ω) (then ω̇ checks only the 1.36 inverse).
    let u = controls(propulsion::fuel_flow_ratio(omega), -0.00705020514);
    let e = model.evaluate(&x, &u);
    assert_level_trim_residuals(&e, 1.0);
    rel(e.outputs.mach, 0.6, 5e-9, "M_N");
    // The angles are also printed in degrees.
    rel(x.alpha_rad.to_degrees(), 2.57176577, 1e-8, "alpha deg");
    rel(u.tail_rad.to_degrees(), -0.403946999, 1e-8, "delta_T deg");
}

#[test]
fn level_trim_wing_only_drag_polar() {
    let mut definition = transport_definition();
    definition.options.drag_lift = DragLift::Wing;
    let model = FlightModel::new(&definition).unwrap();
    // α and δ_T are unchanged; ω = 0.852512581 balances the lower drag.
    let omega = 0.852512581;
    let x = level_state(5000.0, V_TRIM, ALPHA_TRIM, omega);
    let u = controls(propulsion::fuel_flow_ratio(omega), TAIL_TRIM);
    let e = model.evaluate(&x, &u);
    assert_level_trim_residuals(&e, 1.0);
    rel(e.outputs.aero.drag_n, 30694.5741, 1e-8, "D (wing-only polar)");
    rel(e.outputs.propulsion.thrust_total_n, 30694.5741, 1e-8, "N = D");
    // Same lift split as the default polar.
    rel(e.outputs.aero.wing_lift_coefficient, 0.272845814, 1e-8, "C_LW");
}

#[test]
fn trim_angles_in_degrees_and_static_margin() {
    rel(ALPHA_TRIM.to_degrees(), 2.57041565, 1e-8, "alpha deg");
    rel(TAIL_TRIM.to_degrees(), -0.403734937, 1e-8, "delta_T deg");
    rel(0.0447917255f64.to_degrees(), 2.56637683, 1e-8, "alpha deg (inv sq)");
    rel((-0.00703543197f64).to_degrees(), -0.403100559, 1e-8, "delta_T deg (inv sq)");
    let model = transport();
    let np = model.aero.neutral_point_m(0.6);
    rel(np, 1.84788508, 5e-9, "l_W,np");
    // Static margin printed to 6 s.f.
    let margin = (np - model.aero.wing_ahead_of_cg_m) / model.aero.wing_chord_m;
    rel(margin, 0.100953, 5e-6, "static margin");
    // Independent computation of the neutral point from the lift-slope functions.
    let a_w = lift_slope::wing_lift_slope_per_rad(8.0, 0.6, lift_slope::section_slope_ratio(0.1));
    let a_t_eff = lift_slope::wing_lift_slope_per_rad(4.0, 0.6, lift_slope::section_slope_ratio(0.1)) * (1.0 - 0.249112899);
    let np_formula = 24.0 * 15.0 * a_t_eff / (95.0 * a_w + 24.0 * a_t_eff);
    rel(np, np_formula, 1e-8, "l_W,np formula");
}

#[test]
fn tail_lift_fraction_is_lw_over_l() {
    let model = transport();
    let e = model.evaluate(&level_state(5000.0, V_TRIM, ALPHA_TRIM, OMEGA_TRIM), &controls(F_TRIM, TAIL_TRIM));
    let tail_lift = e.outputs.dynamic_pressure_pa * model.aero.tail_area_m2 * e.outputs.aero.tail_lift_coefficient;
    let fraction = tail_lift / e.outputs.aero.lift_n;
    let l = model.aero.wing_ahead_of_cg_m + model.aero.tail_behind_cg_m;
    // l_W/l = 0.1; C_LT carries ~2e-9 relative input rounding.
    rel(fraction, model.aero.wing_ahead_of_cg_m / l, 1e-8, "L_T/L");
    rel(fraction, 0.100000, 1e-8, "L_T/L printed");
}

#[test]
fn coordinated_level_turn_30_degrees() {
    let model = transport();
    let g = env::G0_MPS2;
    let bank = PI / 6.0;
    let q = g * bank.sin() * bank.tan() / V_TRIM;
    rel(q, 0.0147193707, 5e-9, "q = g sin(phi) tan(phi)/V");
    let omega = 0.872423333;
    let x = State {
        bank_rad: bank,
        pitch_rate_radps: q,
        alpha_rad: 2.9680603f64.to_radians(),
        ..level_state(5000.0, V_TRIM, 0.0, omega)
    };
    let u = controls(propulsion::fuel_flow_ratio(omega), (-0.4661929f64).to_radians());
    let e = model.evaluate(&x, &u);
    let d = &e.derivative;
    // Angles printed in degrees to 8 (α) and 7 (δ_T) s.f.: Δ ≤ 8.7e-10 rad each, i.e. about
    // 17× (α) and 170× (δ_T) the level-trim input rounding: limits from the same Jacobian:
    // V̇ ≤ 6.8·8.7e-10 + 1.1·8.7e-10 + 3.9·5e-10 ≈ 9e-9, γ̇2, α̇ ≤ 1.4·8.7e-10 ≈ 1.2e-9,
    // q̇ ≤ (1.34 + 9.9)·8.7e-10 ≈ 1e-8.
    small(d.airspeed_mps, 3e-8, "V dot");
    small(d.flight_path_rad, 3e-9, "gamma2 dot");
    small(d.alpha_rad, 3e-9, "alpha dot");
    small(d.pitch_rate_radps, 3e-8, "q dot");
    small(d.engine_speed, 3e-9, "omega dot");
    // Load factor 1/cos φ.
    rel(e.interface.lift_n, model.weight_n(5000.0) / bank.cos(), 5e-8, "L = W/cos(phi)");
    // γ̇3 = g tan φ/V; L carries ≤ a_W·8.7e-10/C_LW ≈ 2e-8 relative from the rounded α.
    let heading_rate = g * bank.tan() / V_TRIM;
    rel(heading_rate, 0.0294387415, 5e-9, "g tan(phi)/V");
    rel(d.heading_rad, heading_rate, 5e-8, "gamma3 dot");
    // The γ̇ of 1.6 equals q.
    let gamma_dot = d.flight_path_rad * bank.cos() + d.heading_rad * x.flight_path_rad.cos() * bank.sin();
    rel(gamma_dot, q, 5e-8, "gamma dot (1.6) = q");
    // Bank angle held (p = 0), altitude held.
    assert_eq!(d.bank_rad, 0.0);
    assert_eq!(d.altitude_m, 0.0);
}

#[test]
fn roll_mode_example() {
    let model = transport();
    let x = level_state(5000.0, V_TRIM, ALPHA_TRIM, OMEGA_TRIM);
    let u = controls(F_TRIM, TAIL_TRIM);
    let e = model.evaluate(&x, &u);
    let a = &model.aero;
    let (a_w, _) = slopes(&model, &x, &u, &e);
    let qbar = e.outputs.dynamic_pressure_pa;
    let j1 = model.motion.roll_inertia_kgm2;
    // τ_roll = 4 V J1/(Q S_W b_W² a_W I2(1)) = 0.294746 s (printed to 6 s.f.).
    let tau_formula = 4.0 * V_TRIM * j1 / (qbar * a.wing_area_m2 * a.wing_span_m.powi(2) * a_w * a.second_moment);
    rel(tau_formula, 0.294746, 2e-6, "tau_roll formula");
    // The model's roll damping: ṗ = K/J1 is linear in p, so τ = −1/(∂ṗ/∂p).
    let roll = |p: f64, aileron: f64| {
        let xs = State { roll_rate_radps: p, ..x };
        let us = Controls { aileron_rad: aileron, ..u };
        model.evaluate(&xs, &us).derivative.roll_rate_radps
    };
    let slope = (roll(0.01, 0.0) - roll(-0.01, 0.0)) / 0.02;
    assert!(slope < 0.0, "roll damping must be negative");
    rel(-1.0 / slope, tau_formula, 1e-10, "tau from the model's rolling moment");
    // Aileron step δ_A = 10°: p_ss where K = 0, K linear in p.
    let aileron = 10f64.to_radians();
    let p_ss = -roll(0.0, aileron) / ((roll(0.01, aileron) - roll(-0.01, aileron)) / 0.02);
    // Printed to 8 s.f.
    rel(p_ss, -1.0750469, 5e-8, "p_ss");
    assert_eq!(roll(0.0, aileron).signum(), -1.0, "delta_A > 0 rolls left");
    // p_ss = (2V/b) p′_ss with p′_ss = −0.0770483608 (§5.9).
    rel(p_ss, 2.0 * V_TRIM / a.wing_span_m * -0.0770483608, 5e-9, "p_ss = (2V/b) p'_ss");
    // Simulated p(0.3 s) = −0.68647 (the formula p_ss(1 − e^{−t/τ}) gives −0.68655; the
    // difference is V/M coupling). RK4 at 1 ms is converged far below the printed 5 s.f.
    let formula = p_ss * (1.0 - (-0.3 / tau_formula).exp());
    rel(formula, -0.68655, 1e-5, "p(0.3) formula");
    let us = Controls { aileron_rad: aileron, ..u };
    let mut state = x;
    for _ in 0..300 {
        state = skyfleet::integrator::Integrator::Rk4.step(&model, &state, &us, 1e-3);
    }
    rel(state.roll_rate_radps, -0.68647, 1e-5, "simulated p(0.3)");
}
