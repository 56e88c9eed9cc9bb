//! Confidence intervals beside the statistics, and the bounds a requirement is judged by.
//!
//! - The mean: Student's t interval x̄ ± t_{1−α/2, n−1} s/√n (exact for normal outcomes,
//!   asymptotically right for any with a variance).
//! - A percentile p: distribution-free, from order statistics. With x₍₁₎ ≤ … ≤ x₍ₙ₎ and
//!   B the Binomial(n, p) CDF, P(x₍ₗ₎ ≤ ξ_p ≤ x₍ᵤ₎) ≥ B(u − 1) − B(l − 1) for every
//!   continuous distribution; l is the smallest k with B(k) ≥ α/2 and u − 1 the smallest k
//!   with B(k) ≥ 1 − α/2, so each tail misses with probability at most α/2. A side with no
//!   such order statistic among the n (too few samples for that tail) is `None`.
//! - A probability from k successes in n trials: Clopper–Pearson, exact (conservative).
//!   The one-sided lower bound at confidence c is the L with P(Bin(n, L) ≥ k) = 1 − c, which
//!   is Beta⁻¹(1 − c; k, n − k + 1): 0 for k = 0 and (1 − c)^{1/n} for k = n. Two-sided at
//!   confidence c: the lower bound at 1 − α/2 and the U with P(Bin(n, U) ≤ k) = α/2.
//! - Wilks' zero-failure demonstration: n = ⌈ln(1 − c)/ln p⌉ samples, all meeting a
//!   requirement, show probability p at confidence c (the k = n case above).
//!
//! The binomial tails are exact sums ([`BinomialWindow`]) and the bounds bisect them:
//! `statrs` 0.19's beta quantile never returns for Beta(10⁷, 2) (one failure in 10⁷
//! samples), and its regularised incomplete beta, a 140-term continued fraction, loses
//! accuracy once both parameters are large. Student's t quantile is `statrs`'s below 1000
//! degrees of freedom (ported onto the maths seam: [`students_t_quantile`]; checked against
//! tables) and the Cornish–Fisher expansion above, where `statrs`'s drifts (1.95985 instead
//! of 1.959966 at 10⁶).

use serde::Serialize;

use super::normal_quantile::normal_quantile;
use super::students_t_quantile::students_t_quantile;
use super::stats::{PERCENTILES, Statistics};

/// Confidence of the intervals in `summary.json` and the table (two-sided).
pub const CONFIDENCE: f64 = 0.95;

/// The intervals of one column's statistics.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Intervals {
    /// Two-sided confidence of every interval here.
    pub confidence: f64,
    /// Student's t interval of the mean (needs 2 values).
    pub mean: Option<[f64; 2]>,
    /// Order-statistic intervals of the percentiles; a side is `None` without enough values.
    pub p1: [Option<f64>; 2],
    pub p5: [Option<f64>; 2],
    pub p50: [Option<f64>; 2],
    pub p95: [Option<f64>; 2],
    pub p99: [Option<f64>; 2],
}

impl Intervals {
    /// The intervals of the finite values among `values`, whose statistics are `statistics`.
    pub fn of(values: &[f64], statistics: &Statistics, confidence: f64) -> Self {
        let mean = match (statistics.mean, statistics.std) {
            (Some(mean), Some(std)) => Some(mean_interval(mean, std, statistics.count, confidence)),
            _ => None,
        };
        let mut sorted: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
        sorted.sort_by(f64::total_cmp);
        let p = |fraction| percentile_interval(&sorted, fraction, confidence);
        Intervals { confidence, mean, p1: p(PERCENTILES[0]), p5: p(PERCENTILES[1]), p50: p(PERCENTILES[2]), p95: p(PERCENTILES[3]), p99: p(PERCENTILES[4]) }
    }

    /// The percentile intervals in the order of [`PERCENTILES`].
    pub fn percentiles(&self) -> [[Option<f64>; 2]; 5] {
        [self.p1, self.p5, self.p50, self.p95, self.p99]
    }
}

/// How often an outcome has a value (the event happened, the target was reached): the
/// fraction of rows and its two-sided Clopper–Pearson interval.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Happened {
    pub fraction: f64,
    pub interval: [f64; 2],
}

impl Happened {
    /// `count` of `rows` samples.
    pub fn of(count: u64, rows: u64, confidence: f64) -> Option<Self> {
        (rows > 0).then(|| Happened { fraction: count as f64 / rows as f64, interval: clopper_pearson(count, rows, confidence) })
    }
}

/// Student's t interval x̄ ± t_{(1+c)/2, n−1} s/√n of a mean from `count` ≥ 2 values.
pub fn mean_interval(mean: f64, std: f64, count: usize, confidence: f64) -> [f64; 2] {
    let half = t_quantile(count.saturating_sub(1), confidence) * std / (count as f64).sqrt();
    [mean - half, mean + half]
}

/// t_{(1+c)/2, ν}: the two-sided critical value of Student's t with ν degrees of freedom.
pub fn t_quantile(freedom: usize, confidence: f64) -> f64 {
    let u = 0.5 + 0.5 * confidence;
    if freedom < 1000 {
        return students_t_quantile(freedom as f64, u);
    }
    // Cornish–Fisher (Abramowitz & Stegun 26.7.5): t = z + g₁/ν + g₂/ν² + g₃/ν³ + g₄/ν⁴; the
    // next term is below 10⁻¹⁵ from ν = 1000 on.
    let (z, nu) = (normal_quantile(u), freedom as f64);
    let z2 = z * z;
    let g1 = z * (z2 + 1.0) / 4.0;
    let g2 = z * ((5.0 * z2 + 16.0) * z2 + 3.0) / 96.0;
    let g3 = z * (((3.0 * z2 + 19.0) * z2 + 17.0) * z2 - 15.0) / 384.0;
    let g4 = z * ((((79.0 * z2 + 776.0) * z2 + 1482.0) * z2 - 1920.0) * z2 - 945.0) / 92160.0;
    z + (g1 + (g2 + (g3 + g4 / nu) / nu) / nu) / nu
}

/// The order-statistic interval of the `fraction` quantile from sorted finite values.
pub fn percentile_interval(sorted: &[f64], fraction: f64, confidence: f64) -> [Option<f64>; 2] {
    let [low, high] = order_statistic_ranks(sorted.len() as u64, fraction, confidence);
    // Ranks are 1-based: x₍ₖ₎ is sorted[k − 1].
    [low.map(|k| sorted[k as usize - 1]), high.map(|k| sorted[k as usize - 1])]
}

/// The 1-based ranks (l, u) of the order statistics bounding the `fraction` quantile of n
/// values at two-sided `confidence`; `None` where no rank in 1..=n bounds that tail.
pub fn order_statistic_ranks(n: u64, fraction: f64, confidence: f64) -> [Option<u64>; 2] {
    if n == 0 || !(0.0..=1.0).contains(&fraction) {
        return [None, None];
    }
    let tail = 0.5 * (1.0 - confidence);
    let binomial = BinomialWindow::new(n, fraction);
    // Smallest k with B(k) ≥ α/2: B(k − 1) < α/2, so x₍ₖ₎ (k ≥ 1) exceeds ξ_p with
    // probability B(k − 1) < α/2.
    let low = binomial.smallest_with_cdf_at_least(tail);
    // Smallest k with B(k) ≥ 1 − α/2: x₍ₖ₊₁₎ falls below ξ_p with probability 1 − B(k) ≤ α/2.
    let high = binomial.smallest_with_cdf_at_least(1.0 - tail) + 1;
    [(low >= 1).then_some(low), (high <= n).then_some(high)]
}

/// Two-sided Clopper–Pearson interval of a probability from `successes` of `trials`.
pub fn clopper_pearson(successes: u64, trials: u64, confidence: f64) -> [f64; 2] {
    let tail = 0.5 * (1.0 - confidence);
    let low = clopper_pearson_lower(successes, trials, 1.0 - tail);
    // U with P(Bin(n, U) ≤ k) = α/2, i.e. 1 − (the lower bound of the failures' fraction).
    let high = 1.0 - clopper_pearson_lower(trials - successes.min(trials), trials, 1.0 - tail);
    [low, high]
}

/// One-sided Clopper–Pearson lower bound at `confidence` of a probability from `successes`
/// of `trials`: the L with P(Bin(n, L) ≥ k) = 1 − c (= Beta⁻¹(1 − c; k, n − k + 1)); 0
/// without a success, (1 − c)^{1/n} with all.
pub fn clopper_pearson_lower(successes: u64, trials: u64, confidence: f64) -> f64 {
    match successes {
        0 => 0.0,
        k if k >= trials => crate::maths::pow(1.0 - confidence, 1.0 / trials as f64),
        k => {
            // P(X ≥ k) rises with p: bisect until the bracket is a few ulps wide (at most
            // 1100 halvings reach any positive double).
            let (mut low, mut high) = (0.0f64, 1.0f64);
            for _ in 0..1100 {
                if high - low <= 2.0 * f64::EPSILON * high {
                    break;
                }
                let middle = 0.5 * (low + high);
                if BinomialWindow::new(trials, middle).upper_tail(k) < 1.0 - confidence {
                    low = middle;
                } else {
                    high = middle;
                }
            }
            low
        }
    }
}

/// Samples that must all meet a requirement to show `probability` at `confidence`
/// (Wilks, zero failures): ⌈ln(1 − c)/ln p⌉.
pub fn wilks_zero_failure_samples(probability: f64, confidence: f64) -> u64 {
    (crate::maths::ln(1.0 - confidence) / crate::maths::ln(probability)).ceil() as u64
}

/// The Binomial(n, p) probabilities of the counts within 40 standard deviations (and 40
/// counts) of the mode, where all but e⁻⁸⁰⁰ of the mass lies, as weights relative to the
/// mode's: w(j + 1) = w(j)·(n − j)/(j + 1)·p/(1 − p). Sums of them give exact tails (to
/// rounding, about window length × ε) without a gamma function.
pub struct BinomialWindow {
    first: u64,
    weights: Vec<f64>,
    total: f64,
}

impl BinomialWindow {
    pub fn new(n: u64, p: f64) -> Self {
        let q = 1.0 - p;
        let mode = (((n + 1) as f64 * p).floor() as u64).min(n);
        if p <= 0.0 || q <= 0.0 {
            return BinomialWindow { first: mode, weights: vec![1.0], total: 1.0 };
        }
        let half = (40.0 * (n as f64 * p * q).sqrt() + 40.0).ceil() as u64;
        let (first, last) = (mode.saturating_sub(half), (mode + half).min(n));
        let mut weights = vec![0.0; (last - first + 1) as usize];
        let at = |j: u64| (j - first) as usize;
        weights[at(mode)] = 1.0;
        for j in (first..mode).rev() {
            weights[at(j)] = weights[at(j + 1)] * (j + 1) as f64 / (n - j) as f64 * (q / p);
        }
        for j in mode..last {
            weights[at(j + 1)] = weights[at(j)] * (n - j) as f64 / (j + 1) as f64 * (p / q);
        }
        let total = weights.iter().sum();
        BinomialWindow { first, weights, total }
    }

    /// P(X ≥ k).
    pub fn upper_tail(&self, k: u64) -> f64 {
        let from = k.saturating_sub(self.first).min(self.weights.len() as u64) as usize;
        self.weights[from..].iter().sum::<f64>() / self.total
    }

    /// The smallest k with P(X ≤ k) ≥ `probability` (n where none is smaller).
    pub fn smallest_with_cdf_at_least(&self, probability: f64) -> u64 {
        let mut cumulative = 0.0;
        for (offset, weight) in self.weights.iter().enumerate() {
            cumulative += weight;
            if cumulative / self.total >= probability {
                return self.first + offset as u64;
            }
        }
        self.first + self.weights.len() as u64 - 1
    }
}
#[cfg(test)]
mod tests {
    use super::*;

    /// Relative closeness.
    fn close(got: f64, want: f64, tolerance: f64) -> bool {
        (got - want).abs() <= tolerance * want.abs().max(1e-300)
    }

    #[test]
    fn clopper_pearson_has_the_known_values() {
        // Zero failures in 230 samples: the 90 % lower bound is 0.1^(1/230) = 0.99004.
        assert!((clopper_pearson_lower(230, 230, 0.90) - 0.990_039).abs() < 1e-6);
        // Reference values: the beta quantiles to 40 digits (mpmath bisection on I_x(a, b)).
        let cases = [
            (clopper_pearson_lower(95, 100, 0.95), 0.897_746_622_356_725_5),
            (clopper_pearson_lower(9990, 10_000, 0.95), 0.998_304_368_546_354_6),
            (clopper_pearson_lower(990_000, 1_000_000, 0.90), 0.989_871_283_065_782_9),
            // One and three failures in 10⁷ and 10⁸ samples (statrs's beta quantile hangs here).
            (clopper_pearson_lower(9_999_999, 10_000_000, 0.90), 0.999_999_611_028_039_2),
            (clopper_pearson_lower(99_999_997, 100_000_000, 0.95), 0.999_999_922_463_436_6),
            (clopper_pearson(3, 20, 0.95)[0], 0.032_070_937_185_463_71),
            (clopper_pearson(3, 20, 0.95)[1], 0.378_926_826_545_313_9),
        ];
        for (k, (got, want)) in cases.into_iter().enumerate() {
            assert!(close(got, want, 1e-9), "case {k}: {got} against {want}");
        }
        assert_eq!(clopper_pearson_lower(0, 10, 0.9), 0.0);
        assert_eq!(clopper_pearson(0, 10, 0.95)[0], 0.0);
        assert_eq!(clopper_pearson(10, 10, 0.95)[1], 1.0);
        assert!(close(clopper_pearson(10, 10, 0.95)[0], 0.025f64.powf(0.1), 1e-12));
    }

    #[test]
    fn wilks_counts_have_the_known_values() {
        assert_eq!(wilks_zero_failure_samples(0.99, 0.95), 299);
        assert_eq!(wilks_zero_failure_samples(0.95, 0.95), 59);
        assert_eq!(wilks_zero_failure_samples(0.99, 0.90), 230);
        assert_eq!(wilks_zero_failure_samples(0.999, 0.99), 4603);
        // n = samples_needed all meeting it is just enough: the bound reaches p; one fewer is not.
        for (p, c) in [(0.99, 0.95), (0.95, 0.95), (0.99, 0.9), (0.999, 0.99)] {
            let n = wilks_zero_failure_samples(p, c);
            assert!(clopper_pearson_lower(n, n, c) >= p && clopper_pearson_lower(n - 1, n - 1, c) < p, "p {p}, c {c}, n {n}");
        }
    }

    #[test]
    fn order_statistic_ranks_have_the_known_values() {
        // Exact binomial ranks (mpmath): the median of 1000 values lies in [x₍₄₆₉₎, x₍₅₃₂₎].
        assert_eq!(order_statistic_ranks(1000, 0.5, 0.95), [Some(469), Some(532)]);
        assert_eq!(order_statistic_ranks(1000, 0.99, 0.95), [Some(983), Some(997)]);
        assert_eq!(order_statistic_ranks(1_000_000, 0.99, 0.95), [Some(989_805), Some(990_196)]);
        // 24 values cannot bound the 99th percentile from above, nor the 1st from below.
        assert_eq!(order_statistic_ranks(24, 0.99, 0.95), [Some(23), None]);
        assert_eq!(order_statistic_ranks(24, 0.01, 0.95), [None, Some(2)]);
        assert_eq!(order_statistic_ranks(0, 0.5, 0.95), [None, None]);
        // 0.99^n ≤ 0.025 from n = 368 on: then x₍ₙ₎ bounds p99 from above.
        assert_eq!(order_statistic_ranks(367, 0.99, 0.95)[1], None);
        assert_eq!(order_statistic_ranks(368, 0.99, 0.95)[1], Some(368));
        let sorted: Vec<f64> = (1..=24).map(f64::from).collect();
        assert_eq!(percentile_interval(&sorted, 0.99, 0.95), [Some(23.0), None]);
    }

    #[test]
    fn the_t_interval_uses_the_t_quantile() {
        // t_{0.975, 9} = 2.262157 (tables); t_{0.975, ∞} → 1.959964.
        assert!((t_quantile(9, 0.95) - 2.262_157_162_740_991).abs() < 1e-9);
        let large = t_quantile(1_000_000, 0.95);
        assert!((large - 1.959_966_4).abs() < 1e-6, "{large}");
        let [low, high] = mean_interval(10.0, 2.0, 10, 0.95);
        assert!((high - 10.0 - 2.262_157_162_740_991 * 2.0 / 10f64.sqrt()).abs() < 1e-9 && (10.0 - low - (high - 10.0)).abs() < 1e-12);
    }
}
