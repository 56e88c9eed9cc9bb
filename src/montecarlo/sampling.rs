//! Sampling plans: where in the unit cube each sample's point lies before the Gaussian copula
//! and the marginals turn it into dispersed values (`[monte_carlo] sampling`).
//!
//! - `random` (the default): independent standard normals from the ChaCha8 stream
//!   (seed, i) (see [`super::dispersion`]); this module is not involved.
//! - `sobol`: the Owen-scrambled Sobol sequence of Burley ("Practical Hash-based Owen
//!   Scrambling", JCGT 2020) from the `sobol_burley` crate. Dispersion j of sample i is
//!   coordinate j of point i mod 2¹⁶ of the sequence scrambled by a 32-bit seed drawn from
//!   the ChaCha8 stream (seed, 2⁶² + ⌊i/2¹⁶⌋): a function of (seed, i) alone. The crate's
//!   sequences are 2¹⁶ points long, so every further 2¹⁶ samples are a new, independently
//!   scrambled copy (a randomised-QMC replicate). At most [`SOBOL_MAX_DIMENSIONS`]
//!   dispersions.
//! - `latin_hypercube`: McKay, Beckman & Conover (1979): in dimension j, sample i lies in
//!   stratum π_j(i) of the N equal strata of (0, 1), u = (π_j(i) + v)/N, with v uniform in
//!   (0, 1) from the sample's own stream (seed, i) and π_j a permutation of 0..N keyed by
//!   the ChaCha8 stream (seed, 2⁶³ + N). π_j(i) is computed on its own (Kensler's
//!   random-access permutation), so a shard never builds the whole design.
//!
//! Both give u strictly inside (0, 1); z = Φ⁻¹(u) then goes through the same Cholesky factor
//! and marginals as the random plan's normals.

use rand::{Rng, RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// `[monte_carlo] sampling`.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum SamplingPlan {
    /// Independent draws (the ChaCha8 stream of each sample).
    #[default]
    Random,
    /// Owen-scrambled Sobol points.
    Sobol,
    /// Latin hypercube: one sample per 1/N stratum of every dimension.
    LatinHypercube,
}

impl SamplingPlan {
    pub const NAMES: &'static str = "random, sobol, latin_hypercube";

    /// The plan's name in scenes and summaries.
    pub fn name(self) -> &'static str {
        match self {
            SamplingPlan::Random => "random",
            SamplingPlan::Sobol => "sobol",
            SamplingPlan::LatinHypercube => "latin_hypercube",
        }
    }

    /// Parses a plan's name (`--sampling`).
    pub fn parse(text: &str) -> Result<Self, String> {
        [SamplingPlan::Random, SamplingPlan::Sobol, SamplingPlan::LatinHypercube]
            .into_iter()
            .find(|plan| plan.name() == text)
            .ok_or_else(|| format!("sampling `{text}` is not a sampling plan ({})", Self::NAMES))
    }

    /// Checks that the plan can give `dimensions` coordinates per sample.
    pub fn check_dimensions(self, dimensions: usize) -> Result<(), String> {
        match self {
            SamplingPlan::Sobol if dimensions > SOBOL_MAX_DIMENSIONS => Err(format!(
                "supports at most {SOBOL_MAX_DIMENSIONS} dispersions (one Sobol dimension each); this study has {dimensions}: use latin_hypercube or random"
            )),
            _ => Ok(()),
        }
    }
}

/// Dimensions of the Sobol sequence (`sobol_burley`'s Joe–Kuo direction numbers).
pub const SOBOL_MAX_DIMENSIONS: usize = sobol_burley::NUM_DIMENSIONS as usize;

/// Points of one scrambled Sobol sequence (`sobol_burley`'s sequence length).
pub const SOBOL_BLOCK: u64 = 1 << 16;

/// ChaCha8 stream of the scramble seed of Sobol block b: 2⁶² + b (sample streams are 0..N).
const SOBOL_STREAM: u64 = 1 << 62;

/// ChaCha8 stream of the Latin hypercube permutations of an N-sample study: 2⁶³ + N.
const LATIN_HYPERCUBE_STREAM: u64 = 1 << 63;

/// Half a step of the crate's f32 output (multiples of 2⁻²³): the centre of its cell.
const SOBOL_HALF_CELL: f64 = 1.0 / (1u64 << 24) as f64;

/// Coordinates of sample `index` in (0, 1), one per dimension, of the Sobol plan.
pub fn sobol_point(seed: u64, index: u64, dimensions: usize) -> Vec<f64> {
    let mut stream = ChaCha8Rng::seed_from_u64(seed);
    stream.set_stream(SOBOL_STREAM + index / SOBOL_BLOCK);
    let scramble = stream.next_u32();
    let within = (index % SOBOL_BLOCK) as u32;
    (0..dimensions as u32).map(|j| f64::from(sobol_burley::sample(within, j, scramble)) + SOBOL_HALF_CELL).collect()
}

/// Coordinates of sample `index` in (0, 1), one per dimension, of the Latin hypercube of
/// `samples` points: u_j = (π_j(index) + v_j)/samples.
pub fn latin_hypercube_point(seed: u64, samples: u64, index: u64, dimensions: usize) -> Vec<f64> {
    let mut keys = ChaCha8Rng::seed_from_u64(seed);
    keys.set_stream(LATIN_HYPERCUBE_STREAM + samples);
    let mut jitter = ChaCha8Rng::seed_from_u64(seed);
    jitter.set_stream(index);
    let strata = samples as u32;
    (0..dimensions)
        .map(|_| {
            let stratum = permute(index as u32, strata, keys.next_u32());
            // v in (0, 1): the centre of a 2⁻⁵³ cell, never 0.
            let v = ((jitter.random::<u64>() >> 11) as f64 + 0.5) / (1u64 << 53) as f64;
            ((f64::from(stratum) + v) / samples as f64).min(1.0 - f64::EPSILON / 2.0)
        })
        .collect()
}

/// Element `index` of a pseudo-random permutation of 0..length (length ≥ 1) keyed by `key`:
/// Kensler's hash ("Correlated Multi-Jittered Sampling", Pixar Technical Memo 13-01, 2013),
/// a bijection on the smallest power of two ≥ length (each step is an odd multiply, an xor
/// with a constant or an xor-shift of the masked bits), cycle-walked until it falls inside
/// 0..length, then rotated by the key.
pub fn permute(index: u32, length: u32, key: u32) -> u32 {
    let mut mask = length.wrapping_sub(1);
    for shift in [1, 2, 4, 8, 16] {
        mask |= mask >> shift;
    }
    let mut i = index;
    loop {
        i ^= key;
        i = i.wrapping_mul(0xe170893d);
        i ^= key >> 16;
        i ^= (i & mask) >> 4;
        i ^= key >> 8;
        i = i.wrapping_mul(0x0929eb3f);
        i ^= key >> 23;
        i ^= (i & mask) >> 1;
        i = i.wrapping_mul(1 | key >> 27);
        i = i.wrapping_mul(0x6935fa69);
        i ^= (i & mask) >> 11;
        i = i.wrapping_mul(0x74dcb303);
        i ^= (i & mask) >> 2;
        i = i.wrapping_mul(0x9e501cc3);
        i ^= (i & mask) >> 2;
        i = i.wrapping_mul(0xc860a3df);
        i &= mask;
        i ^= i >> 5;
        if i < length {
            return ((u64::from(i) + u64::from(key)) % u64::from(length)) as u32;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// True when every one of the n intervals [m/n, (m+1)/n) holds exactly one value.
    fn one_per_stratum(values: &[f64]) -> bool {
        let n = values.len();
        let mut seen = vec![false; n];
        for &u in values {
            assert!(u > 0.0 && u < 1.0, "{u} outside (0, 1)");
            let stratum = (u * n as f64).floor() as usize;
            if seen[stratum] {
                return false;
            }
            seen[stratum] = true;
        }
        true
    }

    fn column(points: &[Vec<f64>], j: usize) -> Vec<f64> {
        points.iter().map(|p| p[j]).collect()
    }

    #[test]
    fn every_1d_projection_of_2_to_the_k_sobol_points_has_one_point_per_interval() {
        for seed in [0, 1, 2027, u64::MAX] {
            for k in [0, 1, 4, 7, 10] {
                let n = 1u64 << k;
                // The first 2^k samples, and 2^k samples starting in the second block.
                for first in [0, SOBOL_BLOCK] {
                    let points: Vec<Vec<f64>> = (first..first + n).map(|i| sobol_point(seed, i, 6)).collect();
                    for j in 0..6 {
                        assert!(one_per_stratum(&column(&points, j)), "seed {seed}, 2^{k} points from {first}, dimension {j}");
                    }
                }
            }
        }
        // The last dimension the crate has is stratified too; another seed is another set.
        let last: Vec<f64> = (0..256).map(|i| sobol_point(5, i, SOBOL_MAX_DIMENSIONS)[SOBOL_MAX_DIMENSIONS - 1]).collect();
        assert!(one_per_stratum(&last));
        assert_ne!(sobol_point(5, 3, 2), sobol_point(6, 3, 2));
        assert_ne!(sobol_point(5, 3, 2), sobol_point(5, 3 + SOBOL_BLOCK, 2), "each block has its own scramble");
    }

    #[test]
    fn sobol_points_are_scrambled_not_in_index_order() {
        // The stratification test would pass for the points i/n in index order too: these are
        // scrambled, out of index order and different in each dimension.
        let points: Vec<Vec<f64>> = (0..16).map(|i| sobol_point(1, i, 2)).collect();
        assert_ne!(column(&points, 0), column(&points, 1));
        let sorted_in_index_order = column(&points, 0).windows(2).all(|w| w[0] < w[1]);
        assert!(!sorted_in_index_order);
    }

    #[test]
    fn every_1d_projection_of_a_latin_hypercube_has_one_point_per_stratum() {
        for seed in [0, 9, 2028] {
            for n in [1u64, 2, 3, 16, 100, 1024, 1000] {
                let points: Vec<Vec<f64>> = (0..n).map(|i| latin_hypercube_point(seed, n, i, 5)).collect();
                for j in 0..5 {
                    assert!(one_per_stratum(&column(&points, j)), "seed {seed}, {n} points, dimension {j}");
                }
            }
        }
        // The design depends on (seed, samples): another size is another permutation.
        assert_ne!(latin_hypercube_point(3, 64, 5, 3), latin_hypercube_point(3, 65, 5, 3));
        assert_eq!(latin_hypercube_point(3, 64, 5, 3), latin_hypercube_point(3, 64, 5, 3));
    }

    #[test]
    fn permute_is_a_permutation_for_awkward_lengths() {
        for length in [1u32, 2, 3, 5, 17, 1000, 4097] {
            for key in [0, 1, 0xdead_beef] {
                let mut image: Vec<u32> = (0..length).map(|i| permute(i, length, key)).collect();
                image.sort_unstable();
                assert_eq!(image, (0..length).collect::<Vec<_>>(), "length {length}, key {key}");
            }
        }
        assert_ne!((0..8).map(|i| permute(i, 8, 1)).collect::<Vec<_>>(), (0..8).map(|i| permute(i, 8, 2)).collect::<Vec<_>>());
    }

    #[test]
    fn plans_parse_and_check_their_dimensions() {
        assert_eq!(SamplingPlan::parse("latin_hypercube"), Ok(SamplingPlan::LatinHypercube));
        assert!(SamplingPlan::parse("halton").unwrap_err().contains("random, sobol, latin_hypercube"));
        assert!(SamplingPlan::Sobol.check_dimensions(256).is_ok());
        assert!(SamplingPlan::Sobol.check_dimensions(257).unwrap_err().contains("at most 256"));
        assert!(SamplingPlan::LatinHypercube.check_dimensions(10_000).is_ok());
    }
}
