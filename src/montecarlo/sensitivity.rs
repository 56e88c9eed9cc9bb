//! Sensitivity: which dispersed input drives an outcome, by Spearman's rank correlation
//! ρ_s = the Pearson correlation of the ranks (average ranks for ties), over the samples
//! where both have a value. Monotonic effects of any shape count fully; ρ_s is not changed
//! by the marginals the inputs were mapped through.

use serde::Serialize;

/// One input's rank correlation with an outcome.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct InputEffect {
    pub input: String,
    /// Spearman's ρ; `None` with fewer than 3 pairs or a constant column.
    pub spearman: Option<f64>,
}

/// The inputs ranked by |ρ_s| for one outcome (`summary.json` `"sensitivity"`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Sensitivity {
    pub outcome: String,
    /// Largest |ρ_s| first; ties and `None` keep the declaration order (`None` last).
    pub inputs: Vec<InputEffect>,
}

impl Sensitivity {
    /// The ranking of `inputs` (name, values) against one outcome's values, all in sample order.
    pub fn rank(outcome: &str, outcome_values: &[f64], inputs: &[(&str, Vec<f64>)]) -> Self {
        let mut effects: Vec<InputEffect> =
            inputs.iter().map(|(name, values)| InputEffect { input: name.to_string(), spearman: spearman(values, outcome_values) }).collect();
        effects.sort_by(|a, b| magnitude(b).total_cmp(&magnitude(a)));
        Sensitivity { outcome: outcome.to_string(), inputs: effects }
    }
}

fn magnitude(effect: &InputEffect) -> f64 {
    effect.spearman.map_or(-1.0, f64::abs)
}

/// Spearman's rank correlation of the pairs (x_i, y_i) where both are finite.
pub fn spearman(x: &[f64], y: &[f64]) -> Option<f64> {
    let (xs, ys): (Vec<f64>, Vec<f64>) = x.iter().zip(y).filter(|(a, b)| a.is_finite() && b.is_finite()).map(|(a, b)| (*a, *b)).unzip();
    if xs.len() < 3 {
        return None;
    }
    pearson(&ranks(&xs), &ranks(&ys))
}

/// 1-based ranks, tied values sharing the average of their ranks.
pub fn ranks(values: &[f64]) -> Vec<f64> {
    let mut order: Vec<usize> = (0..values.len()).collect();
    order.sort_by(|&a, &b| values[a].total_cmp(&values[b]));
    let mut ranks = vec![0.0; values.len()];
    let mut start = 0;
    while start < order.len() {
        let end = (start..order.len()).find(|&k| values[order[k]] != values[order[start]]).unwrap_or(order.len());
        let average = 0.5 * ((start + 1) + end) as f64;
        for &index in &order[start..end] {
            ranks[index] = average;
        }
        start = end;
    }
    ranks
}

/// Pearson's correlation Σ(x − x̄)(y − ȳ)/√(Σ(x − x̄)² Σ(y − ȳ)²); `None` if either is constant.
fn pearson(x: &[f64], y: &[f64]) -> Option<f64> {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in x.iter().zip(y) {
        sxy += (a - mx) * (b - my);
        sxx += (a - mx) * (a - mx);
        syy += (b - my) * (b - my);
    }
    (sxx > 0.0 && syy > 0.0).then(|| (sxy / (sxx * syy).sqrt()).clamp(-1.0, 1.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranks_average_ties() {
        assert_eq!(ranks(&[10.0, 30.0, 20.0, 30.0]), vec![1.0, 3.5, 2.0, 3.5]);
    }

    #[test]
    fn spearman_has_the_known_values() {
        // Any increasing function gives 1, any decreasing one −1.
        let x: Vec<f64> = (0..20).map(f64::from).collect();
        assert_eq!(spearman(&x, &x.iter().map(|v| v.powi(3) + 2.0).collect::<Vec<_>>()), Some(1.0));
        assert_eq!(spearman(&x, &x.iter().map(|v| (-v).exp()).collect::<Vec<_>>()), Some(-1.0));
        // Textbook case: ranks (1..5) against (2, 1, 4, 3, 5): Σd² = 4, ρ = 1 − 6·4/(5·24) = 0.8.
        let rho = spearman(&[1.0, 2.0, 3.0, 4.0, 5.0], &[20.0, 10.0, 40.0, 30.0, 50.0]).unwrap();
        assert!((rho - 0.8).abs() < 1e-15, "{rho}");
        // NaN pairs are left out; too few pairs or a constant column give None.
        assert_eq!(spearman(&[1.0, 2.0, f64::NAN, 3.0], &[1.0, 2.0, 5.0, 3.0]), Some(1.0));
        assert_eq!(spearman(&[1.0, 2.0], &[1.0, 2.0]), None);
        assert_eq!(spearman(&[1.0, 1.0, 1.0], &[1.0, 2.0, 3.0]), None);
    }

    #[test]
    fn the_ranking_puts_the_strongest_input_first() {
        let outcome: Vec<f64> = (0..10).map(|i| f64::from(i) * 2.0).collect();
        let weak = vec![3.0, 1.0, 2.0, 5.0, 4.0, 7.0, 6.0, 9.0, 10.0, 8.0];
        let strong: Vec<f64> = outcome.iter().map(|v| -v).collect();
        let ranking = Sensitivity::rank("y", &outcome, &[("weak", weak), ("constant", vec![1.0; 10]), ("strong", strong)]);
        let names: Vec<&str> = ranking.inputs.iter().map(|e| e.input.as_str()).collect();
        assert_eq!(names, ["strong", "weak", "constant"]);
        assert_eq!(ranking.inputs[0].spearman, Some(-1.0));
        assert_eq!(ranking.inputs[2].spearman, None);
    }
}
