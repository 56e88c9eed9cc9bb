//! Requirements (`[[monte_carlo.requirement]]`): "the outcome stays within [min, max] with
//! probability p, shown at confidence c", judged from the samples.
//!
//! A sample meets the requirement when its outcome has a value (NaN: the event never
//! happened, the sample was not flown) and min ≤ value ≤ max. With k of n samples meeting
//! it, the estimated probability is k/n and the claim holds at confidence c when the exact
//! one-sided Clopper–Pearson lower bound Beta⁻¹(1 − c; k, n − k + 1) is at least p. Wilks'
//! ⌈ln(1 − c)/ln p⌉ is the sample count a zero-failure demonstration needs.

use serde::{Deserialize, Serialize};

use super::intervals::{clopper_pearson_lower, wilks_zero_failure_samples};
use crate::model::aircraft::Range;

/// `[[monte_carlo.requirement]]`, as written in the scene.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RequirementSpec {
    /// What the requirement says, in words (reports and plots).
    pub name: String,
    /// The outcome column it is about.
    pub outcome: String,
    /// Smallest allowed value (inclusive).
    #[serde(default)]
    pub min: Option<f64>,
    /// Largest allowed value (inclusive).
    #[serde(default)]
    pub max: Option<f64>,
    /// Fraction of samples that must meet it.
    pub probability: f64,
    /// One-sided confidence of the claim.
    pub confidence: f64,
}

/// Allowed range of `probability` and `confidence`.
const FRACTION: Range = Range::open(0.0, 1.0, "");

impl RequirementSpec {
    /// Checks the requirement against the study's outcome names; the error names the key
    /// (relative to the requirement) and what is allowed.
    pub fn check(&self, outcomes: &[String], at: &str) -> Result<(), (&'static str, String)> {
        if self.name.trim().is_empty() {
            return Err(("name", format!("{at}.name must say what the requirement is (a non-empty text)")));
        }
        if !outcomes.contains(&self.outcome) {
            let hint = crate::scene::error::nearest(&self.outcome, outcomes.iter().map(String::as_str))
                .map_or_else(|| format!("this study's outcomes: {}", outcomes.join(", ")), |n| format!("did you mean `{n}`?"));
            return Err(("outcome", format!("{at}.outcome: `{}` is not an outcome of this study; {hint}", self.outcome)));
        }
        for (key, value) in [("min", self.min), ("max", self.max)] {
            if let Some(value) = value.filter(|v| !v.is_finite()) {
                return Err((key, format!("{at}.{key} = {value} must be a finite number")));
            }
        }
        match (self.min, self.max) {
            (None, None) => return Err(("outcome", format!("{at}: give `min`, `max` or both (the allowed values of `{}`)", self.outcome))),
            (Some(min), Some(max)) if min >= max => return Err(("max", format!("{at}.max = {max} must be greater than min = {min}"))),
            _ => {}
        }
        for (key, value) in [("probability", self.probability), ("confidence", self.confidence)] {
            if !FRACTION.contains(value) {
                let hint = if value > 1.0 && value < 100.0 { format!("; give a fraction ({} for {value} %)", value / 100.0) } else { String::new() };
                return Err((key, format!("{at}.{key} = {value} is outside the allowed range {FRACTION}{hint}")));
            }
        }
        Ok(())
    }

    /// True when `value` meets the requirement (NaN never does).
    pub fn is_met_by(&self, value: f64) -> bool {
        !value.is_nan() && self.min.is_none_or(|min| value >= min) && self.max.is_none_or(|max| value <= max)
    }

    /// The verdict from the outcome's values, one per sample.
    pub fn evaluate(&self, values: &[f64]) -> RequirementResult {
        let met = values.iter().filter(|&&v| self.is_met_by(v)).count() as u64;
        let samples = values.len() as u64;
        let lower_bound = clopper_pearson_lower(met, samples, self.confidence);
        RequirementResult {
            name: self.name.clone(),
            outcome: self.outcome.clone(),
            min: self.min,
            max: self.max,
            required_probability: self.probability,
            confidence: self.confidence,
            met,
            samples,
            probability: if samples == 0 { f64::NAN } else { met as f64 / samples as f64 },
            lower_bound,
            pass: lower_bound >= self.probability,
            samples_needed: wilks_zero_failure_samples(self.probability, self.confidence),
        }
    }
}

/// A requirement's verdict (`summary.json` `"requirements"`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RequirementResult {
    pub name: String,
    pub outcome: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max: Option<f64>,
    /// The probability the requirement asks for.
    pub required_probability: f64,
    /// The one-sided confidence it asks for.
    pub confidence: f64,
    /// Samples that met it.
    pub met: u64,
    /// Samples judged (every row: a sample not flown fails).
    pub samples: u64,
    /// Estimated probability met/samples.
    pub probability: f64,
    /// One-sided Clopper–Pearson lower bound of the probability at `confidence`.
    pub lower_bound: f64,
    /// lower_bound ≥ required_probability.
    pub pass: bool,
    /// Samples a zero-failure demonstration needs (Wilks): ⌈ln(1 − c)/ln p⌉.
    pub samples_needed: u64,
}

impl RequirementResult {
    /// The allowed values as text: `≤ 400`, `≥ 1`, `in [1, 2]`.
    pub fn bounds(&self) -> String {
        match (self.min, self.max) {
            (Some(min), Some(max)) => format!("in [{min}, {max}]"),
            (Some(min), None) => format!("≥ {min}"),
            (None, Some(max)) => format!("≤ {max}"),
            (None, None) => String::new(),
        }
    }
}

/// The requirements' lines of the summary text.
pub fn requirements_table(results: &[RequirementResult]) -> String {
    let mut out = String::new();
    if results.is_empty() {
        return out;
    }
    out.push_str("requirements:\n");
    for r in results {
        out.push_str(&format!(
            "  {}  {}: {} {} in {} of {} samples (p̂ = {:.4}); {:.0} % lower bound {:.5} {} {}; a zero-failure demonstration needs {} samples\n",
            if r.pass { "PASS" } else { "FAIL" },
            r.name,
            r.outcome,
            r.bounds(),
            r.met,
            r.samples,
            r.probability,
            100.0 * r.confidence,
            r.lower_bound,
            if r.pass { "≥" } else { "<" },
            r.required_probability,
            r.samples_needed,
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn requirement(min: Option<f64>, max: Option<f64>, probability: f64, confidence: f64) -> RequirementSpec {
        RequirementSpec { name: "r".into(), outcome: "t_s".into(), min, max, probability, confidence }
    }

    #[test]
    fn nan_and_out_of_bounds_values_fail_bounds_are_inclusive() {
        let r = requirement(Some(1.0), Some(2.0), 0.9, 0.9);
        assert_eq!([0.5, 1.0, 1.5, 2.0, 2.5, f64::NAN].map(|v| r.is_met_by(v)), [false, true, true, true, false, false]);
        let below = requirement(None, Some(400.0), 0.9, 0.9);
        assert!(below.is_met_by(-1e300) && !below.is_met_by(f64::NAN) && !below.is_met_by(400.000_001));
    }

    #[test]
    fn zero_failures_in_230_samples_show_99_percent_at_90_percent_confidence() {
        let r = requirement(None, Some(400.0), 0.99, 0.90);
        let verdict = r.evaluate(&vec![300.0; 230]);
        assert_eq!((verdict.met, verdict.samples, verdict.probability), (230, 230, 1.0));
        assert!((verdict.lower_bound - 0.1f64.powf(1.0 / 230.0)).abs() < 1e-15 && (verdict.lower_bound - 0.990039).abs() < 1e-6, "{verdict:?}");
        assert!(verdict.pass);
        assert_eq!(verdict.samples_needed, 230, "ln 0.1/ln 0.99 = 229.1");
        // One NaN (a sample that never landed) among them: 229 of 230, no longer shown.
        let mut values = vec![300.0; 230];
        values[17] = f64::NAN;
        let verdict = r.evaluate(&values);
        assert_eq!(verdict.met, 229);
        assert!(!verdict.pass && verdict.lower_bound < 0.99, "{verdict:?}");
    }

    #[test]
    fn checks_name_the_key_and_the_allowed_range() {
        let outcomes = vec!["t_s".to_string(), "range_m".to_string()];
        let at = "monte_carlo.requirement[0]";
        assert_eq!(requirement(None, Some(1.0), 0.9, 0.9).check(&outcomes, at), Ok(()));
        let (key, message) = requirement(None, Some(1.0), 1.0, 0.9).check(&outcomes, at).unwrap_err();
        assert_eq!((key, message.as_str()), ("probability", "monte_carlo.requirement[0].probability = 1 is outside the allowed range (0, 1)"));
        let (key, message) = requirement(None, Some(1.0), 0.9, 0.0).check(&outcomes, at).unwrap_err();
        assert_eq!((key, message.as_str()), ("confidence", "monte_carlo.requirement[0].confidence = 0 is outside the allowed range (0, 1)"));
        assert_eq!(requirement(None, None, 0.9, 0.9).check(&outcomes, at).unwrap_err().0, "outcome");
        assert_eq!(requirement(Some(2.0), Some(1.0), 0.9, 0.9).check(&outcomes, at).unwrap_err().0, "max");
        let mut unknown = requirement(None, Some(1.0), 0.9, 0.9);
        unknown.outcome = "range".into();
        let (key, message) = unknown.check(&outcomes, at).unwrap_err();
        assert!(key == "outcome" && message.contains("did you mean `range_m`?"), "{message}");
    }
}
