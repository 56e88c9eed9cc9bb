//! The confidence intervals of `summary.json` cover what they claim: synthetic outcomes with
//! a known distribution, drawn many times from a seeded stream, and the number of draws whose
//! interval holds the true value compared with the coverage the method promises (computed
//! here, independently, from the binomial probabilities), within four binomial standard
//! deviations.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Exp1, StandardNormal};
use skyfleet::montecarlo::intervals::{Intervals, clopper_pearson, clopper_pearson_lower, order_statistic_ranks};
use skyfleet::montecarlo::stats::Statistics;

/// Replications of each experiment.
const REPLICATIONS: usize = 2000;
/// Samples per replication.
const SAMPLES: usize = 40;

/// Binomial(n, p) probabilities 0..=n, by the product formula.
fn binomial_pmf(n: usize, p: f64) -> Vec<f64> {
    (0..=n)
        .map(|k| {
            let choose: f64 = (0..k).map(|j| (n - j) as f64 / (j + 1) as f64).product();
            choose * p.powi(k as i32) * (1.0 - p).powi((n - k) as i32)
        })
        .collect()
}

/// Asserts `covered` of [`REPLICATIONS`] is within 4 binomial standard deviations of the
/// expected coverage.
fn assert_coverage(covered: usize, expected: f64, what: &str) {
    let mean = expected * REPLICATIONS as f64;
    let sd = (REPLICATIONS as f64 * expected * (1.0 - expected)).sqrt();
    assert!((covered as f64 - mean).abs() <= 4.0 * sd.max(0.5), "{what}: covered {covered} of {REPLICATIONS}, expected {mean:.1} ± {sd:.1}");
}

fn draws(stream: &mut ChaCha8Rng, pick: impl Fn(&mut ChaCha8Rng) -> f64) -> Vec<f64> {
    (0..SAMPLES).map(|_| pick(stream)).collect()
}

#[test]
fn the_mean_interval_covers_a_normal_mean_95_percent_of_the_time() {
    let mut stream = ChaCha8Rng::seed_from_u64(20);
    let covered = (0..REPLICATIONS)
        .filter(|_| {
            let values = draws(&mut stream, |s| 5.0 + 2.0 * s.sample::<f64, _>(StandardNormal));
            let [low, high] = Intervals::of(&values, &Statistics::of(&values), 0.95).mean.unwrap();
            low <= 5.0 && 5.0 <= high
        })
        .count();
    // Student's t is exact for normal samples.
    assert_coverage(covered, 0.95, "mean of N(5, 2²)");
}

#[test]
fn percentile_intervals_cover_the_quantiles_of_a_skewed_outcome_as_the_binomial_says() {
    // Exponential(1): ξ_p = −ln(1 − p). The order-statistic interval [x₍ₗ₎, x₍ᵤ₎] holds ξ_p
    // exactly when l ≤ #{x < ξ_p} < u, probability Σ_{l ≤ k < u} B(k; n, p).
    for (fraction, pick) in [(0.5f64, 2usize), (0.05, 1), (0.95, 3)] {
        let truth = -(1.0 - fraction).ln();
        let [low, high] = order_statistic_ranks(SAMPLES as u64, fraction, 0.95);
        let (low, high) = (low.unwrap_or(0) as usize, high.map_or(SAMPLES + 1, |h| h as usize));
        let expected: f64 = binomial_pmf(SAMPLES, fraction)[low..high.min(SAMPLES + 1)].iter().sum();
        assert!(expected >= 0.95, "the method promises at least 95 %: {expected}");
        let mut stream = ChaCha8Rng::seed_from_u64(21 + pick as u64);
        let covered = (0..REPLICATIONS)
            .filter(|_| {
                let values = draws(&mut stream, |s| s.sample::<f64, _>(Exp1));
                let intervals = Intervals::of(&values, &Statistics::of(&values), 0.95);
                let [a, b] = [intervals.p5, intervals.p50, intervals.p95][pick - 1];
                a.is_none_or(|a| a <= truth) && b.is_none_or(|b| truth <= b)
            })
            .count();
        assert_coverage(covered, expected, &format!("p{} of Exp(1) (ranks {low}, {high})", 100.0 * fraction));
    }
}

#[test]
fn clopper_pearson_intervals_and_bounds_cover_an_event_probability_as_the_binomial_says() {
    // An event of probability 0.2231 (Exp(1) above 1.5) and one of 0.9 (a requirement).
    for (probability, seed) in [((-1.5f64).exp(), 30u64), (0.9, 31)] {
        let pmf = binomial_pmf(SAMPLES, probability);
        let n = SAMPLES as u64;
        let two_sided: f64 = (0..=n).filter(|&k| {
            let [a, b] = clopper_pearson(k, n, 0.95);
            a <= probability && probability <= b
        }).map(|k| pmf[k as usize]).sum();
        let one_sided: f64 = (0..=n).filter(|&k| clopper_pearson_lower(k, n, 0.90) <= probability).map(|k| pmf[k as usize]).sum();
        assert!(two_sided >= 0.95 && one_sided >= 0.90, "exact methods are conservative: {two_sided}, {one_sided}");
        let mut stream = ChaCha8Rng::seed_from_u64(seed);
        let (mut covered_two, mut covered_one) = (0, 0);
        for _ in 0..REPLICATIONS {
            let k = (0..SAMPLES).filter(|_| stream.random::<f64>() < probability).count() as u64;
            let [a, b] = clopper_pearson(k, n, 0.95);
            covered_two += usize::from(a <= probability && probability <= b);
            covered_one += usize::from(clopper_pearson_lower(k, n, 0.90) <= probability);
        }
        assert_coverage(covered_two, two_sided, &format!("two-sided 95 % interval of p = {probability:.4}"));
        assert_coverage(covered_one, one_sided, &format!("one-sided 90 % lower bound of p = {probability:.4}"));
    }
}
