//! Convergence: an estimate as the samples accumulate, in sample-index order (so a merged
//! study has exactly the single run's curve), at up to [`CHECKPOINTS`] sample counts.
//!
//! - The running mean of an outcome's finite values with its Student-t interval
//!   (Welford's update: m_k = m_{k−1} + (x_k − m_{k−1})/k, S_k = S_{k−1} + (x_k − m_{k−1})(x_k − m_k),
//!   s² = S_k/(k − 1)).
//! - The running fraction of samples meeting a requirement with its one-sided
//!   Clopper–Pearson lower bound.

use super::intervals::{clopper_pearson_lower, mean_interval};
use super::requirements::RequirementSpec;

/// Most sample counts a curve is evaluated at.
pub const CHECKPOINTS: usize = 400;

/// The running mean after `samples` rows (of which `count` had a value).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunningMean {
    pub samples: usize,
    pub count: usize,
    pub mean: f64,
    /// Its two-sided interval; NaN below 2 values.
    pub low: f64,
    pub high: f64,
}

/// The running requirement estimate after `samples` rows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunningProbability {
    pub samples: usize,
    pub estimate: f64,
    pub lower_bound: f64,
}

/// The sample counts 1..=n at which curves are evaluated: every count up to 50, then
/// ⌈n·m/CHECKPOINTS⌉; always n itself.
pub fn checkpoints(n: usize) -> Vec<usize> {
    let mut counts: Vec<usize> = (1..=n.min(50)).collect();
    counts.extend((1..=CHECKPOINTS).map(|m| (n * m).div_ceil(CHECKPOINTS)).filter(|&k| k > 50));
    counts.dedup();
    counts
}

/// The running mean of the finite values of `values` (in sample order), with its
/// two-sided interval at `confidence`, at the [`checkpoints`] that have a value.
pub fn running_mean(values: &[f64], confidence: f64) -> Vec<RunningMean> {
    let (mut count, mut mean, mut squares) = (0usize, 0.0f64, 0.0f64);
    let mut out = Vec::new();
    let mut next = checkpoints(values.len()).into_iter().peekable();
    for (k, &value) in values.iter().enumerate() {
        if value.is_finite() {
            count += 1;
            let delta = value - mean;
            mean += delta / count as f64;
            squares += delta * (value - mean);
        }
        if next.next_if_eq(&(k + 1)).is_some() && count > 0 {
            let [low, high] = if count > 1 { mean_interval(mean, (squares / (count - 1) as f64).sqrt(), count, confidence) } else { [f64::NAN; 2] };
            out.push(RunningMean { samples: k + 1, count, mean, low, high });
        }
    }
    out
}

/// The running fraction of the values meeting `requirement` and its lower bound at the
/// requirement's confidence, at the [`checkpoints`].
pub fn running_probability(values: &[f64], requirement: &RequirementSpec) -> Vec<RunningProbability> {
    let mut met = 0u64;
    let mut out = Vec::new();
    let mut next = checkpoints(values.len()).into_iter().peekable();
    for (k, &value) in values.iter().enumerate() {
        met += u64::from(requirement.is_met_by(value));
        if next.next_if_eq(&(k + 1)).is_some() {
            let samples = (k + 1) as u64;
            out.push(RunningProbability { samples: k + 1, estimate: met as f64 / samples as f64, lower_bound: clopper_pearson_lower(met, samples, requirement.confidence) });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checkpoints_cover_every_early_count_then_spread_to_the_end() {
        assert_eq!(checkpoints(3), vec![1, 2, 3]);
        let many = checkpoints(10_000);
        assert_eq!((many[0], many[49], many[50], *many.last().unwrap()), (1, 50, 75, 10_000));
        assert!(many.windows(2).all(|w| w[0] < w[1]) && many.len() <= 50 + CHECKPOINTS);
    }

    #[test]
    fn the_running_mean_ends_at_the_mean_and_skips_nans() {
        let values = [1.0, f64::NAN, 3.0, 5.0];
        let curve = running_mean(&values, 0.95);
        assert_eq!(curve.iter().map(|p| (p.samples, p.count, p.mean)).collect::<Vec<_>>(), vec![(1, 1, 1.0), (2, 1, 1.0), (3, 2, 2.0), (4, 3, 3.0)]);
        assert!(curve[0].low.is_nan());
        // n = 3, s = 2: t_{0.975, 2} = 4.302653 (tables), half-width 4.302653·2/√3.
        let half = 4.302_652_729_911_275 * 2.0 / 3f64.sqrt();
        assert!((curve[3].high - 3.0 - half).abs() < 1e-9 && (3.0 - curve[3].low - half).abs() < 1e-9, "{:?}", curve[3]);
    }

    #[test]
    fn the_running_probability_ends_at_the_verdict() {
        let requirement = RequirementSpec { name: "r".into(), outcome: "x".into(), min: None, max: Some(2.0), probability: 0.5, confidence: 0.9 };
        let values: Vec<f64> = (0..100).map(|i| if i % 4 == 0 { 3.0 } else { 1.0 }).collect();
        let curve = running_probability(&values, &requirement);
        let last = curve.last().unwrap();
        let verdict = requirement.evaluate(&values);
        assert_eq!((last.samples, last.estimate, last.lower_bound), (100, 0.75, verdict.lower_bound));
        assert_eq!(curve[0].estimate, 0.0, "sample 0 fails");
    }
}
