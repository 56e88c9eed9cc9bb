//! Eigen-analysis of a linear system and the naming of its modes (SPEC_NOTES §7).
//!
//! Neutral states (a zero column of A: position, then heading, then bank in wings-level
//! flight) are peeled off first, each an exact zero eigenvalue; their zero cluster is
//! defective (γ1 → γ3 → e is a Jordan chain), which a general eigen-solver would smear into
//! ±ε^(1/3) ≈ 10⁻⁵. The rest comes from nalgebra's real Schur decomposition, and each
//! eigenvector v of λ from inverse iteration on (A − λI) in complex arithmetic.
//!
//! Naming from eigenvector content, with V measured relative to the trim speed and h per
//! [`HEIGHT_SCALE_M`]:
//! - an oscillation with |Δα| > |ΔV|/V is the **short period**, otherwise the **phugoid**
//!   (the phugoid trades speed and height at nearly constant α);
//! - a real mode is named after its dominant state: ω **engine lag**, p **roll
//!   subsidence**, h **height mode**, V speed subsidence, α or q pitch subsidence;
//! - zero eigenvalues are **neutral bank** (γ1), **neutral heading** (γ3) or neutral
//!   position (e, n).

use nalgebra::{Complex, DMatrix, DVector};

use super::StateSpace;

/// Height that counts as much as one trim speed of V or one radian (≈ the density scale
/// height), m. The height mode trades about 1 % of V per 1000 m.
pub const HEIGHT_SCALE_M: f64 = 1000.0;

/// One mode of motion: an eigenvalue (one of a complex pair) and its characteristics.
#[derive(Clone, Debug, PartialEq)]
pub struct Mode {
    pub name: String,
    /// λ, 1/s; for a complex pair the member with positive imaginary part.
    pub eigenvalue: Complex<f64>,
    /// True for a complex-conjugate pair (λ and its conjugate).
    pub is_pair: bool,
    /// Eigenvector in the system's state order, scaled so its largest (scaled) entry is 1.
    pub eigenvector: Vec<Complex<f64>>,
    /// The state with the largest scaled entry of the eigenvector.
    pub dominant_state: &'static str,
    /// ω_n = |λ|, rad/s.
    pub natural_frequency_radps: f64,
    /// ζ = −Re λ/|λ| for an oscillation.
    pub damping_ratio: Option<f64>,
    /// 2π/Im λ for an oscillation, s.
    pub period_s: Option<f64>,
    /// −1/λ for a real stable mode, s.
    pub time_constant_s: Option<f64>,
    /// ln 2/(−Re λ) when Re λ < 0, s.
    pub time_to_half_s: Option<f64>,
    /// ln 2/Re λ when Re λ > 0, s.
    pub time_to_double_s: Option<f64>,
}

/// Scale that makes a state's eigenvector entry comparable with the others.
fn state_scale(name: &str, reference_speed_mps: f64) -> f64 {
    match name {
        "airspeed_mps" => reference_speed_mps,
        "altitude_m" => HEIGHT_SCALE_M,
        "east_m" | "north_m" => 1e9,
        _ => 1.0,
    }
}

/// Inverse iteration on (A − (λ + ε)I): the eigenvector of λ, unit 2-norm.
fn eigenvector(a: &DMatrix<f64>, lambda: Complex<f64>) -> DVector<Complex<f64>> {
    let n = a.nrows();
    let shift = lambda + Complex::new(1e-10 * (1.0 + lambda.norm()), 0.0);
    let shifted = DMatrix::from_fn(n, n, |i, j| Complex::new(a[(i, j)], 0.0) - if i == j { shift } else { Complex::new(0.0, 0.0) });
    let lu = shifted.lu();
    let mut v = DVector::from_fn(n, |i, _| Complex::new(1.0, 0.1 * i as f64));
    for _ in 0..4 {
        match lu.solve(&v) {
            Some(w) if w.iter().all(|c| c.re.is_finite() && c.im.is_finite()) => v = w.unscale(w.norm()),
            _ => break,
        }
    }
    v
}

/// Index of the largest scaled entry, and the vector divided by that entry.
fn normalised(v: &DVector<Complex<f64>>, scales: &[f64]) -> (usize, Vec<Complex<f64>>) {
    let dominant = (0..v.len()).max_by(|&i, &j| (v[i].norm() / scales[i]).total_cmp(&(v[j].norm() / scales[j]))).unwrap_or(0);
    let pivot = v[dominant];
    let entries = if pivot.norm() > 0.0 { v.iter().map(|c| c / pivot).collect() } else { v.iter().copied().collect() };
    (dominant, entries)
}

fn scaled_magnitude(entries: &[Complex<f64>], states: &[&str], name: &str, scales: &[f64]) -> f64 {
    states.iter().position(|s| *s == name).map_or(0.0, |i| entries[i].norm() / scales[i])
}

/// Name of a nonzero mode from its eigenvector.
fn mode_name(is_pair: bool, dominant: &str, entries: &[Complex<f64>], states: &[&str], scales: &[f64]) -> String {
    if is_pair {
        let alpha = scaled_magnitude(entries, states, "alpha_rad", scales);
        let speed = scaled_magnitude(entries, states, "airspeed_mps", scales);
        return if alpha > speed { "short period" } else { "phugoid" }.to_string();
    }
    match dominant {
        "engine_speed" => "engine lag",
        "roll_rate_radps" => "roll subsidence",
        "altitude_m" => "height mode",
        "airspeed_mps" => "speed subsidence",
        "alpha_rad" | "pitch_rate_radps" => "pitch subsidence",
        "flight_path_rad" => "flight-path subsidence",
        other => return format!("real mode ({other})"),
    }
    .to_string()
}

fn nonzero_mode(space: &StateSpace, lambda: Complex<f64>, is_pair: bool, scales: &[f64]) -> Mode {
    let (dominant, entries) = normalised(&eigenvector(&space.a, lambda), scales);
    let natural = lambda.norm();
    let ln2 = std::f64::consts::LN_2;
    Mode {
        name: mode_name(is_pair, space.states[dominant], &entries, &space.states, scales),
        eigenvalue: lambda,
        is_pair,
        eigenvector: entries,
        dominant_state: space.states[dominant],
        natural_frequency_radps: natural,
        damping_ratio: (is_pair && natural > 0.0).then(|| -lambda.re / natural),
        period_s: is_pair.then(|| 2.0 * std::f64::consts::PI / lambda.im),
        time_constant_s: (!is_pair && lambda.re < 0.0).then(|| -1.0 / lambda.re),
        time_to_half_s: (lambda.re < 0.0).then(|| ln2 / -lambda.re),
        time_to_double_s: (lambda.re > 0.0).then(|| ln2 / lambda.re),
    }
}

fn neutral_label(state: &str) -> String {
    match state {
        "bank_rad" => "neutral bank".to_string(),
        "heading_rad" => "neutral heading".to_string(),
        "east_m" => "neutral east position".to_string(),
        "north_m" => "neutral north position".to_string(),
        other => format!("neutral {other}"),
    }
}

/// Splits off the neutral states: a state whose column of A is zero (among the states
/// still kept) contributes an exact zero eigenvalue, det(A − λI) = −λ det(A_kept − λI), and
/// can be removed. Repeating this peels off position (e, n), then heading (γ3), then, in
/// wings-level flight, bank (γ1) — the defective zero cluster that a general eigen-solver
/// would smear into ±ε^(1/k). Returns (neutral states in peeling order, kept states).
fn deflate_neutral_states(a: &DMatrix<f64>) -> (Vec<usize>, Vec<usize>) {
    let threshold = 1e-12 * a.amax().max(1.0);
    let mut kept: Vec<usize> = (0..a.nrows()).collect();
    let mut neutral = Vec::new();
    while let Some(position) = kept.iter().position(|&j| kept.iter().all(|&i| a[(i, j)].abs() <= threshold)) {
        neutral.push(kept.remove(position));
    }
    (neutral, kept)
}

/// The neutral mode of one peeled state (λ = 0); its vector is the unit vector of the state
/// (a generalised eigenvector when the state drives a position).
fn neutral_mode(space: &StateSpace, state: usize) -> Mode {
    let n = space.a.nrows();
    Mode {
        name: neutral_label(space.states[state]),
        eigenvalue: Complex::new(0.0, 0.0),
        is_pair: false,
        eigenvector: (0..n).map(|i| Complex::new(if i == state { 1.0 } else { 0.0 }, 0.0)).collect(),
        dominant_state: space.states[state],
        natural_frequency_radps: 0.0,
        damping_ratio: None,
        period_s: None,
        time_constant_s: None,
        time_to_half_s: None,
        time_to_double_s: None,
    }
}

/// Eigenvalues of A with the neutral states peeled off first (exact zeros for them).
pub fn eigenvalues(a: &DMatrix<f64>) -> Vec<Complex<f64>> {
    let (neutral, kept) = deflate_neutral_states(a);
    let reduced = DMatrix::from_fn(kept.len(), kept.len(), |r, c| a[(kept[r], kept[c])]);
    let mut values: Vec<Complex<f64>> = if kept.is_empty() { Vec::new() } else { reduced.complex_eigenvalues().iter().copied().collect() };
    values.extend(neutral.iter().map(|_| Complex::new(0.0, 0.0)));
    values.sort_by(|p, q| p.re.total_cmp(&q.re).then(p.im.total_cmp(&q.im)));
    values
}

/// The modes of `space` (one entry per real eigenvalue or complex pair), fastest first,
/// the neutral ones last. `reference_speed_mps` (the trim speed) scales V in eigenvectors.
pub fn modes(space: &StateSpace, reference_speed_mps: f64) -> Vec<Mode> {
    let scales: Vec<f64> = space.states.iter().map(|s| state_scale(s, reference_speed_mps)).collect();
    let (neutral, kept) = deflate_neutral_states(&space.a);
    let reduced = DMatrix::from_fn(kept.len(), kept.len(), |r, c| space.a[(kept[r], kept[c])]);
    let values: Vec<Complex<f64>> = if kept.is_empty() { Vec::new() } else { reduced.complex_eigenvalues().iter().copied().collect() };
    let is_real = |l: &Complex<f64>| l.im.abs() <= 1e-12 * (1.0 + l.norm());
    let mut result: Vec<Mode> = values
        .iter()
        .filter(|l| is_real(l) || l.im > 0.0)
        .map(|&l| nonzero_mode(space, if is_real(&l) { Complex::new(l.re, 0.0) } else { l }, !is_real(&l), &scales))
        .collect();
    result.sort_by(|p, q| q.natural_frequency_radps.total_cmp(&p.natural_frequency_radps));
    result.extend(neutral.iter().map(|&state| neutral_mode(space, state)));
    result
}
