//! Dispersions: distributions, the per-sample random streams and the Gaussian copula that
//! correlates them.
//!
//! Every dispersion j of sample i is one standard normal z_j drawn, in declaration order, from
//! the ChaCha8 stream `(master seed, i)` (`seed_from_u64(seed)` then `set_stream(i)`): a
//! sample's draw depends on nothing but the seed, its index and the scene, never on threads,
//! shards or which other samples are flown. Correlated normals are `L z` with `L` the Cholesky
//! factor of the declared correlation matrix; each z is then mapped to its distribution
//! exactly (normal, log-normal) or through u = Φ(z) and the inverse CDF (truncated normal,
//! uniform, choice): a Gaussian copula. With `sampling = "sobol"` or `"latin_hypercube"` the
//! z_j are Φ⁻¹(u_j) of the plan's point u in (0, 1)ᵈ instead ([`super::sampling`]), fed
//! through the same factor and marginals.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::normal_quantile::normal_quantile;
use super::sampling::{self, SamplingPlan};
use super::standard_normal::standard_normal;
// The maths seam's, not the platform's: the same bits on every machine (normal_quantile.rs).
use crate::maths::{exp, ln};

/// A distribution of one dispersed value, in the scene's units.
#[derive(Clone, Debug, PartialEq)]
pub enum Distribution {
    Normal { mean: f64, std: f64 },
    /// Normal (mean, std) restricted to [min, max], by inverse CDF; `cdf_*` = Φ((bound − mean)/std).
    TruncatedNormal { mean: f64, std: f64, min: f64, max: f64, cdf_min: f64, cdf_max: f64 },
    Uniform { min: f64, max: f64 },
    /// exp(μ + σ z), with μ, σ of the logarithm.
    LogNormal { mu: f64, sigma: f64 },
    /// `values[k]` for the first k whose cumulative weight exceeds u.
    Choice { values: Vec<f64>, cumulative: Vec<f64> },
}

impl Distribution {
    /// A truncated normal on [min, max].
    pub fn truncated_normal(mean: f64, std: f64, min: f64, max: f64) -> Self {
        Distribution::TruncatedNormal {
            mean,
            std,
            min,
            max,
            cdf_min: normal_cdf((min - mean) / std),
            cdf_max: normal_cdf((max - mean) / std),
        }
    }

    /// A log-normal with the given mean and standard deviation of the value itself:
    /// σ² = ln(1 + s²/m²), μ = ln m − σ²/2.
    pub fn log_normal(mean: f64, std: f64) -> Self {
        let sigma2 = ln(1.0 + (std / mean).powi(2));
        Distribution::LogNormal { mu: ln(mean) - 0.5 * sigma2, sigma: sigma2.sqrt() }
    }

    /// A discrete choice; weights default to equal.
    pub fn choice(values: Vec<f64>, weights: Option<&[f64]>) -> Self {
        let weights: Vec<f64> = weights.map_or_else(|| vec![1.0; values.len()], <[f64]>::to_vec);
        let total: f64 = weights.iter().sum();
        let mut running = 0.0;
        let cumulative = weights.iter().map(|w| {
            running += w;
            running / total
        });
        Distribution::Choice { cumulative: cumulative.collect(), values }
    }

    /// The value for a standard normal variate z.
    pub fn from_standard_normal(&self, z: f64) -> f64 {
        match self {
            Distribution::Normal { mean, std } => mean + std * z,
            Distribution::TruncatedNormal { mean, std, min, max, cdf_min, cdf_max } => {
                let u = cdf_min + normal_cdf(z) * (cdf_max - cdf_min);
                // Clamped: rounding must not step outside the bounds the scene validates.
                (mean + std * normal_quantile(u.clamp(f64::MIN_POSITIVE, 1.0 - f64::EPSILON / 2.0))).clamp(*min, *max)
            }
            Distribution::Uniform { min, max } => (min + normal_cdf(z) * (max - min)).clamp(*min, *max),
            Distribution::LogNormal { mu, sigma } => exp(mu + sigma * z),
            Distribution::Choice { values, cumulative } => {
                let u = normal_cdf(z);
                let k = cumulative.iter().position(|&c| u < c).unwrap_or(values.len() - 1);
                values[k]
            }
        }
    }
}

/// Standard normal CDF Φ(z) = erfc(−z/√2)/2.
pub fn normal_cdf(z: f64) -> f64 {
    0.5 * libm::erfc(-z / std::f64::consts::SQRT_2)
}

/// Draws every dispersion's value for one sample.
#[derive(Clone, Debug)]
pub struct Sampler {
    pub seed: u64,
    pub distributions: Vec<Distribution>,
    /// Lower Cholesky factor of the correlation matrix (row-major), when any is declared.
    pub cholesky: Option<Vec<Vec<f64>>>,
    /// Where each sample's point comes from (`random`: the ChaCha8 normals).
    pub plan: SamplingPlan,
    /// Samples of the whole study (a Latin hypercube's strata).
    pub samples: u64,
}

impl Sampler {
    /// The standard normals of sample `index`, correlated: drawn (random plan) or
    /// z = Φ⁻¹(u) of the plan's point u in (0, 1)ᵈ.
    pub fn normals(&self, index: u64) -> Vec<f64> {
        let dimensions = self.distributions.len();
        let z: Vec<f64> = match self.plan {
            SamplingPlan::Random => {
                let mut stream = ChaCha8Rng::seed_from_u64(self.seed);
                stream.set_stream(index);
                (0..dimensions).map(|_| standard_normal(&mut stream)).collect()
            }
            SamplingPlan::Sobol => sampling::sobol_point(self.seed, index, dimensions).into_iter().map(normal_quantile).collect(),
            SamplingPlan::LatinHypercube => sampling::latin_hypercube_point(self.seed, self.samples, index, dimensions).into_iter().map(normal_quantile).collect(),
        };
        match &self.cholesky {
            Some(lower) => lower.iter().map(|row| row.iter().zip(&z).map(|(l, z)| l * z).sum()).collect(),
            None => z,
        }
    }

    /// The dispersed values of sample `index`, in declaration order.
    pub fn draw(&self, index: u64) -> Vec<f64> {
        self.normals(index).iter().zip(&self.distributions).map(|(&z, d)| d.from_standard_normal(z)).collect()
    }
}

/// Smallest pivot L_ii² accepted: a correlation matrix closer to singular is refused (its
/// factor would amplify rounding into the samples).
const MIN_PIVOT: f64 = 1e-12;

/// Lower Cholesky factor L (row-major, L Lᵀ = matrix) of a symmetric matrix, by nalgebra's
/// factorisation of its lower triangle; `None` if it is not positive definite (or any pivot
/// L_ii² is at most [`MIN_PIVOT`]).
pub fn cholesky(matrix: &[Vec<f64>]) -> Option<Vec<Vec<f64>>> {
    let n = matrix.len();
    let lower = nalgebra::Cholesky::new(nalgebra::DMatrix::from_fn(n, n, |i, j| matrix[i][j]))?.unpack();
    // `!(… > …)` also refuses a NaN pivot.
    if (0..n).any(|i| !(lower[(i, i)] * lower[(i, i)] > MIN_PIVOT)) {
        return None;
    }
    Some((0..n).map(|i| (0..n).map(|j| lower[(i, j)]).collect()).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantile_inverts_the_cdf() {
        for &u in &[1e-12, 1e-6, 0.01, 0.02425, 0.1, 0.5, 0.7, 0.975, 0.999999] {
            let z = normal_quantile(u);
            assert!((normal_cdf(z) - u).abs() <= 1e-14 * u.max(1e-3), "u {u}: Φ(Φ⁻¹(u)) = {}", normal_cdf(z));
        }
    }

    #[test]
    fn quantile_is_within_four_ulp_of_the_exact_value() {
        // Exact values √2 erf⁻¹(2u − 1) to 50 digits (mpmath), rounded to f64.
        let exact = [
            (1e-15, -7.941345326170997),
            (1e-10, -6.361340902404057),
            (0.001, -3.0902323061678136),
            (0.3, -0.5244005127080408),
            (0.975, 1.9599639845400538),
            (0.999999, 4.753424308817087),
        ];
        for (u, want) in exact {
            let got = normal_quantile(u);
            assert!((got - want).abs() <= 4.0 * f64::EPSILON * want.abs(), "Φ⁻¹({u}) = {got:?}, exact {want:?}");
        }
        assert_eq!(normal_quantile(0.5), 0.0);
    }

    #[test]
    fn truncated_normal_stays_inside_its_bounds() {
        let d = Distribution::truncated_normal(0.0, 1.0, -0.5, 2.0);
        for z in [-40.0, -8.0, -1.0, 0.0, 1.0, 8.0, 40.0] {
            let x = d.from_standard_normal(z);
            assert!((-0.5..=2.0).contains(&x), "{z} → {x}");
        }
    }

    #[test]
    fn cholesky_reproduces_the_matrix_and_rejects_indefinite_ones() {
        let m = vec![vec![1.0, 0.6], vec![0.6, 1.0]];
        let l = cholesky(&m).unwrap();
        assert_eq!(l[0][1], 0.0, "lower triangular");
        assert!((l[1][0] - 0.6).abs() < 1e-15 && (l[1][1] - 0.8).abs() < 1e-15, "{l:?}");
        let m3 = vec![vec![1.0, 0.5, -0.3], vec![0.5, 1.0, 0.2], vec![-0.3, 0.2, 1.0]];
        let l3 = cholesky(&m3).unwrap();
        for i in 0..3 {
            for j in 0..3 {
                let product: f64 = (0..3).map(|k| l3[i][k] * l3[j][k]).sum();
                assert!((product - m3[i][j]).abs() < 1e-15, "(L Lᵀ)[{i}][{j}] = {product}, matrix {}", m3[i][j]);
            }
        }
        assert!(cholesky(&[vec![1.0, 1.2], vec![1.2, 1.0]]).is_none(), "indefinite");
        assert!(cholesky(&[vec![1.0, 1.0], vec![1.0, 1.0]]).is_none(), "singular");
        assert!(cholesky(&[vec![1.0, 1.0 - 1e-14], vec![1.0 - 1e-14, 1.0]]).is_none(), "pivot 2e-14 below 1e-12");
        assert!(cholesky(&[vec![1.0, f64::NAN], vec![f64::NAN, 1.0]]).is_none(), "NaN");
    }

    #[test]
    fn choice_follows_its_weights() {
        let d = Distribution::choice(vec![1.0, 2.0], Some(&[1.0, 3.0]));
        assert_eq!(d.from_standard_normal(normal_quantile(0.2)), 1.0);
        assert_eq!(d.from_standard_normal(normal_quantile(0.3)), 2.0);
    }
}
