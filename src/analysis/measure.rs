//! Quantities measured from a sampled signal y(t_i), the way a flight-test engineer reads a
//! time history: pure functions of the samples, no engine.
//!
//! - [`crossings`] / [`crossing_time`]: where y − level changes sign, interpolated linearly
//!   between the two samples that bracket it.
//! - [`period`]: the damped period T_d from successive crossings of the equilibrium level:
//!   they are half a period apart, T_d = 2 (t_last − t_first)/(n − 1).
//! - [`damping_ratio`]: the logarithmic decrement of successive half-cycle peaks (each refined
//!   by a parabola through its three samples): δ = 2 ln(|a_0|/|a_m|)/m per full cycle over m
//!   half-cycles, ζ = δ/√(4π² + δ²).
//! - [`time_constant`]: the time a step response takes to reach 1 − e⁻¹ = 63.21 % of its
//!   change, from its first sample to its last (settled) one.
//! - [`rate`]: the least-squares slope dy/dt.
//!
//! For y = A e^(−ζω_n t) sin(ω_d t) + c the crossings of c are exactly π/ω_d apart and the
//! half-cycle peaks decay exactly by e^(−ζω_n π/ω_d), so period and ζ are exact up to the
//! sampling (tested to 1e-6).

/// The samples with `from_s ≤ t ≤ to_s`.
pub fn window<'a>(times_s: &'a [f64], values: &'a [f64], from_s: f64, to_s: f64) -> (&'a [f64], &'a [f64]) {
    let start = times_s.partition_point(|t| *t < from_s);
    let end = times_s.partition_point(|t| *t <= to_s).max(start);
    (&times_s[start..end], &values[start..end])
}

/// Times at which y − level changes sign (a sample exactly on the level counts once).
pub fn crossings(times_s: &[f64], values: &[f64], level: f64) -> Vec<f64> {
    let mut found = Vec::new();
    for i in 1..times_s.len().min(values.len()) {
        let (before, after) = (values[i - 1] - level, values[i] - level);
        let crosses = (before < 0.0 && after >= 0.0) || (before > 0.0 && after <= 0.0);
        if crosses {
            found.push(times_s[i - 1] + (times_s[i] - times_s[i - 1]) * before / (before - after));
        }
    }
    found
}

/// The first time y reaches `level`, interpolated; the first sample if it starts there.
pub fn crossing_time(times_s: &[f64], values: &[f64], level: f64) -> Option<f64> {
    if values.first() == Some(&level) {
        return times_s.first().copied();
    }
    crossings(times_s, values, level).first().copied()
}

/// The damped period T_d from the crossings of `level`: needs three (one full cycle).
pub fn period(times_s: &[f64], values: &[f64], level: f64) -> Option<f64> {
    let found = crossings(times_s, values, level);
    (found.len() >= 3).then(|| 2.0 * (found[found.len() - 1] - found[0]) / (found.len() - 1) as f64)
}

/// The extreme deviation y − level of every complete half-cycle (between two successive
/// crossings), as (time, deviation), each refined by the parabola through the extreme sample
/// and its two neighbours.
pub fn half_cycle_peaks(times_s: &[f64], values: &[f64], level: f64) -> Vec<(f64, f64)> {
    let found = crossings(times_s, values, level);
    found
        .windows(2)
        .filter_map(|pair| {
            let first = times_s.partition_point(|t| *t < pair[0]);
            let last = times_s.partition_point(|t| *t <= pair[1]);
            let deviation = |i: usize| (values[i] - level).abs();
            let extreme = (first..last).max_by(|&a, &b| deviation(a).total_cmp(&deviation(b)))?;
            Some(refined_peak(times_s, values, extreme, level))
        })
        .collect()
}

/// The vertex of the parabola through samples k−1, k, k+1 (uniform spacing assumed near the
/// peak), or sample k itself at an end.
fn refined_peak(times_s: &[f64], values: &[f64], k: usize, level: f64) -> (f64, f64) {
    if k == 0 || k + 1 >= values.len() {
        return (times_s[k], values[k] - level);
    }
    let (left, middle, right) = (values[k - 1] - level, values[k] - level, values[k + 1] - level);
    let curvature = left - 2.0 * middle + right;
    if curvature == 0.0 {
        return (times_s[k], middle);
    }
    let shift = 0.5 * (left - right) / curvature;
    let step = 0.5 * (times_s[k + 1] - times_s[k - 1]);
    (times_s[k] + shift * step, middle - 0.25 * (left - right) * shift)
}

/// The damping ratio ζ from the logarithmic decrement of the half-cycle peaks about `level`:
/// needs two peaks (one and a half cycles of crossings).
pub fn damping_ratio(times_s: &[f64], values: &[f64], level: f64) -> Option<f64> {
    let peaks = half_cycle_peaks(times_s, values, level);
    let (first, last) = (peaks.first()?.1.abs(), peaks.last()?.1.abs());
    if peaks.len() < 2 || first <= 0.0 || last <= 0.0 {
        return None;
    }
    let decrement = 2.0 * crate::maths::ln(first / last) / (peaks.len() - 1) as f64;
    Some(decrement / (4.0 * std::f64::consts::PI.powi(2) + decrement * decrement).sqrt())
}

/// The time constant τ of a step response that starts at the first sample and has settled by
/// the last: when y first reaches y_0 + (1 − e⁻¹)(y_end − y_0), minus t_0.
pub fn time_constant(times_s: &[f64], values: &[f64]) -> Option<f64> {
    let (first, last) = (*values.first()?, *values.last()?);
    if first == last {
        return None;
    }
    let level = first + (1.0 - crate::maths::exp(-1.0)) * (last - first);
    Some(crossing_time(times_s, values, level)? - times_s[0])
}

/// The least-squares slope dy/dt of the samples (two at least).
pub fn rate(times_s: &[f64], values: &[f64]) -> Option<f64> {
    let n = times_s.len().min(values.len());
    if n < 2 {
        return None;
    }
    let mean_t = times_s[..n].iter().sum::<f64>() / n as f64;
    let mean_y = values[..n].iter().sum::<f64>() / n as f64;
    let covariance: f64 = (0..n).map(|i| (times_s[i] - mean_t) * (values[i] - mean_y)).sum();
    let spread: f64 = (0..n).map(|i| (times_s[i] - mean_t).powi(2)).sum();
    (spread > 0.0).then(|| covariance / spread)
}

/// The last sample.
pub fn final_value(values: &[f64]) -> Option<f64> {
    values.last().copied()
}

/// The largest sample.
pub fn max_value(values: &[f64]) -> Option<f64> {
    values.iter().copied().reduce(f64::max)
}

/// The smallest sample.
pub fn min_value(values: &[f64]) -> Option<f64> {
    values.iter().copied().reduce(f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn sampled(dt_s: f64, end_s: f64, signal: impl Fn(f64) -> f64) -> (Vec<f64>, Vec<f64>) {
        let times: Vec<f64> = (0..=(end_s / dt_s).round() as usize).map(|i| i as f64 * dt_s).collect();
        let values = times.iter().map(|&t| signal(t)).collect();
        (times, values)
    }

    /// y = A e^(−ζ ω_n t) sin(ω_d t) + c with ζ = 0.08, T_d = 6.5 s, about c = 3.
    fn damped(zeta: f64, period_s: f64) -> impl Fn(f64) -> f64 {
        let damped_radps = 2.0 * PI / period_s;
        let natural_radps = damped_radps / (1.0 - zeta * zeta).sqrt();
        move |t| 2.0 * (-zeta * natural_radps * t).exp() * (damped_radps * t).sin() + 3.0
    }

    #[test]
    fn period_of_a_damped_sinusoid_to_1e_6() {
        let (t, y) = sampled(0.01, 40.0, damped(0.08, 6.5));
        let measured = period(&t, &y, 3.0).unwrap();
        assert!((measured - 6.5).abs() < 1e-6, "period {measured}");
    }

    #[test]
    fn damping_ratio_of_a_damped_sinusoid_to_1e_6() {
        for zeta in [0.025, 0.08, 0.3, 0.545] {
            let (t, y) = sampled(0.001, 14.0, damped(zeta, 6.0));
            let measured = damping_ratio(&t, &y, 3.0).unwrap();
            assert!((measured - zeta).abs() < 1e-6, "zeta {zeta}: measured {measured}");
        }
    }

    #[test]
    fn time_constant_of_an_exponential_to_1e_6() {
        let tau = 0.294746;
        let (t, y) = sampled(0.0005, 6.0, |t| if t < 1.0 { 0.0 } else { -1.075 * (1.0 - (-(t - 1.0) / tau).exp()) });
        let (t, y) = window(&t, &y, 1.0, 6.0);
        let measured = time_constant(t, y).unwrap();
        assert!((measured - tau).abs() < 1e-6, "tau {measured}");
    }

    #[test]
    fn crossing_time_is_interpolated() {
        let (t, y) = sampled(0.1, 10.0, |t| 5.0 + 2.0 * t);
        assert!((crossing_time(&t, &y, 12.34).unwrap() - 3.67).abs() < 1e-12);
        assert_eq!(crossing_time(&t, &y, 30.0), None);
        assert_eq!(crossing_time(&t, &y, 5.0), Some(0.0));
    }

    #[test]
    fn rate_extremes_and_final() {
        let (t, y) = sampled(0.01, 20.0, |t| 0.0294387415 * t + 0.1 * (t * 0.7).sin());
        let (t, y) = window(&t, &y, 0.0, 20.0);
        assert!((rate(t, &y.iter().zip(t).map(|(_, t)| 0.5 - 2.0 * t).collect::<Vec<_>>()).unwrap() + 2.0).abs() < 1e-12);
        assert_eq!(final_value(y), y.last().copied());
        assert!(max_value(y).unwrap() >= min_value(y).unwrap());
        assert_eq!(rate(&t[..1], &y[..1]), None);
    }

    #[test]
    fn too_short_a_record_measures_nothing() {
        let (t, y) = sampled(0.01, 2.0, damped(0.1, 6.0));
        assert_eq!(period(&t, &y, 3.0), None);
        assert_eq!(damping_ratio(&t, &y, 3.0), None);
        assert_eq!(time_constant(&t, &[1.0; 201]), None);
    }

    #[test]
    fn window_keeps_the_closed_interval() {
        let t = [0.0, 1.0, 2.0, 3.0];
        let (wt, wy) = window(&t, &[5.0, 6.0, 7.0, 8.0], 1.0, 2.0);
        assert_eq!((wt, wy), (&[1.0, 2.0][..], &[6.0, 7.0][..]));
    }
}
