//! Aggregate statistics of one column of samples: count, mean, standard deviation, min, the
//! 1/5/50/95/99th percentiles and max, over the finite values only.
//!
//! Deterministic by construction: the mean and variance are summed in sample-index order and
//! the percentiles come from the sorted values, so the same values give the same bits however
//! the samples were flown (threads, shards).
//!
//! Percentiles are Hyndman & Fan type 7 (numpy's default, "linear"): with the n values sorted
//! x₀ ≤ … ≤ x_{n−1}, p ↦ x_⌊h⌋ + (h − ⌊h⌋)(x_⌊h⌋+1 − x_⌊h⌋), h = (n − 1)p.

use serde::Serialize;

/// The percentiles reported, as fractions.
pub const PERCENTILES: [f64; 5] = [0.01, 0.05, 0.50, 0.95, 0.99];

/// Statistics of one column. `None` where there are too few values (no values; std needs 2).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Statistics {
    pub count: usize,
    pub mean: Option<f64>,
    /// Sample standard deviation (n − 1 in the denominator).
    pub std: Option<f64>,
    pub min: Option<f64>,
    pub p1: Option<f64>,
    pub p5: Option<f64>,
    pub p50: Option<f64>,
    pub p95: Option<f64>,
    pub p99: Option<f64>,
    pub max: Option<f64>,
}

impl Statistics {
    /// Statistics of the finite values, in the order given.
    pub fn of(values: &[f64]) -> Self {
        let finite: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
        let count = finite.len();
        if count == 0 {
            return Statistics { count, mean: None, std: None, min: None, p1: None, p5: None, p50: None, p95: None, p99: None, max: None };
        }
        let mean = finite.iter().sum::<f64>() / count as f64;
        let std = (count > 1).then(|| (finite.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (count - 1) as f64).sqrt());
        let mut sorted = finite;
        sorted.sort_by(f64::total_cmp);
        let p = |fraction| Some(percentile_sorted(&sorted, fraction));
        Statistics {
            count,
            mean: Some(mean),
            std,
            min: sorted.first().copied(),
            p1: p(PERCENTILES[0]),
            p5: p(PERCENTILES[1]),
            p50: p(PERCENTILES[2]),
            p95: p(PERCENTILES[3]),
            p99: p(PERCENTILES[4]),
            max: sorted.last().copied(),
        }
    }
}

/// Type-7 percentile of sorted, non-empty values; `fraction` in [0, 1].
pub fn percentile_sorted(sorted: &[f64], fraction: f64) -> f64 {
    let h = (sorted.len() - 1) as f64 * fraction.clamp(0.0, 1.0);
    let below = h.floor() as usize;
    let above = (below + 1).min(sorted.len() - 1);
    sorted[below] + (h - below as f64) * (sorted[above] - sorted[below])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_cases() {
        let s = Statistics::of(&[3.0, f64::NAN, 1.0, 2.0]);
        assert_eq!((s.count, s.mean, s.std, s.min, s.p50, s.max), (3, Some(2.0), Some(1.0), Some(1.0), Some(2.0), Some(3.0)));
        assert_eq!(percentile_sorted(&[1.0, 2.0, 3.0, 4.0], 0.25), 1.75);
        assert_eq!(Statistics::of(&[]).mean, None);
        assert_eq!(Statistics::of(&[5.0]).std, None);
    }
}
