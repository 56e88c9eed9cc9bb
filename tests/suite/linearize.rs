//! Linearisation: SPEC_NOTES §7 matrices and eigenvalues, the block composition of eq 1.83
//! against the direct Jacobian (§8-I16), the modes, and the linear response against the
//! nonlinear model.

use std::path::PathBuf;

use nalgebra::{Complex, DMatrix, DVector};
use skyfleet::integrator::Integrator;
use skyfleet::linear::{self, LinearModel};
use skyfleet::model::airspeed::SpeedSpec;
use skyfleet::model::{AircraftDefinition, FlightModel, State};
use skyfleet::trim::{self, TrimPoint, TrimRequest};

fn aircraft(name: &str) -> AircraftDefinition {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("scenes/aircraft/{name}.toml"));
    AircraftDefinition::from_file(&path).expect("shipped aircraft loads")
}

fn trimmed(definition: &AircraftDefinition, request: &TrimRequest) -> (FlightModel, TrimPoint) {
    let model = FlightModel::new(definition).expect("valid aircraft");
    let point = trim::trim(&model, request).expect("trim exists");
    (model, point)
}

fn spec7() -> (FlightModel, TrimPoint, LinearModel) {
    let (model, point) = trimmed(&aircraft("transport"), &TrimRequest::level(5000.0, SpeedSpec::Mach(0.6)));
    let linear = linear::linearize(&model, &point);
    (model, point, linear)
}

fn assert_close(name: &str, actual: f64, expected: f64, relative: f64, absolute: f64) {
    let error = (actual - expected).abs();
    assert!(
        error <= relative * expected.abs() + absolute,
        "{name}: {actual:e} vs {expected:e} (error {error:e})"
    );
}

/// SPEC_NOTES §7 A_lon, rows and columns [V, γ2, q, α, h, ω].
const SPEC7_A_LON: [[f64; 6]; 6] = [
    [-1.224370e-02, -9.806650e+00, -2.160213e-02, -6.777053e+00, -3.003273e-05, 3.884586e+00],
    [6.258571e-04, 0.0, 3.704939e-03, 1.162319e+00, -5.249604e-06, 0.0],
    [3.063360e-04, 0.0, -1.923914e-01, -1.336696e+00, -5.609972e-07, 0.0],
    [-6.258571e-04, 0.0, 9.962951e-01, -1.162319e+00, 5.249604e-06, 0.0],
    [0.0, 1.923272e+02, 0.0, 0.0, 0.0, 0.0],
    [0.0, 0.0, 0.0, 0.0, 0.0, -2.000000e+00],
];

/// SPEC_NOTES §7 B columns (f, δ_T, δ_F) in the longitudinal rows.
const SPEC7_B_LON: [[f64; 3]; 6] = [
    [0.0, -1.11186, -2.310611],
    [0.0, 0.190693, 0.396288],
    [0.0, -9.902365, 1.471149],
    [0.0, -0.190693, -0.396288],
    [0.0, 0.0, 0.0],
    [0.833333, 0.0, 0.0],
];

#[test]
fn longitudinal_a_matches_spec7() {
    let (_, _, linear) = spec7();
    let lon = linear.longitudinal();
    assert_eq!(lon.states, ["airspeed_mps", "flight_path_rad", "pitch_rate_radps", "alpha_rad", "altitude_m", "engine_speed"]);
    for (i, row) in SPEC7_A_LON.iter().enumerate() {
        for (j, &expected) in row.iter().enumerate() {
            // §7 prints 7 significant figures: 1e-5 relative is 20× its rounding.
            assert_close(&format!("A_lon[{i}][{j}]"), lon.a[(i, j)], expected, 1e-5, 1e-9);
        }
    }
}

#[test]
fn longitudinal_b_matches_spec7() {
    let (_, _, linear) = spec7();
    let lon = linear.longitudinal();
    assert_eq!(lon.inputs, ["fuel_demand", "tail_rad", "flap_rad"]);
    for (i, row) in SPEC7_B_LON.iter().enumerate() {
        for (j, &expected) in row.iter().enumerate() {
            assert_close(&format!("B_lon[{i}][{j}]"), lon.b[(i, j)], expected, 1e-5, 1e-9);
        }
    }
    // §8-I15: ∂q̇/∂δ_T < 0.
    assert!(lon.b[(2, 1)] < 0.0);
}

fn mode_named<'a>(modes: &'a [linear::Mode], name: &str) -> &'a linear::Mode {
    modes.iter().find(|m| m.name == name).unwrap_or_else(|| panic!("no {name} among {:?}", names(modes)))
}

fn names(modes: &[linear::Mode]) -> Vec<&str> {
    modes.iter().map(|m| m.name.as_str()).collect()
}

#[test]
fn longitudinal_eigenvalues_and_modes_match_spec7() {
    let (_, point, linear) = spec7();
    let modes = linear::modes(&linear.longitudinal(), point.true_airspeed_mps);
    assert_eq!(names(&modes), ["engine lag", "short period", "phugoid", "height mode"]);
    let short = mode_named(&modes, "short period");
    assert_close("SP re", short.eigenvalue.re, -0.680196, 1e-5, 0.0);
    assert_close("SP im", short.eigenvalue.im, 1.046339, 1e-5, 0.0);
    assert_close("SP wn", short.natural_frequency_radps, 1.24800, 1e-5, 0.0);
    assert_close("SP zeta", short.damping_ratio.unwrap(), 0.545031, 1e-5, 0.0);
    let phugoid = mode_named(&modes, "phugoid");
    assert_close("PH re", phugoid.eigenvalue.re, -0.002269, 3e-4, 0.0);
    assert_close("PH im", phugoid.eigenvalue.im, 0.091810, 1e-5, 0.0);
    assert_close("PH period", phugoid.period_s.unwrap(), 68.4365, 1e-5, 0.0);
    assert_close("PH zeta", phugoid.damping_ratio.unwrap(), 0.024708, 1e-4, 0.0);
    assert_close("PH t_half", phugoid.time_to_half_s.unwrap(), std::f64::consts::LN_2 / 0.002269, 3e-4, 0.0);
    let height = mode_named(&modes, "height mode");
    assert_close("height", height.eigenvalue.re, -0.002024, 3e-4, 0.0);
    let engine = mode_named(&modes, "engine lag");
    assert_close("engine", engine.eigenvalue.re, -2.0, 1e-8, 0.0);
    assert_close("engine tau", engine.time_constant_s.unwrap(), 0.5, 1e-8, 0.0);
}

#[test]
fn lateral_modes_are_roll_subsidence_and_two_neutral() {
    let (_, point, linear) = spec7();
    let lat = linear.lateral();
    assert_eq!(lat.states, ["roll_rate_radps", "bank_rad", "heading_rad"]);
    let values = linear::eigenvalues(&lat.a);
    assert_close("roll", values[0].re, -3.392749, 1e-6, 0.0);
    assert!(values[1].norm() < 1e-12 && values[2].norm() < 1e-12, "{values:?}");
    let modes = linear::modes(&lat, point.true_airspeed_mps);
    assert_eq!(names(&modes), ["roll subsidence", "neutral heading", "neutral bank"]);
    // τ_roll = 4 V J1 / (Q S b² a I2) = 0.294746 s.
    assert_close("tau roll", modes[0].time_constant_s.unwrap(), 0.294746, 1e-5, 0.0);
}

#[test]
fn full_system_is_stable_with_neutral_bank_heading_and_position() {
    let (_, point, linear) = spec7();
    let full = linear.full();
    let values = linear::eigenvalues(&full.a);
    assert_eq!(values.len(), 11);
    assert!(values.iter().all(|l| l.re <= 1e-12), "{values:?}");
    assert_eq!(values.iter().filter(|l| l.norm() < 1e-12).count(), 4, "γ1, γ3, e, n");
    let modes = linear::modes(&full, point.true_airspeed_mps);
    for name in ["roll subsidence", "engine lag", "short period", "phugoid", "height mode", "neutral bank", "neutral heading"] {
        mode_named(&modes, name);
    }
}

#[test]
fn eigenvectors_satisfy_the_eigen_equation() {
    let (_, point, linear) = spec7();
    for space in [linear.longitudinal(), linear.lateral(), linear.full()] {
        for mode in linear::modes(&space, point.true_airspeed_mps).iter().filter(|m| m.eigenvalue.norm() > 0.0) {
            let a = space.a.map(|x| Complex::new(x, 0.0));
            let v = DVector::from_vec(mode.eigenvector.clone());
            let residual = (&a * &v - &v * mode.eigenvalue).norm() / v.norm();
            assert!(residual < 1e-7 * (1.0 + mode.eigenvalue.norm()), "{}: residual {residual:e}", mode.name);
        }
    }
}

fn assert_block_composition(linear: &LinearModel, label: &str) {
    // §8-I16: A + BE and BF equal ∂f/∂x and ∂f/∂u. Both sides are central differences with
    // steps 1e-6 relative, so each carries ~1e-10 of rounding; 1e-9 absolute, on entries
    // that reach 192 (∂ḣ/∂γ2), is the scale-aware bound.
    let a_error = (&linear.a_prime - &linear.a_direct).abs().max();
    let b_error = (&linear.b_prime - &linear.b_direct).abs().max();
    assert!(a_error <= 1e-9, "{label}: max |A + BE − ∂f/∂x| = {a_error:e}");
    assert!(b_error <= 1e-9, "{label}: max |BF − ∂f/∂u| = {b_error:e}");
}

#[test]
fn block_composition_equals_the_direct_jacobian() {
    let (_, _, linear) = spec7();
    assert_block_composition(&linear, "§6 level");
    let mut definition = aircraft("transport");
    definition.options.tail_q_term = true;
    definition.options.drag_lift = skyfleet::model::aircraft::DragLift::Wing;
    let request = TrimRequest::level(5000.0, SpeedSpec::Mach(0.6)).with_bank(0.5);
    let (model, point) = trimmed(&definition, &request);
    assert_block_composition(&linear::linearize(&model, &point), "turn with options");
    let (model, point) = trimmed(&aircraft("bizjet"), &TrimRequest::level(11000.0, SpeedSpec::Mach(0.72)));
    assert_block_composition(&linear::linearize(&model, &point), "bizjet cruise");
}

#[test]
fn output_matrices_are_consistent_with_the_interface() {
    let (_, _, linear) = spec7();
    assert_eq!(linear.c.shape(), (linear::OUTPUT_COUNT, 11));
    assert_eq!(linear.d.shape(), (linear::OUTPUT_COUNT, 4));
    // y rows L, D, M, K, N are v rows 0..5: C = E and D = F there.
    for (y_row, v_row) in [(8, 0), (9, 1), (10, 2), (11, 3), (12, 4)] {
        for j in 0..11 {
            assert_close("C=E", linear.c[(y_row, j)], linear.e[(v_row, j)], 1e-12, 1e-12);
        }
        for j in 0..4 {
            assert_close("D=F", linear.d[(y_row, j)], linear.f[(v_row, j)], 1e-12, 1e-12);
        }
    }
    assert_close("dV/dV", linear.c[(0, 0)], 1.0, 1e-9, 0.0);
    // α̇ output: its row of C equals the α row of A′ (α̇ is a state derivative).
    for j in 0..11 {
        assert_close("alpha dot", linear.c[(3, j)], linear.a_prime[(6, j)], 1e-6, 1e-9);
    }
}

#[test]
fn tail_q_term_moves_short_period_and_phugoid_as_spec7_says() {
    let mut definition = aircraft("transport");
    definition.options.tail_q_term = true;
    let (model, point) = trimmed(&definition, &TrimRequest::level(5000.0, SpeedSpec::Mach(0.6)));
    let modes = linear::modes(&linear::linearize(&model, &point).longitudinal(), point.true_airspeed_mps);
    let short = mode_named(&modes, "short period").eigenvalue;
    assert_close("SP re", short.re, -1.026329, 1e-5, 0.0);
    assert_close("SP im", short.im, 1.138074, 1e-5, 0.0);
    let phugoid = mode_named(&modes, "phugoid").eigenvalue;
    assert_close("PH re", phugoid.re, -0.003673, 3e-4, 0.0);
    assert_close("PH im", phugoid.im, 0.074671, 1e-5, 0.0);
}

/// Integrates Δẋ = A′Δx with classical RK4 (the same scheme as the nonlinear run).
fn linear_rk4_step(a: &DMatrix<f64>, x: &DVector<f64>, dt: f64) -> DVector<f64> {
    let k1 = a * x;
    let k2 = a * (x + &k1 * (0.5 * dt));
    let k3 = a * (x + &k2 * (0.5 * dt));
    let k4 = a * (x + &k3 * dt);
    x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0)
}

/// Flies a perturbation for 10 s with both models; returns, per state, the largest linear
/// error and the largest perturbation seen.
fn compare_responses(perturbation: &[(usize, f64)]) -> Vec<(f64, f64)> {
    let (model, point, linear) = spec7();
    let x0 = point.state.to_array();
    let mut delta = DVector::zeros(11);
    for &(i, value) in perturbation {
        delta[i] = value;
    }
    let mut nonlinear = State::from_array(std::array::from_fn(|i| x0[i] + delta[i]));
    let mut linear_delta = delta.clone();
    let mut worst = vec![(0.0_f64, 0.0_f64); 11];
    let dt = 0.01;
    for step in 1..=1000 {
        nonlinear = Integrator::Rk4.step(&model, &nonlinear, &point.controls, dt);
        linear_delta = linear_rk4_step(&linear.a_prime, &linear_delta, dt);
        let t = dt * f64::from(step);
        let reference = point.state.add_scaled(&model.derivative(&point.state, &point.controls), t).to_array();
        let actual = nonlinear.to_array();
        for i in 0..11 {
            let nonlinear_delta = actual[i] - reference[i];
            worst[i].0 = worst[i].0.max((nonlinear_delta - linear_delta[i]).abs());
            worst[i].1 = worst[i].1.max(nonlinear_delta.abs());
        }
    }
    worst
}

/// The linear model is exact to first order, so its error is second order: about
/// (Δ/scale) × Δ per state. ΔV = 1 m/s is 0.5 % of V; Δα = 0.01 rad is 22 % of the trim α
/// and excites C_L² in the drag, the strongest nonlinearity. Measured over 10 s (RK4, dt
/// 0.01 s for both), the worst error is 1.8 % of a state's peak excursion (α after ΔV, whose
/// peak is only 2e-4 rad; V after Δα), and 0.5 % for the pitch rate. 3 % of the peak (1 %
/// for q) therefore bounds the nonlinearity with margin, while an error in a Jacobian block
/// (a missing B E term moves whole eigenvalues) would exceed it many times.
#[test]
fn linear_response_matches_the_nonlinear_model_for_small_perturbations() {
    for (label, perturbation) in [("dV = +1 m/s", vec![(0, 1.0)]), ("dalpha = +0.01 rad", vec![(6, 0.01)])] {
        let worst = compare_responses(&perturbation);
        for i in [0usize, 2, 5, 6, 9, 10] {
            let (error, peak) = worst[i];
            assert!(error <= 0.03 * peak + 1e-9, "{label}, state {i}: error {error:e} vs peak {peak:e}");
        }
        let (error, peak) = worst[5];
        assert!(error <= 0.01 * peak + 1e-9, "{label}, q: error {error:e} vs peak {peak:e}");
    }
}

#[test]
fn cli_linearize_json_and_csv_end_to_end() {
    let path = format!("{}/scenes/aircraft/transport.toml", env!("CARGO_MANIFEST_DIR"));
    let run = |extra: &[&str]| {
        let mut args = vec!["linearize", "--aircraft", path.as_str(), "--altitude", "5000", "--mach", "0.6"];
        args.extend_from_slice(extra);
        std::process::Command::new(env!("CARGO_BIN_EXE_skyfleet")).args(&args).output().expect("skyfleet runs")
    };
    let output = run(&["--json"]);
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let json: serde_json::Value = serde_json::from_slice(&output.stdout).expect("JSON");
    let a_lon = &json["matrices"]["A_lon"];
    assert_eq!(a_lon["rows"][3], "alpha_rad");
    for (i, row) in SPEC7_A_LON.iter().enumerate() {
        for (j, &expected) in row.iter().enumerate() {
            assert_close("json A_lon", a_lon["values"][i][j].as_f64().unwrap(), expected, 1e-5, 1e-9);
        }
    }
    let lon_modes: Vec<&str> = json["modes"]["longitudinal"].as_array().unwrap().iter().map(|m| m["name"].as_str().unwrap()).collect();
    assert_eq!(lon_modes, ["engine lag", "short period", "phugoid", "height mode"]);
    assert_eq!(json["modes"]["lateral"][0]["name"], "roll subsidence");
    assert_eq!(json["matrices"]["C"]["rows"].as_array().unwrap().len(), linear::OUTPUT_COUNT);
    assert!(json["trim"]["residual_norm"].as_f64().unwrap() < 1e-9);
    let csv = run(&["--format", "csv"]);
    assert!(csv.status.success());
    let text = String::from_utf8_lossy(&csv.stdout);
    assert!(text.starts_with("A_prime,airspeed_mps,bank_rad"), "{}", &text[..80.min(text.len())]);
    assert!(text.contains("\nmodes,system,re_per_s"));
}
