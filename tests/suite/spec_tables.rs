//! SPEC_NOTES §5 reference tables asserted against the model functions.
//!
//! Tolerances. The §5 tables are "printed to 9 s.f." (trailing zeros dropped), so a printed
//! value is the reference model's double rounded to nine significant figures: the true value
//! lies within half a unit of the ninth significant digit. [`sig9`] asserts exactly that
//! (plus 1e-13 relative for floating-point differences between two implementations), which
//! is between 5e-10 and 5e-9 relative, i.e. never looser than SPEC's "rel 1e-9 for closed
//! forms" would allow given the printed digits. Values printed with fewer digits (Ω rpm,
//! K_m, the 1.34 A1/A2) use [`sig`] with the printed number of digits; values that are exact
//! by construction (T = T0 + L01 H, δ = θ = σ = 1 at sea level, ...) use [`rel`] at 1e-12.
//! The engine step response goes through an ODE and uses 1e-6 absolute, as SPEC recommends.

use std::f64::consts::PI;

use skyfleet::model::aero::{controls, downwash, drag, lift_distribution as ld, lift_slope};
use skyfleet::model::airspeed::{self, SpeedSpec};
use skyfleet::model::environment::{self as env, GravityModel, TropopausePressure};
use skyfleet::model::propulsion::{self, EngineConstants, EngineDefinition, ThrustModel};
use skyfleet::model::thrust_lapse::{self, LapseVariant};
use crate::common;
use common::{sig, sig9};

/// Relative tolerance.
#[track_caller]
fn rel(actual: f64, expected: f64, tol: f64, what: &str) {
    let scale = expected.abs().max(f64::MIN_POSITIVE);
    assert!(
        (actual - expected).abs() <= tol * scale,
        "{what}: model {actual:.15e}, expected {expected:.15e}, rel diff {:.3e} > {tol:.1e}",
        (actual - expected).abs() / scale
    );
}

/// The chapter's book engine (eq 1.31 example), one engine.
fn book_engine() -> EngineDefinition {
    EngineDefinition {
        count: 1,
        max_gross_thrust_n: 55_000.0,
        max_mass_flow_kgps: 95.0,
        max_fuel_flow_kgps: 0.9,
        max_speed_rpm: 9000.0,
        time_constant_s: 0.5,
        rate_limit_per_s: 0.135,
        thrust_model: ThrustModel::Simple,
    }
}

// ---------------------------------------------------------------------------------------
// §5.1 ISA
// ---------------------------------------------------------------------------------------

#[test]
fn isa_constants() {
    sig9(env::TROPO_EXPONENT, 5.25587981, "exponent -g0/(R L01)");
    sig9(env::STRATO_SCALE_PER_M, 1.57688524e-4, "g0/(R T1)");
    // A0_MPS is a literal because sqrt is not const; it must be √(γ R T0) bit for bit.
    let a0 = (env::GAMMA_AIR * env::R_AIR * env::T0_K).sqrt();
    assert_eq!(env::A0_MPS.to_bits(), a0.to_bits(), "A0_MPS {} != sqrt(γ R T0) {}", env::A0_MPS, a0);
    sig9(env::A0_MPS, 340.293988, "a0");
    sig(env::RHO0_KGPM3, 1.225000018, 10, "rho0 = P0/(R T0)");
    // 11 km is exactly where the lapse line meets T1.
    rel((env::T1_K - env::T0_K) / env::LAPSE_K_PER_M, env::TROPOPAUSE_M, 1e-15, "(T1 - T0)/L01");
    assert_eq!(env::temperature_k(env::TROPOPAUSE_M), env::T1_K, "T(11000) = 216.65 exactly");
    sig9(env::derived_tropopause_pressure_pa(), 22632.0401, "P1 derived");
}

/// (H, h, T, P, ρ, a, δ, θ, σ, g(h)) of the §5.1 table (P1 = 22 632 printed).
const ISA_ROWS: [[f64; 10]; 6] = [
    [0.0, 0.0, 288.15, 101325.0, 1.22500002, 340.293988, 1.0, 1.0, 1.0, 9.80665],
    [5000.0, 5003.93591, 255.65, 54019.8882, 0.736115547, 320.529394, 0.533134845, 0.887211522, 0.600910642, 9.79122896],
    [10000.0, 10015.7561, 223.15, 26436.2426, 0.412706153, 299.463165, 0.260905429, 0.774423044, 0.336902977, 9.77582006],
    [11000.0, 11019.0678, 216.65, 22632.0401, 0.363917648, 295.069494, 0.223360869, 0.751865348, 0.297075627, 9.77273973],
    [15000.0, 15035.4791, 216.65, 12044.5315, 0.193673109, 295.069494, 0.118870283, 0.751865348, 0.158100495, 9.76042329],
    [20000.0, 20063.1237, 216.65, 5474.86772, 0.0880345288, 295.069494, 0.0540327434, 0.751865348, 0.0718649204, 9.74503865],
];

#[test]
fn isa_table_printed_p1() {
    for row in ISA_ROWS {
        let [big_h, h, t, p, rho, a, delta, theta, sigma, g] = row;
        let label = |q: &str| format!("H = {big_h}: {q}");
        let atm = env::atmosphere_at_geopotential(big_h, TropopausePressure::Printed);
        let geometric = env::geometric_from_geopotential_m(big_h);
        sig9(geometric, h, &label("h geometric"));
        // T = max(T0 + L01 H, T1) is exact arithmetic on the printed constants.
        rel(atm.temperature_k, t, 1e-12, &label("T"));
        sig9(atm.pressure_pa, p, &label("P"));
        sig9(atm.density_kgpm3, rho, &label("rho"));
        sig9(atm.speed_of_sound_mps, a, &label("a"));
        sig9(atm.delta_rel, delta, &label("delta"));
        sig9(atm.theta_rel, theta, &label("theta"));
        sig9(atm.sigma_rel, sigma, &label("sigma"));
        sig9(env::gravity_mps2(geometric, GravityModel::InverseSquare), g, &label("g(h) inverse square"));
        assert_eq!(env::gravity_mps2(geometric, GravityModel::Constant), env::G0_MPS2);
        assert_eq!(atm.geopotential_altitude_m, big_h);
    }
    // Sea level is (T0, P0, ρ0, a0) exactly.
    let sl = env::atmosphere_at_geopotential(0.0, TropopausePressure::Printed);
    assert_eq!(sl.pressure_pa, env::P0_PA);
    assert_eq!((sl.delta_rel, sl.theta_rel, sl.sigma_rel), (1.0, 1.0, 1.0));
    assert_eq!(sl.speed_of_sound_mps, env::A0_MPS);
}

#[test]
fn isa_stratosphere_branch_at_11000_plus() {
    // Just above 11 km the stratosphere formula with the printed P1 = 22 632 applies:
    // P = 22632, ρ = 0.363917003 (a −0.0401 Pa step). 1e-9 m above 11 km changes P by 1.6e-13 rel.
    let atm = env::atmosphere_at_geopotential(11_000.0 + 1e-9, TropopausePressure::Printed);
    rel(atm.pressure_pa, 22632.0, 1e-12, "P(11000+)");
    sig9(atm.density_kgpm3, 0.363917003, "rho(11000+)");
    let below = env::atmosphere_at_geopotential(11_000.0, TropopausePressure::Printed);
    sig(below.pressure_pa - atm.pressure_pa, 0.0401, 3, "tropopause pressure step");
}

#[test]
fn isa_table_derived_p1() {
    // (H, P, ρ, δ, σ) with P1 := P0 (T1/T0)^5.25587981 (continuous option).
    let rows = [
        [15000.0, 12044.5528, 0.193673452, 0.118870494, 0.158100775],
        [20000.0, 5474.87742, 0.0880346848, 0.0540328391, 0.0718650477],
    ];
    for [big_h, p, rho, delta, sigma] in rows {
        let atm = env::atmosphere_at_geopotential(big_h, TropopausePressure::Derived);
        sig9(atm.pressure_pa, p, &format!("derived P1, H = {big_h}: P"));
        sig9(atm.density_kgpm3, rho, &format!("derived P1, H = {big_h}: rho"));
        sig9(atm.delta_rel, delta, &format!("derived P1, H = {big_h}: delta"));
        sig9(atm.sigma_rel, sigma, &format!("derived P1, H = {big_h}: sigma"));
    }
}

#[test]
fn isa_geometric_5000() {
    let options = env::EnvironmentOptions { gravity: GravityModel::InverseSquare, tropopause_pressure: TropopausePressure::Printed };
    let out = env::evaluate(5000.0, &options);
    let atm = out.atmosphere;
    sig9(atm.geopotential_altitude_m, 4996.07027, "H(h = 5000)");
    sig9(atm.temperature_k, 255.675543, "T");
    sig9(atm.pressure_pa, 54048.2622, "P");
    sig9(atm.density_kgpm3, 0.736428613, "rho");
    sig9(atm.speed_of_sound_mps, 320.545407, "a");
    sig9(atm.delta_rel, 0.533414875, "delta");
    sig9(atm.theta_rel, 0.887300167, "theta");
    sig9(atm.sigma_rel, 0.601166206, "sigma");
    sig9(out.gravity_mps2, 9.79124108, "g(h)");
    let constant = env::evaluate(5000.0, &env::EnvironmentOptions::default());
    assert_eq!(constant.gravity_mps2, env::G0_MPS2);
    // Mach number: 0.6 × a gives the §6 trim speed.
    sig9(0.6 * atm.speed_of_sound_mps, 192.327244, "0.6 a");
    rel(env::mach_number(192.327244, atm.speed_of_sound_mps), 0.6, 5e-9, "M_N");
}

// ---------------------------------------------------------------------------------------
// §5.2 simple engine
// ---------------------------------------------------------------------------------------

#[test]
fn engine_characteristics() {
    // (ω, x, q, f, ω_demand)
    let rows = [[0.325, 0.06596875, 0.2575, 0.135, 0.325], [0.6, 0.232, 0.56, 0.3, 0.6], [1.0, 1.0, 1.0, 1.0, 1.0]];
    for [w, x, q, f, wd] in rows {
        rel(propulsion::gross_thrust_ratio(w), x, 1e-12, &format!("x({w})"));
        rel(propulsion::mass_flow_ratio(w), q, 1e-12, &format!("q({w})"));
        rel(propulsion::fuel_flow_ratio(w), f, 1e-12, &format!("f({w})"));
        rel(propulsion::speed_demand(f), wd, 1e-12, &format!("omega_demand({f})"));
    }
    // Vertex of 1.25: a minimum of x at ω* = 0.307692308 with x* = 0.0653846154.
    let w_star = 1.20 / (2.0 * 1.95);
    sig9(w_star, 0.307692308, "omega*");
    sig9(propulsion::gross_thrust_ratio(w_star), 0.0653846154, "x*");
    assert!(propulsion::gross_thrust_ratio(w_star - 1e-3) > propulsion::gross_thrust_ratio(w_star));
    assert!(propulsion::gross_thrust_ratio(w_star + 1e-3) > propulsion::gross_thrust_ratio(w_star));
    // Branch switch of 1.26 at ω = 0.744444444, f = 0.386666667: below it the lower branch
    // 0.6ω − 0.06 applies, above it 2.4ω − 1.4.
    let w_switch = 1.34 / 1.8;
    sig9(w_switch, 0.744444444, "branch switch omega");
    sig9(propulsion::fuel_flow_ratio(w_switch), 0.386666667, "branch switch f");
    rel(propulsion::fuel_flow_ratio(0.7), 0.6 * 0.7 - 0.06, 1e-12, "lower branch");
    rel(propulsion::fuel_flow_ratio(0.8), 2.4 * 0.8 - 1.4, 1e-12, "upper branch");
    rel(propulsion::speed_demand(propulsion::fuel_flow_ratio(w_switch)), w_switch, 1e-15, "omega_demand at switch");
    // k = Qmax a0/Xmax, 1.1k, 0.1k.
    let engine = EngineConstants::new(&book_engine());
    let k = propulsion::ram_drag_constant(&engine);
    sig9(k, 0.587780525, "k");
    sig9(1.1 * k, 0.646558577, "1.1 k");
    sig9(0.1 * k, 0.0587780525, "0.1 k");
    // Sea-level-static SFC = F/N at ω = 1, M = 0, δ = θ = 1, in (kg/h)/kN.
    let fuel = propulsion::simple_physical(1.0, 1.0, 1.0, &engine).fuel_flow_kgps;
    let thrust = propulsion::simple_nett_thrust_n(1.0, 0.0, 1.0, &engine);
    sig9(fuel / thrust * 3600.0 * 1000.0, 58.9090909, "SLS SFC");
    // §2.3: with the printed 0.64658 the thrust would be 35602.6 N; the model gives 35603.2427.
    sig9(propulsion::simple_nett_thrust_n(1.0, 0.6, 1.0, &engine), 35603.2427, "N(1, 0.6, SL)");
}

#[test]
fn engine_thrust_and_physical_table() {
    // (H, M, ω, N, N/(δ Xmax), X, Q, F, Ω rpm)
    let rows: [[f64; 9]; 18] = [
        [0.0, 0.0, 0.325, 3628.28125, 0.06596875, 3628.28125, 24.4625, 0.1215, 2925.0],
        [0.0, 0.0, 0.6, 12760.0, 0.232, 12760.0, 53.2, 0.27, 5400.0],
        [0.0, 0.0, 1.0, 55000.0, 1.0, 55000.0, 95.0, 0.9, 9000.0],
        [0.0, 0.3, 0.325, 1130.94875, 0.0205627045, 3628.28125, 24.4625, 0.1215, 2925.0],
        [0.0, 0.3, 0.6, 7328.90795, 0.133252872, 12760.0, 53.2, 0.27, 5400.0],
        [0.0, 0.3, 1.0, 45301.6213, 0.823665843, 55000.0, 95.0, 0.9, 9000.0],
        [0.0, 0.6, 0.325, -1366.38376, -0.0248433411, 3628.28125, 24.4625, 0.1215, 2925.0],
        [0.0, 0.6, 0.6, 1897.8159, 0.0345057437, 12760.0, 53.2, 0.27, 5400.0],
        [0.0, 0.6, 1.0, 35603.2427, 0.647331685, 55000.0, 95.0, 0.9, 9000.0],
        [10000.0, 0.0, 0.325, 946.638276, 0.06596875, 946.638276, 7.25261829, 0.0278964235, 2574.0383],
        [10000.0, 0.0, 0.6, 3329.15327, 0.232, 3329.15327, 15.7726844, 0.0619920522, 4752.0707],
        [10000.0, 0.0, 1.0, 14349.7986, 1.0, 14349.7986, 28.1655079, 0.206640174, 7920.11784],
        [10000.0, 0.3, 0.325, 295.070668, 0.0205627045, 946.638276, 7.25261829, 0.0278964235, 2574.0383],
        [10000.0, 0.3, 0.6, 1912.15187, 0.133252872, 3329.15327, 15.7726844, 0.0619920522, 4752.0707],
        [10000.0, 0.3, 1.0, 11819.439, 0.823665843, 14349.7986, 28.1655079, 0.206640174, 7920.11784],
        [10000.0, 0.6, 0.325, -356.496941, -0.0248433411, 946.638276, 7.25261829, 0.0278964235, 2574.0383],
        [10000.0, 0.6, 0.6, 495.150472, 0.0345057437, 3329.15327, 15.7726844, 0.0619920522, 4752.0707],
        [10000.0, 0.6, 1.0, 9289.07931, 0.647331685, 14349.7986, 28.1655079, 0.206640174, 7920.11784],
    ];
    let engine = EngineConstants::new(&book_engine());
    for [big_h, mach, w, n, ratio, x, q, f, rpm] in rows {
        let label = |s: &str| format!("H {big_h} M {mach} omega {w}: {s}");
        let atm = env::atmosphere_at_geopotential(big_h, TropopausePressure::Printed);
        let nett = propulsion::simple_nett_thrust_n(w, mach, atm.delta_rel, &engine);
        sig9(nett, n, &label("N"));
        sig9(nett / (atm.delta_rel * engine.max_gross_thrust_n), ratio, &label("N/(delta Xmax)"));
        let phys = propulsion::simple_physical(w, atm.delta_rel, atm.theta_rel, &engine);
        sig9(phys.gross_thrust_n, x, &label("X"));
        sig9(phys.mass_flow_kgps, q, &label("Q"));
        sig9(phys.fuel_flow_kgps, f, &label("F"));
        sig9(phys.shaft_speed_rpm, rpm, &label("Omega rpm"));
        // Eq 1.27: N = X − Q V with V = M a (per engine).
        let ram = phys.mass_flow_kgps * mach * atm.speed_of_sound_mps;
        rel(nett, phys.gross_thrust_n - ram, 1e-12, &label("N = X - QV"));
        // The propulsion block with three engines is three times one.
        let three = EngineConstants::new(&EngineDefinition { count: 3, ..book_engine() });
        let block = propulsion::evaluate(
            &propulsion::PropulsionInputs {
                speed: w,
                mach,
                delta_rel: atm.delta_rel,
                theta_rel: atm.theta_rel,
                sigma_rel: atm.sigma_rel,
            },
            &three,
        );
        rel(block.thrust_total_n, 3.0 * n, 5e-9, &label("3-engine N total"));
        rel(block.fuel_flow_total_kgps, 3.0 * f, 5e-9, &label("3-engine F total"));
    }
}

/// Integrates eq 1.37 with RK4 at dt = 1e-4 from ω0 under a fixed fuel demand, sampling at
/// the given times.
fn engine_step(f_demand: f64, omega0: f64, times: &[f64]) -> Vec<f64> {
    let engine = EngineConstants::new(&book_engine());
    let demand = propulsion::speed_demand(f_demand);
    let rate = |w: f64| propulsion::engine_speed_rate(demand, w, &engine);
    let dt = 1e-4;
    let mut w = omega0;
    let mut step = 0_u64;
    let mut out = Vec::new();
    for &t in times {
        let target = (t / dt).round() as u64;
        while step < target {
            let k1 = rate(w);
            let k2 = rate(w + 0.5 * dt * k1);
            let k3 = rate(w + 0.5 * dt * k2);
            let k4 = rate(w + dt * k3);
            w += dt / 6.0 * (k1 + 2.0 * (k2 + k3) + k4);
            step += 1;
        }
        out.push(w);
    }
    out
}

#[test]
fn engine_step_response() {
    // Step f: 0.135 → 1.0 from ω = 0.325 (through an ODE: 1e-6 absolute, SPEC §5 advice).
    let times = [1.0, 2.0, 4.5, 5.0, 6.0, 8.0];
    let expected = [0.46, 0.595, 0.9325, 0.975168138, 0.996639373, 0.999938448];
    let got = engine_step(1.0, 0.325, &times);
    for ((t, e), g) in times.iter().zip(expected).zip(&got) {
        assert!((g - e).abs() < 1e-6, "acceleration omega({t}) = {g}, SPEC {e}");
        // Analytic: ramp at A = 0.135 to t = 4.5, then 1 − 0.0675 e^{−(t − 4.5)/0.5}.
        let analytic = if *t <= 4.5 { 0.325 + 0.135 * t } else { 1.0 - 0.0675 * (-(t - 4.5) / 0.5).exp() };
        assert!((g - analytic).abs() < 1e-6, "acceleration omega({t}) = {g}, analytic {analytic}");
    }
    // 0.99 is reached at 5.455 s (4.5 + 0.5 ln 6.75).
    let around = engine_step(1.0, 0.325, &[5.454, 5.456]);
    assert!(around[0] < 0.99 && around[1] > 0.99, "0.99 crossing not at 5.455 s: {around:?}");
    // Deceleration, f: 1 → 0.135 from ω = 1: ω(1) = 0.865, ω(5) = 0.349831862.
    let down = engine_step(0.135, 1.0, &[1.0, 5.0]);
    assert!((down[0] - 0.865).abs() < 1e-6, "deceleration omega(1) = {}", down[0]);
    assert!((down[1] - 0.349831862).abs() < 1e-6, "deceleration omega(5) = {}", down[1]);
}

// ---------------------------------------------------------------------------------------
// §5.3 Bartel–Young, §5.4 Howe
// ---------------------------------------------------------------------------------------

#[test]
fn bartel_young_coefficients() {
    // (variant, λ, G, k1, k2)
    let rows = [
        (LapseVariant::Printed, 0.64, 0.688, 0.603649072, 0.3516),
        (LapseVariant::Printed, 5.0, 0.774164079, 1.13838982, 1.18),
        (LapseVariant::BartelYoung, 0.64, 0.672484, 0.610573257, 0.382),
        (LapseVariant::BartelYoung, 5.0, 0.9367, 1.03492113, 0.654852916),
    ];
    for (variant, bpr, g, k1, k2) in rows {
        let c = thrust_lapse::lapse_coefficients(bpr, variant);
        sig9(c.gas_generator, g, &format!("{variant:?} {bpr}: G"));
        sig9(c.k1, k1, &format!("{variant:?} {bpr}: k1"));
        sig9(c.k2, k2, &format!("{variant:?} {bpr}: k2"));
        // SPEC: the text's Spey values (0.559, 0.678) are reproduced by neither form.
        assert!((c.k1 - 0.559).abs() > 0.01 || (c.k2 - 0.678).abs() > 0.01);
    }
    assert_eq!(LapseVariant::default(), LapseVariant::BartelYoung);
}

#[test]
fn bartel_young_altitude_polynomials() {
    let [a0, a1, a2] = thrust_lapse::altitude_polynomials(1.0);
    // A1, A2 are printed to 4 decimals, and are exactly 1.0067, 1.0006 (sums of the coefficients).
    rel(a0, 1.0, 1e-12, "A0(1)");
    rel(a1, 1.0067, 1e-12, "A1(1)");
    rel(a2, 1.0006, 1e-12, "A2(1)");
    let delta = env::atmosphere_at_geopotential(10_000.0, TropopausePressure::Printed).delta_rel;
    sig9(delta, 0.260905429, "delta(10 km)");
    let [a0, a1, a2] = thrust_lapse::altitude_polynomials(delta);
    sig9(a0, 0.379229872, "A0(10 km)");
    sig9(a1, 0.383255509, "A1(10 km)");
    sig9(a2, 0.311926381, "A2(10 km)");
}

#[test]
fn bartel_young_thrust_ratio_table() {
    use LapseVariant::{BartelYoung as By, Printed as Pr};
    let rows = [
        (Pr, 0.64, 0.0, 0.3, 0.84935493),
        (Pr, 0.64, 0.0, 0.8, 0.739004198),
        (Pr, 0.64, 10000.0, 0.3, 0.319694921),
        (Pr, 0.64, 10000.0, 0.8, 0.264339328),
        (Pr, 5.0, 0.0, 0.3, 0.76245861),
        (Pr, 5.0, 0.0, 0.8, 0.838839492),
        (Pr, 5.0, 10000.0, 0.3, 0.281468202),
        (Pr, 5.0, 10000.0, 0.8, 0.265761338),
        (By, 0.64, 0.0, 0.3, 0.850001399),
        (By, 0.64, 0.0, 0.8, 0.752895409),
        (By, 0.64, 10000.0, 0.3, 0.319752232),
        (By, 0.64, 10000.0, 0.8, 0.268285182),
        (By, 5.0, 0.0, 0.3, 0.746415595),
        (By, 5.0, 0.0, 0.8, 0.585873251),
        (By, 5.0, 10000.0, 0.3, 0.278622036),
        (By, 5.0, 10000.0, 0.8, 0.19264867),
    ];
    for (variant, bpr, big_h, mach, expected) in rows {
        let delta = env::atmosphere_at_geopotential(big_h, TropopausePressure::Printed).delta_rel;
        let got = thrust_lapse::thrust_ratio(bpr, mach, delta, variant);
        sig9(got, expected, &format!("{variant:?} bpr {bpr} H {big_h} M {mach}: N/N_TO"));
    }
    // 1.32 (no altitude, printed k): λ 0.64, M 0.3 gives 0.850549278, unlike 1.34 at δ = 1.
    sig9(thrust_lapse::sea_level_thrust_ratio(0.64, 0.3, Pr), 0.850549278, "1.32 printed");
}

#[test]
fn howe_tsfc_table() {
    // (λ, c2, H, M, σ, c mg/(N s), c (kg/h)/kN)
    let rows = [
        [0.64, 24.0, 0.0, 0.3, 1.0, 23.1424132, 83.3126874],
        [0.64, 24.0, 0.0, 0.8, 1.0, 26.2022943, 94.3282596],
        [0.64, 24.0, 10000.0, 0.3, 0.336902977, 21.2133389, 76.3680201],
        [0.64, 24.0, 10000.0, 0.8, 0.336902977, 24.0181586, 86.4653711],
        [5.0, 20.0, 0.0, 0.3, 1.0, 13.9389442, 50.1801992],
        [5.0, 20.0, 0.0, 0.8, 1.0, 18.0703175, 65.0531432],
        [5.0, 20.0, 10000.0, 0.3, 0.336902977, 12.7770404, 45.9973454],
        [5.0, 20.0, 10000.0, 0.8, 0.336902977, 16.5640363, 59.6305305],
    ];
    for [bpr, c2, big_h, mach, sigma, c, c_kgh] in rows {
        let label = |s: &str| format!("Howe bpr {bpr} H {big_h} M {mach}: {s}");
        assert_eq!(thrust_lapse::howe_base_tsfc_mg_per_ns(bpr), c2, "{}", label("c2"));
        let atm = env::atmosphere_at_geopotential(big_h, TropopausePressure::Printed);
        sig9(atm.sigma_rel, sigma, &label("sigma"));
        let got = thrust_lapse::howe_tsfc_mg_per_ns(bpr, mach, atm.sigma_rel);
        sig9(got, c, &label("c mg/(N s)"));
        sig9(thrust_lapse::mg_per_ns_to_kg_per_h_per_kn(got), c_kgh, &label("c (kg/h)/kN"));
        rel(thrust_lapse::howe_tsfc_kg_per_ns(bpr, mach, atm.sigma_rel), got * 1e-6, 1e-15, &label("SI"));
    }
}

// ---------------------------------------------------------------------------------------
// §5.5 lift slopes, §5.6 Mcrit and wave drag, §5.7 downwash
// ---------------------------------------------------------------------------------------

#[test]
fn lift_slopes() {
    sig9(lift_slope::section_lift_slope_per_rad(0.1), 6.77318531, "a_2D");
    let kappa = lift_slope::section_slope_ratio(0.1);
    sig9(kappa, 1.07798592, "kappa");
    // (A, M, a); the M = 0.6 column is blank for A = 6, 9, 10.
    let rows = [
        (4.0, [(0.0, 4.04369121), (0.5, 4.34443513), (0.6, 4.50457325), (0.8, 5.03381543)].as_slice()),
        (6.0, [(0.0, 4.76338186), (0.5, 5.22243104), (0.8, 6.39765756)].as_slice()),
        (8.0, [(0.0, 5.18948756), (0.5, 5.7571365), (0.6, 6.08186212), (0.8, 7.30466247)].as_slice()),
        (9.0, [(0.0, 5.34228234), (0.5, 5.95131638), (0.8, 7.64807876)].as_slice()),
        (10.0, [(0.0, 5.46853378), (0.5, 6.11267601), (0.8, 7.93896976)].as_slice()),
    ];
    for (aspect, cells) in rows {
        for &(mach, a) in cells {
            sig9(lift_slope::wing_lift_slope_per_rad(aspect, mach, kappa), a, &format!("a(A {aspect}, M {mach})"));
        }
    }
    // Limit check: A = 1e6, M = 0.8 gives 11.2886016 against a_2D/√0.36 = 11.2886422.
    sig9(lift_slope::wing_lift_slope_per_rad(1e6, 0.8, kappa), 11.2886016, "a(A 1e6, M 0.8)");
    sig9(lift_slope::section_lift_slope_per_rad(0.1) / 0.36f64.sqrt(), 11.2886422, "a_2D/sqrt(0.36)");
}

#[test]
fn critical_mach_and_wave_drag() {
    // (C_L, Mcrit, C_Dw at M = 0.65, 0.70, 0.75, 0.80); Mcrit with the printed 0.1078.
    let rows = [
        (0.0, 0.6622, [0.0, 4.08316749e-05, 0.00118852428, 0.00721152089]),
        (0.3, 0.6322, [2.00775171e-06, 0.00042261876, 0.00385133377, 0.0158561528]),
        (0.5, 0.6122, [4.08316749e-05, 0.00118852428, 0.00721152089, 0.0248778215]),
        (0.7, 0.5922, [0.000223224238, 0.00270087845, 0.0124010367, 0.0372916989]),
    ];
    assert_eq!(drag::LOCK_OFFSET, 0.1078, "eq 1.45 constant as printed");
    for (cl, mcrit, cdw) in rows {
        let m = drag::critical_mach(0.87, 0.1, cl);
        // Mcrit = 0.87 − 0.1 − 0.1 C_L − 0.1078 is exact to 4 decimals.
        rel(m, mcrit, 1e-12, &format!("Mcrit(C_L {cl})"));
        // |C_L| decision: negative lift does not raise Mcrit.
        assert_eq!(drag::critical_mach(0.87, 0.1, -cl), m);
        for (mach, expected) in [0.65, 0.70, 0.75, 0.80].into_iter().zip(cdw) {
            let got = drag::wave_drag_coefficient(mach, m);
            if expected == 0.0 {
                assert_eq!(got, 0.0, "C_Dw below Mcrit must be exactly 0");
                // As printed, 1.44 would give 20·0.0122⁴ = 4.43e-7 there.
                sig(drag::wave_drag_coefficient_as_printed(mach, m), 4.43e-7, 3, "printed 1.44 below Mcrit");
            } else {
                sig9(got, expected, &format!("C_Dw(C_L {cl}, M {mach})"));
            }
        }
    }
}

#[test]
fn downwash_table() {
    // (A_W, l/b, h/b, K_A, K_T, ε_α); span b = 1 so l and h are the ratios.
    let rows = [
        [8.0, 0.5, 0.0, 0.0966687803, 1.0, 0.275342718],
        [8.0, 0.5, 0.1, 0.0966687803, 0.9, 0.242897017],
        [8.0, 0.4, 0.05, 0.0966687803, 1.02335648, 0.283012526],
        [6.0, 0.5, 0.1, 0.121275802, 0.9, 0.318143313],
        [10.0, 0.5, 0.1, 0.0804376961, 0.9, 0.195176941],
    ];
    for [aspect, l_b, h_b, ka, kt, eps] in rows {
        let label = |s: &str| format!("A {aspect} l/b {l_b} h/b {h_b}: {s}");
        let k_a = downwash::aspect_ratio_factor(aspect);
        let k_t = downwash::tail_position_factor(l_b, h_b, 1.0);
        sig9(k_a, ka, &label("K_A"));
        sig9(k_t, kt, &label("K_T"));
        sig9(downwash::downwash_gradient(k_a, k_t), eps, &label("eps_alpha"));
        // Below the wing plane the same: |h/b|.
        assert_eq!(downwash::tail_position_factor(l_b, -h_b, 1.0), k_t);
    }
    // §6 aircraft: b = √(8·95), l = 15 m, h = 1.5 m.
    let span = (8.0f64 * 95.0).sqrt();
    sig9(span, 27.5680975, "b_W");
    sig9(15.0 / span, 0.544107188, "l/b");
    sig9(1.5 / span, 0.0544107188, "h/b");
    let k_t = downwash::tail_position_factor(15.0, 1.5, span);
    sig9(k_t, 0.919315088, "K_T (§6)");
    sig9(downwash::downwash_gradient(downwash::aspect_ratio_factor(8.0), k_t), 0.249112899, "eps_alpha (§6)");
}

// ---------------------------------------------------------------------------------------
// §5.8 lift distribution
// ---------------------------------------------------------------------------------------

#[test]
fn lift_distribution_integral_values() {
    rel(ld::elliptic_integral(0, 1.0), 1.0, 1e-15, "E0(1)");
    sig9(ld::elliptic_integral(1, 1.0), 0.424413182, "E1(1)");
    rel(ld::elliptic_integral(1, 1.0), 4.0 / (3.0 * PI), 1e-15, "E1(1) = 4/(3 pi)");
    // Corrected E2(1) = 1/4 (printed 1/3 is wrong).
    rel(ld::elliptic_integral(2, 1.0), 0.25, 1e-15, "E2(1)");
    for (n, c) in [(0, 1.0), (1, 0.5), (2, 1.0 / 3.0)] {
        rel(ld::uniform_integral(n, 1.0), c, 1e-15, &format!("C_{n}(1)"));
    }
}

#[test]
fn lift_distribution_table() {
    let kappa = lift_slope::section_slope_ratio(0.1);
    // (A, f, λ, I1(1), I2(1), η_L, η_K, η_K with the printed E2 = 1/3 (6 s.f.))
    let rows = [
        [6.0, 0.397566814, 0.523339971, 0.463970785, 0.293611664, 0.463970785, 0.632823604, 0.718436],
        [8.0, 0.530089085, 0.665858974, 0.474743343, 0.305488248, 0.474743343, 0.643480846, 0.702134],
        [10.0, 0.662611357, 0.788841627, 0.48403921, 0.315736802, 0.48403921, 0.65229592, 0.688649],
    ];
    for [aspect, f, lam, i1, i2, eta_l, eta_k, eta_k_printed] in rows {
        let label = |s: &str| format!("A {aspect}: {s}");
        let f_got = ld::planform_parameter(aspect, kappa);
        sig9(f_got, f, &label("f"));
        let lam_got = ld::uniform_fraction(f_got);
        sig9(lam_got, lam, &label("lambda"));
        rel(ld::lift_integral(0, 1.0, lam_got), 1.0, 1e-14, &label("I0(1)"));
        sig9(ld::lift_integral(1, 1.0, lam_got), i1, &label("I1(1)"));
        sig9(ld::lift_integral(2, 1.0, lam_got), i2, &label("I2(1)"));
        let (l, k) = ld::load_centres(lam_got);
        sig9(l, eta_l, &label("eta_L"));
        sig9(k, eta_k, &label("eta_K"));
        // With the printed E2 = 1/3, I2(1) = λ/3 + (1 − λ)/3 = 1/3 for every A.
        sig((1.0 / 3.0) / ld::lift_integral(1, 1.0, lam_got), eta_k_printed, 6, &label("eta_K printed E2"));
    }
}

#[test]
fn lift_distribution_partial_spans() {
    let lam = ld::uniform_fraction(ld::planform_parameter(8.0, lift_slope::section_slope_ratio(0.1)));
    sig9(lam, 0.665858974, "lambda(A 8)");
    // (N, I_N(0.3), I_N(0.7))
    let rows = [(0, 0.325448961, 0.737383563), (1, 0.048671075, 0.253298876), (2, 0.00971660009, 0.116833971)];
    for (n, at03, at07) in rows {
        sig9(ld::lift_integral(n, 0.3, lam), at03, &format!("I_{n}(0.3)"));
        sig9(ld::lift_integral(n, 0.7, lam), at07, &format!("I_{n}(0.7)"));
    }
    let e05 = [0.608997781, 0.148748734, 0.0488752774];
    let e07 = [0.811879596, 0.269836447, 0.121817113];
    for n in 0..3 {
        sig9(ld::elliptic_integral(n, 0.5), e05[n as usize], &format!("E_{n}(0.5)"));
        sig9(ld::elliptic_integral(n, 0.7), e07[n as usize], &format!("E_{n}(0.7)"));
    }
}

// ---------------------------------------------------------------------------------------
// §5.9 flaps and ailerons
// ---------------------------------------------------------------------------------------

#[test]
fn flap_table() {
    // (c_F/c, φ, α_δ, K_m (1.73, exact to 7 decimals), K_m exact thin-aerofoil)
    let rows = [
        [0.1, 2.49809154, 0.395818696, 0.2169285, 0.217128878],
        [0.2, 2.21429744, 0.549815144, 0.1861585, 0.185260746],
        [0.25, 2.0943951, 0.608997781, 0.1707735, 0.169744737],
        [0.3, 1.98231317, 0.660745949, 0.1553885, 0.154533736],
        [0.5, 1.57079633, 0.818309886, 0.0938485, 0.0972461324],
    ];
    for [cf, phi, eff, km, km_exact] in rows {
        let label = |s: &str| format!("c_F/c {cf}: {s}");
        sig9(controls::hinge_angle_rad(cf), phi, &label("phi"));
        sig9(controls::flap_effectiveness(cf), eff, &label("alpha_delta"));
        // K_m = 0.3077 (0.805 − c_F/c) is exact with 7 decimals.
        rel(controls::moment_factor(cf), km, 1e-12, &label("K_m"));
        sig9(controls::moment_factor_thin_aerofoil(cf), km_exact, &label("K_m exact"));
    }
    // ΔC_D (1.68), c_F/c = 0.25, S_F/S = 0.6.
    let factor = drag::control_drag_factor(0.25, 0.6);
    for (deg, expected) in [(10.0f64, 0.00454043898), (20.0, 0.017614112), (30.0, 0.0376441411)] {
        sig9(drag::control_drag_coefficient(factor, deg.to_radians()), expected, &format!("dC_D({deg} deg)"));
    }
}

#[test]
fn flap_and_aileron_examples() {
    let kappa = lift_slope::section_slope_ratio(0.1);
    let a = lift_slope::wing_lift_slope_per_rad(8.0, 0.5, kappa);
    sig9(a, 5.7571365, "a(A 8, M 0.5)");
    let lam = ld::uniform_fraction(ld::planform_parameter(8.0, kappa));
    let eff = controls::flap_effectiveness(0.25);
    let ten = 10.0f64.to_radians();
    // Flap η 0 → 0.6, δ_F = 10°.
    let i0_flap = ld::lift_integral_span(0, 0.0, 0.6, lam);
    let dcl = controls::flap_lift_increment(a, eff, ten, i0_flap);
    sig9(dcl, 0.390719921, "flap dC_L");
    sig9(controls::flap_moment_increment(controls::moment_factor(0.25), dcl), -0.0667246083, "flap dC_M");
    // Ailerons η 0.7 → 1.0, δ_A = 10°.
    sig9(ld::lift_integral_span(0, 0.7, 1.0, lam), 0.262616437, "aileron dI0");
    let di1 = ld::lift_integral_span(1, 0.7, 1.0, lam);
    sig9(di1, 0.221444467, "aileron dI1");
    let i2 = ld::lift_integral(2, 1.0, lam);
    sig9(i2, 0.305488248, "I2(1)");
    let dck = controls::aileron_roll_increment(a, eff, ten, di1);
    sig9(dck, -0.135507845, "aileron dC_K");
    // As printed (without a): the same formula with a = 1.
    sig9(controls::aileron_roll_increment(1.0, eff, ten, di1), -0.0235373688, "aileron dC_K as printed");
    // Steady roll: C_K = −a p′ I2(1) + ΔC_K = 0. The damping per unit p′ comes from the model's
    // roll-damping function; p′_ss must not depend on a.
    for slope in [a, 4.0, 7.3] {
        let damping_per_unit_p = ld::roll_damping_coefficient(slope, 1.0, i2);
        let p_ss = -controls::aileron_roll_increment(slope, eff, ten, di1) / damping_per_unit_p;
        sig9(p_ss, -0.0770483608, &format!("p'_ss (a = {slope})"));
        // And C_K vanishes there.
        let ck = ld::roll_damping_coefficient(slope, p_ss, i2) + controls::aileron_roll_increment(slope, eff, ten, di1);
        assert!(ck.abs() < 1e-15, "C_K at p'_ss = {ck}");
    }
}

// ---------------------------------------------------------------------------------------
// §5.10 airspeeds
// ---------------------------------------------------------------------------------------

#[test]
fn airspeed_table() {
    // (H, M, TAS, EAS, CAS, CAS as printed, P′, Qc, T′)
    let rows = [
        [0.0, 0.3, 102.088196, 102.088196, 102.088196, 767.738231, 107853.399, 6528.39874, 293.3367],
        [0.0, 0.8, 272.23519, 272.23519, 272.23519, 808.153445, 154453.751, 53128.7515, 325.0332],
        [5000.0, 0.6, 192.317637, 149.081605, 152.055901, 775.964554, 68902.5714, 14882.6832, 274.0568],
        [10000.0, 0.8, 239.570532, 139.054748, 146.98497, 774.986821, 40297.8223, 13861.5797, 251.7132],
        [11000.0, 0.85, 250.809069, 136.702592, 145.988064, 774.798365, 36297.6905, 13665.6504, 247.955925],
        [20000.0, 0.85, 250.809069, 67.2359757, 73.0446937, 764.418419, 8780.69557, 3305.82785, 247.955925],
    ];
    for [big_h, mach, tas, eas, cas, cas_printed, p_stag, qc, t_stag] in rows {
        let label = |s: &str| format!("H {big_h} M {mach}: {s}");
        let atm = env::atmosphere_at_geopotential(big_h, TropopausePressure::Printed);
        let v = mach * atm.speed_of_sound_mps;
        let s = airspeed::airspeeds(v, &atm);
        sig9(s.true_airspeed_mps, tas, &label("TAS"));
        rel(s.mach, mach, 1e-15, &label("Mach"));
        sig9(s.equivalent_airspeed_mps, eas, &label("EAS"));
        sig9(s.calibrated_airspeed_mps, cas, &label("CAS"));
        sig9(airspeed::calibrated_airspeed_as_printed_mps(s.impact_pressure_pa), cas_printed, &label("CAS as printed"));
        sig9(s.stagnation_pressure_pa, p_stag, &label("P'"));
        sig9(s.impact_pressure_pa, qc, &label("Qc"));
        // T′ = T (1 + 0.2 M²) is exact with the printed digits (e.g. 288.15·1.018 = 293.3367).
        rel(s.stagnation_temperature_k, t_stag, 1e-12, &label("T'"));
        rel(s.dynamic_pressure_pa, 0.5 * atm.density_kgpm3 * v * v, 1e-15, &label("qbar"));
        // Inverse conversions back to TAS.
        for (spec, what) in [
            (SpeedSpec::Cas(s.calibrated_airspeed_mps), "CAS -> TAS"),
            (SpeedSpec::Eas(s.equivalent_airspeed_mps), "EAS -> TAS"),
            (SpeedSpec::Mach(mach), "Mach -> TAS"),
            (SpeedSpec::Tas(v), "TAS -> TAS"),
        ] {
            rel(airspeed::true_airspeed_mps(spec, &atm), v, 1e-12, &label(what));
        }
        // And from the printed CAS/EAS (9 s.f.): back to the printed TAS within the printed digits.
        rel(airspeed::true_airspeed_mps(SpeedSpec::Cas(cas), &atm), tas, 2e-8, &label("printed CAS -> TAS"));
        rel(airspeed::true_airspeed_mps(SpeedSpec::Eas(eas), &atm), tas, 2e-8, &label("printed EAS -> TAS"));
        rel(airspeed::impact_pressure_from_calibrated_pa(s.calibrated_airspeed_mps), s.impact_pressure_pa, 1e-11, &label("Qc(CAS)"));
    }
    // The printed 1.76 gives √(7 R T0) = 760.920 m/s at V = 0; the corrected one gives 0.
    sig(airspeed::calibrated_airspeed_as_printed_mps(0.0), 760.920, 6, "printed CAS at V = 0");
    assert_eq!(airspeed::calibrated_airspeed_from_impact_pressure_mps(0.0), 0.0);
}
