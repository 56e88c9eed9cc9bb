//! Property tests of the SPEC_NOTES §8 physics invariants that belong to the model
//! (I2, I3, I6, I7, I8, I9, I10, I12, I13, I14, I15), over random states and controls of the
//! §6 transport aircraft (scenes/aircraft/transport.toml).
//!
//! Every property compares the model against an independent expression written here (an
//! energy balance, a kinematic identity, a quadrature, a closed form), never against itself.
//! Tolerances are stated relative to the magnitude of the terms being combined, so a
//! rounding-level discrepancy passes and a wrong sign or factor fails by many orders.

use std::f64::consts::PI;
use std::path::PathBuf;
use std::sync::LazyLock;

use proptest::prelude::*;

use skyfleet::model::aero::{self, AeroInputs, ControlTerms, controls, downwash, drag, lift_distribution as ld, lift_slope};
use skyfleet::model::airspeed;
use skyfleet::model::environment::{self as env, GravityModel, TropopausePressure};
use skyfleet::model::propulsion;
use skyfleet::model::{AircraftDefinition, Controls, FlightModel, State};

static DEFINITION: LazyLock<AircraftDefinition> = LazyLock::new(|| {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes/aircraft/transport.toml");
    AircraftDefinition::from_file(&path).expect("transport.toml loads")
});

static MODEL: LazyLock<FlightModel> = LazyLock::new(|| FlightModel::new(&DEFINITION).unwrap());

static MODEL_INVERSE_SQUARE: LazyLock<FlightModel> = LazyLock::new(|| {
    let mut definition = DEFINITION.clone();
    definition.options.environment.gravity = GravityModel::InverseSquare;
    FlightModel::new(&definition).unwrap()
});

/// Random flight states inside the model's validity (H ≤ 20 km, M < 0.95, ω in [0.325, 1]).
fn arb_state() -> impl Strategy<Value = State> {
    (
        (80.0..280.0f64, -1.0..1.0f64, -0.3..0.3f64, -PI..PI),
        (-0.5..0.5f64, -0.3..0.3f64, -0.1..0.2f64),
        (0.0..18_000.0f64, 0.325..1.0f64, -1e4..1e4f64, -1e4..1e4f64),
    )
        .prop_map(|((v, g1, g2, g3), (p, q, a), (h, w, east, north))| State {
            airspeed_mps: v,
            bank_rad: g1,
            flight_path_rad: g2,
            heading_rad: g3,
            roll_rate_radps: p,
            pitch_rate_radps: q,
            alpha_rad: a,
            east_m: east,
            north_m: north,
            altitude_m: h,
            engine_speed: w,
        })
}

/// Random controls, including values beyond the clamps.
fn arb_controls() -> impl Strategy<Value = Controls> {
    (-0.2..1.3f64, -0.4..0.4f64, -0.4..0.4f64, -0.2..0.8f64).prop_map(|(f, t, a, fl)| Controls {
        fuel_demand: f,
        tail_rad: t,
        aileron_rad: a,
        flap_rad: fl,
    })
}

/// E_N(η1) = ∫₀^η1 (4/π)√(1−η²) ηᴺ dη by composite Simpson after η = sin θ, which turns the
/// integrand into the smooth (4/π) cos²θ sinᴺθ (error ~1e-13 with 2000 panels).
fn elliptic_quadrature(order: i32, eta1: f64) -> f64 {
    let upper = eta1.asin();
    let panels = 2000;
    let h = upper / panels as f64;
    let integrand = |theta: f64| 4.0 / PI * theta.cos().powi(2) * theta.sin().powi(order);
    let mut sum = integrand(0.0) + integrand(upper);
    for i in 1..panels {
        let weight = if i % 2 == 1 { 4.0 } else { 2.0 };
        sum += weight * integrand(i as f64 * h);
    }
    sum * h / 3.0
}

/// Aerodynamics at a state with α̇ held at a given value (the quasi-steady derivatives).
fn aero_at(model: &FlightModel, x: &State, u: &Controls, alpha_dot: f64) -> aero::AeroOutputs {
    let atm = env::evaluate(x.altitude_m, &model.environment).atmosphere;
    let dynamic_pressure_pa = 0.5 * atm.density_kgpm3 * x.airspeed_mps * x.airspeed_mps;
    let mach = x.airspeed_mps / atm.speed_of_sound_mps;
    let inputs = AeroInputs::at(x, dynamic_pressure_pa, mach, ControlTerms::new(&model.aero, u));
    let lift = aero::lift_before_lag(&model.aero, &inputs);
    aero::forces(&model.aero, &inputs, &lift, alpha_dot)
}

proptest! {
    // -----------------------------------------------------------------------------------
    // I2 specific-energy rate, I3 climb sign, I6 α̇ consistency
    // -----------------------------------------------------------------------------------

    /// I2, g = g0: d/dt(h + V²/2g) = V(N − D)/(m g). Catches the printed ḣ = −V sin γ2.
    #[test]
    fn i2_energy_rate_constant_gravity(x in arb_state(), u in arb_controls()) {
        let model = &*MODEL;
        let e = model.evaluate(&x, &u);
        let (d, v) = (&e.derivative, &e.interface);
        let g = env::G0_MPS2;
        prop_assert_eq!(v.gravity_mps2, g);
        let kinetic = x.airspeed_mps * d.airspeed_mps / g;
        let lhs = d.altitude_m + kinetic;
        let rhs = x.airspeed_mps * (v.thrust_n - v.drag_n) / (model.motion.mass_kg * g);
        let scale = d.altitude_m.abs() + kinetic.abs() + rhs.abs();
        prop_assert!((lhs - rhs).abs() <= 1e-12 * scale, "lhs {} rhs {} scale {}", lhs, rhs, scale);
    }

    /// I2, g = g0(r0/(r0+h))²: d/dt(V²/2 + g0 H) = V(N − D)/m, with dH/dt = (r0/(r0+h))² ḣ
    /// from eq 1.12.
    #[test]
    fn i2_energy_rate_inverse_square_gravity(x in arb_state(), u in arb_controls()) {
        let model = &*MODEL_INVERSE_SQUARE;
        let e = model.evaluate(&x, &u);
        let (d, v) = (&e.derivative, &e.interface);
        let ratio = env::EARTH_RADIUS_M / (env::EARTH_RADIUS_M + x.altitude_m);
        let kinetic = x.airspeed_mps * d.airspeed_mps;
        let potential = env::G0_MPS2 * ratio * ratio * d.altitude_m;
        let rhs = x.airspeed_mps * (v.thrust_n - v.drag_n) / model.motion.mass_kg;
        let scale = kinetic.abs() + potential.abs() + rhs.abs();
        prop_assert!((kinetic + potential - rhs).abs() <= 1e-12 * scale);
    }

    /// I2 with N = D = 0 (through H with a hand-made interface): energy is conserved exactly.
    #[test]
    fn i2_energy_conserved_without_thrust_and_drag(x in arb_state(), u in arb_controls()) {
        for model in [&*MODEL, &*MODEL_INVERSE_SQUARE] {
            let mut v = model.physics(&x, &u).interface;
            v.thrust_n = 0.0;
            v.drag_n = 0.0;
            let d = model.dynamics(&v, &x);
            let ratio = env::EARTH_RADIUS_M / (env::EARTH_RADIUS_M + x.altitude_m);
            let g_h = match model.environment.gravity {
                GravityModel::Constant => env::G0_MPS2,
                GravityModel::InverseSquare => env::G0_MPS2 * ratio * ratio,
            };
            let kinetic = x.airspeed_mps * d.airspeed_mps;
            let potential = g_h * d.altitude_m;
            prop_assert!((kinetic + potential).abs() <= 1e-12 * (kinetic.abs() + potential.abs() + 1e-300));
        }
    }

    /// I3: with γ2 > 0, ḣ > 0 and V̇ < (N − D)/m.
    #[test]
    fn i3_climb_sign(x in arb_state(), u in arb_controls(), path in 1e-3..0.3f64) {
        let x = State { flight_path_rad: path, ..x };
        let e = MODEL.evaluate(&x, &u);
        prop_assert!(e.derivative.altitude_m > 0.0);
        let specific_excess = (e.interface.thrust_n - e.interface.drag_n) / MODEL.motion.mass_kg;
        prop_assert!(e.derivative.airspeed_mps < specific_excess);
        // And the mirror image: descending loses height.
        let down = State { flight_path_rad: -path, ..x };
        prop_assert!(MODEL.derivative(&down, &u).altitude_m < 0.0);
    }

    /// I6: the closed-form loop α̇ equals q − (γ̇2 cγ1 + γ̇3 cγ2 sγ1) from the final derivative.
    #[test]
    fn i6_alpha_dot_consistency(x in arb_state(), u in arb_controls()) {
        let e = MODEL.evaluate(&x, &u);
        let d = &e.derivative;
        let (s1, c1) = x.bank_rad.sin_cos();
        let c2 = x.flight_path_rad.cos();
        let gamma_dot = d.flight_path_rad * c1 + d.heading_rad * c2 * s1;
        let expected = x.pitch_rate_radps - gamma_dot;
        let scale = x.pitch_rate_radps.abs() + d.flight_path_rad.abs() + d.heading_rad.abs()
            + env::G0_MPS2 / x.airspeed_mps;
        prop_assert!((e.outputs.alpha_dot_radps - expected).abs() <= 1e-12 * scale,
            "loop {} kinematic {}", e.outputs.alpha_dot_radps, expected);
        prop_assert!((d.alpha_rad - expected).abs() <= 1e-12 * scale);
    }

    // -----------------------------------------------------------------------------------
    // I7 engine
    // -----------------------------------------------------------------------------------

    /// |ω̇| ≤ A = 0.135 always, whatever ω and f.
    #[test]
    fn i7_engine_rate_limited(x in arb_state(), u in arb_controls(), w in 0.0..1.5f64, f in -2.0..3.0f64) {
        let x = State { engine_speed: w, ..x };
        let u = Controls { fuel_demand: f, ..u };
        prop_assert!(MODEL.derivative(&x, &u).engine_speed.abs() <= 0.135);
    }

    /// Inside the linear band |ω_d − ω| < Aτ = 0.0675 the rate is (ω_d − ω)/τ (pole −1/τ = −2).
    #[test]
    fn i7_engine_linear_band(f in 0.135..1.0f64, offset in -0.067..0.067f64) {
        let demand = propulsion::speed_demand(f);
        let rate = propulsion::engine_speed_rate(demand, demand - offset, &MODEL.engine);
        prop_assert!((rate - offset / 0.5).abs() <= 1e-14);
    }

    /// ω_demand(f(ω)) = ω on [0.325, 1] (1.36 inverts 1.26).
    #[test]
    fn i7_demand_inverts_fuel_flow(w in 0.325..=1.0f64) {
        prop_assert!((propulsion::speed_demand(propulsion::fuel_flow_ratio(w)) - w).abs() <= 1e-15);
    }

    /// The demand clamps f to [0.135, 1], so ω_d ∈ [0.325, 1].
    #[test]
    fn i7_demand_clamps(f in -5.0..5.0f64) {
        let demand = propulsion::speed_demand(f);
        prop_assert!((0.325 - 1e-15..=1.0 + 1e-15).contains(&demand));
        prop_assert_eq!(demand, propulsion::speed_demand(f.clamp(0.135, 1.0)));
        if f <= 0.135 { prop_assert!((demand - 0.325).abs() <= 1e-15); }
        if f >= 1.0 { prop_assert!((demand - 1.0).abs() <= 1e-15); }
    }

    /// The closed-form ω of SPEC §4 solves eq 1.31 (residual written out here) and returns the
    /// upper branch: the ω that produced a thrust ratio is recovered when above the vertex.
    #[test]
    fn i7_speed_for_thrust_ratio_solves_1_31(w in 0.325..1.0f64, mach in 0.0..0.9f64) {
        let engine = &MODEL.engine;
        let k = engine.max_mass_flow_kgps * (1.4f64 * 287.05287 * 288.15).sqrt() / engine.max_gross_thrust_n;
        let thrust_ratio = |w: f64| (1.95 * w * w - 1.20 * w + 0.25) - (1.10 * w - 0.10) * k * mach;
        let r = thrust_ratio(w);
        let solved = propulsion::speed_for_thrust_ratio(r, mach, engine).expect("a real root exists");
        prop_assert!((thrust_ratio(solved) - r).abs() <= 1e-13);
        let vertex = (1.20 + 1.10 * k * mach) / 3.9;
        prop_assert!(solved >= vertex);
        if w > vertex + 0.01 {
            prop_assert!((solved - w).abs() <= 1e-12, "w {} solved {}", w, solved);
        }
        // And it matches the model's own thrust (per engine, δ = 1).
        let model_ratio = propulsion::simple_nett_thrust_n(w, mach, 1.0, engine) / engine.max_gross_thrust_n;
        prop_assert!((model_ratio - r).abs() <= 1e-13);
    }

    // -----------------------------------------------------------------------------------
    // I8 atmosphere
    // -----------------------------------------------------------------------------------

    /// T is continuous: |T(H2) − T(H1)| ≤ |L01| |H2 − H1|, and T ≥ T1.
    #[test]
    fn i8_temperature_continuous(h1 in 0.0..20_000.0f64, dh in -50.0..50.0f64) {
        let h2 = (h1 + dh).clamp(0.0, 20_000.0);
        let dt = (env::temperature_k(h2) - env::temperature_k(h1)).abs();
        prop_assert!(dt <= 0.0065 * (h2 - h1).abs() * (1.0 + 1e-9) + 1e-12);
        prop_assert!(env::temperature_k(h1) >= env::T1_K);
    }

    /// δ = σθ to 1e-15 (ρ0 ≡ P0/(R T0)), and ρ = P/(RT).
    #[test]
    fn i8_delta_is_sigma_theta(h in 0.0..20_000.0f64, derived in any::<bool>()) {
        let option = if derived { TropopausePressure::Derived } else { TropopausePressure::Printed };
        let atm = env::atmosphere_at_geopotential(h, option);
        prop_assert!((atm.sigma_rel * atm.theta_rel - atm.delta_rel).abs() <= 1e-15 * atm.delta_rel);
        let rho_sigma = atm.sigma_rel * env::P0_PA / (env::R_AIR * env::T0_K);
        prop_assert!((rho_sigma - atm.density_kgpm3).abs() <= 2e-15 * atm.density_kgpm3);
    }

    /// P decreases monotonically with H (both P1 options, across the tropopause too).
    #[test]
    fn i8_pressure_monotone(h1 in 0.0..20_000.0f64, h2 in 0.0..20_000.0f64, derived in any::<bool>()) {
        prop_assume!(h1 != h2);
        let option = if derived { TropopausePressure::Derived } else { TropopausePressure::Printed };
        let (lo, hi) = if h1 < h2 { (h1, h2) } else { (h2, h1) };
        prop_assert!(env::pressure_pa(lo, option) > env::pressure_pa(hi, option));
    }

    /// h ↔ H round trip to 1e-9 m.
    #[test]
    fn i8_geopotential_round_trip(h in 0.0..20_100.0f64) {
        let back = env::geometric_from_geopotential_m(env::geopotential_from_geometric_m(h));
        prop_assert!((back - h).abs() <= 1e-9);
        let big_h = h.min(20_000.0);
        let back = env::geopotential_from_geometric_m(env::geometric_from_geopotential_m(big_h));
        prop_assert!((back - big_h).abs() <= 1e-9);
        prop_assert!(env::geopotential_from_geometric_m(h) <= h);
    }

    // -----------------------------------------------------------------------------------
    // I9 airspeeds
    // -----------------------------------------------------------------------------------

    /// At H = 0, V_EAS = V_CAS = V. (M ≥ 0.05: the CAS bracket (Qc/P0 + 1)^(2/7) − 1 = 0.2M²
    /// loses ~1e-16/(0.2M²) relative to cancellation, i.e. ≤ 2e-13 there.)
    #[test]
    fn i9_sea_level_eas_cas_equal_tas(mach in 0.05..0.95f64) {
        let atm = env::atmosphere_at_geopotential(0.0, TropopausePressure::Printed);
        let v = mach * atm.speed_of_sound_mps;
        let s = airspeed::airspeeds(v, &atm);
        prop_assert!((s.equivalent_airspeed_mps - v).abs() <= 1e-12 * v);
        prop_assert!((s.calibrated_airspeed_mps - v).abs() <= 1e-12 * v);
    }

    /// At H > 0 and M > 0: V_CAS > V_EAS; T′ ≥ T, P′ ≥ P; CAS(V = 0) = 0.
    #[test]
    fn i9_cas_above_eas_aloft(h in 100.0..20_000.0f64, mach in 0.01..0.95f64) {
        let atm = env::atmosphere_at_geopotential(h, TropopausePressure::Printed);
        let s = airspeed::airspeeds(mach * atm.speed_of_sound_mps, &atm);
        prop_assert!(s.calibrated_airspeed_mps > s.equivalent_airspeed_mps);
        prop_assert!(s.stagnation_temperature_k >= atm.temperature_k);
        prop_assert!(s.stagnation_pressure_pa >= atm.pressure_pa);
        prop_assert_eq!(airspeed::airspeeds(0.0, &atm).calibrated_airspeed_mps, 0.0);
    }

    // -----------------------------------------------------------------------------------
    // I10 lift distribution
    // -----------------------------------------------------------------------------------

    /// I0(1) = 1 for all λ, and η_L = I1(1)/I0(1) ∈ [4/(3π), 1/2].
    #[test]
    fn i10_unit_lift_and_centre_range(lam in 0.0..=1.0f64) {
        prop_assert!((ld::lift_integral(0, 1.0, lam) - 1.0).abs() <= 1e-15);
        let (eta_l, _) = ld::load_centres(lam);
        prop_assert!(eta_l >= 4.0 / (3.0 * PI) - 1e-15 && eta_l <= 0.5 + 1e-15, "eta_L {}", eta_l);
    }

    /// I_N(η1) is monotone in η1 (the integrand ∂(η) ηᴺ is ≥ 0).
    #[test]
    fn i10_lift_integrals_monotone(lam in 0.0..=1.0f64, a in 0.0..=1.0f64, b in 0.0..=1.0f64, n in 0u32..3) {
        let (e1, e2) = (a.min(b), a.max(b));
        prop_assert!(ld::lift_integral(n, e1, lam) <= ld::lift_integral(n, e2, lam));
    }

    /// E_N closed forms agree with a quadrature of (4/π)√(1−η²) ηᴺ written here.
    #[test]
    fn i10_elliptic_integrals_match_quadrature(eta1 in 0.0..=1.0f64, n in 0i32..3) {
        let closed = ld::elliptic_integral(n as u32, eta1);
        let numeric = elliptic_quadrature(n, eta1);
        prop_assert!((closed - numeric).abs() <= 1e-11, "E_{}({}) closed {} quadrature {}", n, eta1, closed, numeric);
        // And the loading shape integrates to I_N: λ C_N + (1 − λ) E_N.
        let c = eta1.powi(n + 1) / f64::from(n + 1);
        prop_assert!((ld::uniform_integral(n as u32, eta1) - c).abs() <= 1e-15);
    }

    /// λ ∈ [0, 1] for f ∈ [0, 1] (eq 1.57).
    #[test]
    fn i10_uniform_fraction_range(f in 0.0..=1.0f64) {
        let lam = ld::uniform_fraction(f);
        prop_assert!((0.0..=1.0).contains(&lam), "lambda({}) = {}", f, lam);
    }

    /// A symmetric wing with δ_A = 0 and p = 0 has K = 0 for any α (the printed 1.63 fails).
    #[test]
    fn i10_no_roll_without_aileron_or_rate(x in arb_state(), u in arb_controls()) {
        let x = State { roll_rate_radps: 0.0, ..x };
        let u = Controls { aileron_rad: 0.0, ..u };
        let e = MODEL.evaluate(&x, &u);
        prop_assert_eq!(e.outputs.aero.rolling_moment_nm, 0.0);
        prop_assert_eq!(e.derivative.roll_rate_radps, 0.0);
    }

    /// Roll damping: C_K/p′ = −a_W I2(1) < 0, so K p < 0 with δ_A = 0.
    #[test]
    fn i10_roll_damping(x in arb_state(), u in arb_controls(), p in 0.01..0.5f64, sign in any::<bool>()) {
        let p = if sign { p } else { -p };
        let x = State { roll_rate_radps: p, ..x };
        let u = Controls { aileron_rad: 0.0, ..u };
        let e = MODEL.evaluate(&x, &u);
        prop_assert!(e.outputs.aero.rolling_moment_nm * p < 0.0);
        let a = &MODEL.aero;
        let reduced = a.wing_span_m * p / (2.0 * x.airspeed_mps);
        let a_w = lift_slope::wing_lift_slope_per_rad(8.0, e.outputs.mach, lift_slope::section_slope_ratio(0.1));
        let lam = ld::uniform_fraction(8.0 / (14.0 * lift_slope::section_slope_ratio(0.1)));
        let i2 = lam / 3.0 + (1.0 - lam) * 0.25;
        let expected = -a_w * i2;
        prop_assert!((e.outputs.aero.roll_coefficient / reduced - expected).abs() <= 1e-12 * expected.abs());
    }

    // -----------------------------------------------------------------------------------
    // I12 lift-slope limits
    // -----------------------------------------------------------------------------------

    /// A → ∞: a → a_2D/√(1 − M²) (relative gap 2κ/(Aβ) ≤ 5e-7 at A = 1e7); A → 0: a ≈ πA/2
    /// (relative gap ≈ (A/κ)²β²/16 ≤ 1e-7 at A = 1e-3).
    #[test]
    fn i12_lift_slope_limits(mach in 0.0..0.9f64, tc in 0.04..0.2f64) {
        let kappa = lift_slope::section_slope_ratio(tc);
        let a_2d = 2.0 * PI + 4.9 * tc;
        let beta = (1.0 - mach * mach).sqrt();
        let large = lift_slope::wing_lift_slope_per_rad(1e7, mach, kappa);
        prop_assert!((large / (a_2d / beta) - 1.0).abs() <= 1e-6);
        let small = lift_slope::wing_lift_slope_per_rad(1e-3, mach, kappa);
        prop_assert!((small / (PI * 1e-3 / 2.0) - 1.0).abs() <= 1e-6);
    }

    /// a increases with A (at fixed M) and with M (at fixed A), M < 1.
    #[test]
    fn i12_lift_slope_monotone(a1 in 0.5..30.0f64, a2 in 0.5..30.0f64, m1 in 0.0..0.95f64, m2 in 0.0..0.95f64) {
        let kappa = lift_slope::section_slope_ratio(0.1);
        prop_assume!((a1 - a2).abs() > 1e-9 && (m1 - m2).abs() > 1e-9);
        let (alo, ahi) = if a1 < a2 { (a1, a2) } else { (a2, a1) };
        let (mlo, mhi) = if m1 < m2 { (m1, m2) } else { (m2, m1) };
        prop_assert!(lift_slope::wing_lift_slope_per_rad(alo, mlo, kappa) < lift_slope::wing_lift_slope_per_rad(ahi, mlo, kappa));
        prop_assert!(lift_slope::wing_lift_slope_per_rad(alo, mlo, kappa) < lift_slope::wing_lift_slope_per_rad(alo, mhi, kappa));
    }

    // -----------------------------------------------------------------------------------
    // I13 flaps
    // -----------------------------------------------------------------------------------

    /// α_δ is monotone on (0, 1).
    #[test]
    fn i13_flap_effectiveness_monotone(a in 0.0..=1.0f64, b in 0.0..=1.0f64) {
        let (c1, c2) = (a.min(b), a.max(b));
        prop_assume!(c1 < c2);
        prop_assert!(controls::flap_effectiveness(c1) < controls::flap_effectiveness(c2));
    }

    /// Through the aerodynamics: ΔC_M = −K_m ΔC_L with ΔC_L = C_LW − a_W α.
    #[test]
    fn i13_flap_moment_is_minus_km_lift(x in arb_state(), u in arb_controls()) {
        let model = &*MODEL;
        let atm = env::evaluate(x.altitude_m, &model.environment).atmosphere;
        let mach = x.airspeed_mps / atm.speed_of_sound_mps;
        let dynamic_pressure_pa = 0.5 * atm.density_kgpm3 * x.airspeed_mps.powi(2);
        let inputs = AeroInputs::at(&x, dynamic_pressure_pa, mach, ControlTerms::new(&model.aero, &u));
        let lift = aero::lift_before_lag(&model.aero, &inputs);
        let a_w = lift_slope::wing_lift_slope_per_rad(8.0, mach, lift_slope::section_slope_ratio(0.1));
        let flap_lift = lift.wing_lift_coefficient - a_w * x.alpha_rad;
        let km = 0.3077 * (0.805 - 0.25);
        prop_assert!((lift.flap_moment_coefficient + km * flap_lift).abs() <= 1e-12 * (1.0 + flap_lift.abs()));
        // And the flap lift itself: a_W α_δ δ_F [I0(0.6) − I0(0)], δ_F clamped to 40°.
        let flap = u.flap_rad.clamp(-0.6981317008, 0.6981317008);
        let lam = ld::uniform_fraction(8.0 / (14.0 * lift_slope::section_slope_ratio(0.1)));
        let expected = a_w * controls::flap_effectiveness(0.25) * flap * ld::lift_integral(0, 0.6, lam);
        prop_assert!((flap_lift - expected).abs() <= 1e-12);
    }

    /// A full-span flap (η 0 → 1) gives ΔC_L = a α_δ δ: a uniform Δα = α_δ δ.
    #[test]
    fn i13_full_span_flap(x in arb_state(), flap in -0.6..0.6f64, cf in 0.05..0.5f64) {
        let mut definition = DEFINITION.clone();
        definition.flap.inner_eta = 0.0;
        definition.flap.outer_eta = 1.0;
        definition.flap.chord_ratio = cf;
        let model = FlightModel::new(&definition).unwrap();
        let u = Controls { flap_rad: flap, fuel_demand: 0.5, ..Controls::default() };
        let e = model.evaluate(&x, &u);
        let a_w = lift_slope::wing_lift_slope_per_rad(8.0, e.outputs.mach, lift_slope::section_slope_ratio(0.1));
        let phi = (2.0 * cf - 1.0).acos();
        let alpha_delta = 1.0 - (phi - phi.sin()) / PI;
        let delta_cl = e.outputs.aero.wing_lift_coefficient - a_w * x.alpha_rad;
        prop_assert!((delta_cl - a_w * alpha_delta * flap).abs() <= 1e-12);
    }

    /// ΔC_D is even in δ (1.68): ±δ_A give the same drag and opposite rolling moments;
    /// symmetric ailerons (both sides the same sign, i.e. the mean of the antisymmetric
    /// increments for +δ and −δ) give ΔC_K = 0.
    #[test]
    fn i13_aileron_even_drag_odd_roll(x in arb_state(), u in arb_controls(), aileron in 0.0..0.3f64) {
        let x = State { roll_rate_radps: 0.0, ..x };
        let plus = MODEL.evaluate(&x, &Controls { aileron_rad: aileron, ..u });
        let minus = MODEL.evaluate(&x, &Controls { aileron_rad: -aileron, ..u });
        prop_assert_eq!(plus.outputs.aero.drag_n, minus.outputs.aero.drag_n);
        prop_assert_eq!(plus.outputs.aero.rolling_moment_nm, -minus.outputs.aero.rolling_moment_nm);
        prop_assert!(aileron == 0.0 || plus.outputs.aero.rolling_moment_nm < 0.0, "delta_A > 0 rolls left");
        let up = controls::aileron_roll_increment(6.0, 0.6, aileron, 0.22);
        let down = controls::aileron_roll_increment(6.0, 0.6, -aileron, 0.22);
        prop_assert!((0.5 * (up + down)).abs() <= 1e-15);
        let factor = drag::control_drag_factor(0.25, 0.3);
        prop_assert_eq!(drag::control_drag_coefficient(factor, aileron), drag::control_drag_coefficient(factor, -aileron));
    }

    // -----------------------------------------------------------------------------------
    // I14 wave drag
    // -----------------------------------------------------------------------------------

    /// C_Dw = 0 for M ≤ Mcrit; C¹ at Mcrit; dC_Dw/dM = 0.1 at Mcrit + 0.107722 = (0.1/80)^(1/3).
    #[test]
    fn i14_wave_drag(cl in -1.0..1.0f64, tc in 0.06..0.14f64, below in 0.0..0.5f64) {
        let mcrit = drag::critical_mach(0.87, tc, cl);
        prop_assert_eq!(drag::wave_drag_coefficient(mcrit - below, mcrit), 0.0);
        prop_assert_eq!(drag::wave_drag_coefficient(mcrit, mcrit), 0.0);
        // C¹: one-sided slopes at Mcrit both vanish (right slope = 20 h³ → 0).
        let h = 1e-4;
        let right = drag::wave_drag_coefficient(mcrit + h, mcrit) / h;
        prop_assert!(right.abs() <= 20.0 * h.powi(3) * 1.0001);
        // dC_Dw/dM by central differences (exact for the quartic up to rounding: error h²·480ΔM).
        let slope = |m: f64| {
            let h = 1e-5;
            (drag::wave_drag_coefficient(m + h, mcrit) - drag::wave_drag_coefficient(m - h, mcrit)) / (2.0 * h)
        };
        prop_assert!((slope(mcrit + 0.107722) - 0.1).abs() <= 1e-4);
        // The printed offset 0.1078 is not Lock's (0.1/80)^(1/3) = 0.107722: at the Korn
        // drag-divergence Mach k_T − t/c − 0.1|C_L| = Mcrit + 0.1078 the slope is 0.10022.
        prop_assert!((slope(mcrit + drag::LOCK_OFFSET) - 0.1).abs() > 1e-4);
        prop_assert!((slope(mcrit + drag::LOCK_OFFSET) - 0.1).abs() < 3e-3);
    }

    // -----------------------------------------------------------------------------------
    // I15 static stability
    // -----------------------------------------------------------------------------------

    /// ∂M/∂α < 0 iff l_W < l_W,np = S_T l a′_T/(S_W a_W + S_T a′_T). The derivative is the
    /// static one (α̇ held at 0; with α̇ free the downwash lag shifts the apparent neutral
    /// point, which is a manoeuvre effect, not static stability). l_W is moved in the
    /// definition with l fixed.
    #[test]
    fn i15_static_stability_iff_ahead_of_neutral_point(
        wing_ahead in -3.0..6.0f64,
        x in arb_state(),
        u in arb_controls(),
    ) {
        let mut definition = DEFINITION.clone();
        definition.layout.wing_ahead_of_cg_m = wing_ahead;
        let model = FlightModel::new(&definition).unwrap();
        let atm = env::evaluate(x.altitude_m, &model.environment).atmosphere;
        let mach = x.airspeed_mps / atm.speed_of_sound_mps;
        // Independent neutral point.
        let kappa = lift_slope::section_slope_ratio(0.1);
        let a_w = lift_slope::wing_lift_slope_per_rad(8.0, mach, kappa);
        let span = (8.0f64 * 95.0).sqrt();
        let eps = downwash::downwash_gradient(downwash::aspect_ratio_factor(8.0), downwash::tail_position_factor(15.0, 1.5, span));
        let a_t_eff = lift_slope::wing_lift_slope_per_rad(4.0, mach, kappa) * (1.0 - eps);
        let neutral = 24.0 * 15.0 * a_t_eff / (95.0 * a_w + 24.0 * a_t_eff);
        prop_assert!((model.aero.neutral_point_m(mach) - neutral).abs() <= 1e-12 * neutral);
        prop_assume!((wing_ahead - neutral).abs() > 1e-3);
        let h = 1e-4;
        let moment = |alpha: f64| aero_at(&model, &State { alpha_rad: alpha, ..x }, &u, 0.0).pitching_moment_nm;
        let dm_dalpha = (moment(x.alpha_rad + h) - moment(x.alpha_rad - h)) / (2.0 * h);
        prop_assert_eq!(dm_dalpha < 0.0, wing_ahead < neutral, "l_W {} np {} dM/dalpha {}", wing_ahead, neutral, dm_dalpha);
        // The slope itself: Q S_W a_W (l_W − l_W,np)(1 + S_T a′_T/(S_W a_W)), from 1.47.
        let qbar = 0.5 * atm.density_kgpm3 * x.airspeed_mps.powi(2);
        let expected = qbar * (95.0 * a_w + 24.0 * a_t_eff) * (wing_ahead - neutral);
        prop_assert!((dm_dalpha - expected).abs() <= 1e-6 * qbar * 95.0 * a_w * 15.0);
    }

    /// ∂q̇/∂δ_T < 0 through the full model (α̇ loop included).
    #[test]
    fn i15_tail_deflection_pitches_nose_down(x in arb_state(), u in arb_controls(), tail in -0.3..0.3f64) {
        let h = 1e-4;
        let q_dot = |t: f64| MODEL.derivative(&x, &Controls { tail_rad: t, ..u }).pitch_rate_radps;
        prop_assert!(q_dot(tail + h) - q_dot(tail - h) < 0.0);
    }
}

// ---------------------------------------------------------------------------------------
// Point checks that complete the invariants (not random)
// ---------------------------------------------------------------------------------------

/// I8: T(11000) = 216.65 exactly; P continuity at 11 km: ≤ 2e-6 relative with the printed
/// P1 (the step itself is 1.77e-6, so it is really there), ~1e-12 with the derived P1.
#[test]
fn i8_tropopause_continuity() {
    assert_eq!(env::temperature_k(11_000.0), 216.65);
    let below = env::pressure_pa(11_000.0, TropopausePressure::Printed);
    for (option, low, high) in [(TropopausePressure::Printed, 1.5e-6, 2e-6), (TropopausePressure::Derived, 0.0, 1e-12)] {
        let above = env::pressure_pa(11_000.0 + 1e-9, option);
        let step = (below - above).abs() / below;
        assert!(step >= low && step <= high, "{option:?}: relative step {step:.3e} not in [{low}, {high}]");
    }
    // Sea level gives (T0, P0, ρ0, a0).
    let sl = env::atmosphere_at_geopotential(0.0, TropopausePressure::Printed);
    assert_eq!((sl.temperature_k, sl.pressure_pa), (env::T0_K, env::P0_PA));
    assert_eq!(sl.density_kgpm3, env::P0_PA / (env::R_AIR * env::T0_K));
    assert_eq!(sl.speed_of_sound_mps, (1.4f64 * 287.05287 * 288.15).sqrt());
}

/// I13 end points: α_δ(0) = 0 and α_δ(1) = 1.
#[test]
fn i13_flap_effectiveness_end_points() {
    assert!(controls::flap_effectiveness(0.0).abs() < 1e-15);
    assert!((controls::flap_effectiveness(1.0) - 1.0).abs() < 1e-15);
}
