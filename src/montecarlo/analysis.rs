//! What a study asks of its samples beyond the statistics: the sampling plan it was drawn
//! with, its requirements and its main outcomes (convergence and sensitivity). Checked from
//! the scene with located errors, written into `summary.json` and read back from a shard's
//! `summary.json`, so that `merge` judges and plots exactly what a single run does.

use serde::Deserialize;

use super::requirements::{RequirementResult, RequirementSpec};
use super::sampling::SamplingPlan;
use super::sensitivity::Sensitivity;
use super::spec::MonteCarloSection;
use crate::scene::KeyPath;

/// Main outcomes taken from the outcome columns when `main_outcomes` is not given.
pub const DEFAULT_MAIN_OUTCOMES: usize = 3;

/// The study's questions: how it was sampled, what it must show, what to plot.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Analysis {
    pub sampling: SamplingPlan,
    pub requirements: Vec<RequirementSpec>,
    /// Requirement outcomes first, then `main_outcomes` (default: the first three columns).
    pub main_outcomes: Vec<String>,
}

/// A located error: where in the scene, and the one-line message.
pub type Located = (KeyPath, String);

impl Analysis {
    /// Checks the section's sampling plan, requirements and main outcomes against the study's
    /// outcome columns and number of dispersions.
    pub fn resolve(section: &MonteCarloSection, outcome_names: &[String]) -> Result<Self, Located> {
        let root = KeyPath::root().key("monte_carlo");
        section.sampling.check_dimensions(section.dispersion.len()).map_err(|m| (root.key("sampling"), format!("monte_carlo.sampling = \"{}\" {m}", section.sampling.name())))?;
        for (k, requirement) in section.requirement.iter().enumerate() {
            let at = root.key("requirement").index(k);
            requirement.check(outcome_names, &at.to_string()).map_err(|(key, message)| (at.key(key), message))?;
            if section.requirement[..k].iter().any(|r| r.name == requirement.name) {
                return Err((at.key("name"), format!("{at}.name: requirement `{}` is named twice", requirement.name)));
            }
        }
        if let Some(main) = &section.main_outcomes {
            for (k, name) in main.iter().enumerate() {
                if !outcome_names.contains(name) {
                    let at = root.key("main_outcomes").index(k);
                    let hint = crate::scene::error::nearest(name, outcome_names.iter().map(String::as_str)).map_or_else(String::new, |n| format!("; did you mean `{n}`?"));
                    return Err((at.clone(), format!("{at}: `{name}` is not an outcome of this study{hint}")));
                }
            }
        }
        let main_outcomes = main_outcomes(&section.requirement, section.main_outcomes.as_deref(), outcome_names);
        Ok(Analysis { sampling: section.sampling, requirements: section.requirement.clone(), main_outcomes })
    }

    /// The analysis a study folder's `summary.json` states (a summary written before these
    /// keys existed: random sampling, no requirements, the default main outcomes).
    pub fn from_summary(json: &serde_json::Value, outcome_names: &[String]) -> Result<Self, String> {
        let field = |key: &str| json.get(key).cloned().unwrap_or(serde_json::Value::Null);
        let sampling = Option::<SamplingPlan>::deserialize(field("sampling")).map_err(|e| format!("`sampling`: {e}"))?.unwrap_or_default();
        let requirements: Vec<RequirementSpec> = Option::<Vec<Stated>>::deserialize(field("requirements"))
            .map_err(|e| format!("`requirements`: {e}"))?
            .unwrap_or_default()
            .into_iter()
            .map(Stated::spec)
            .collect();
        let main = Option::<Vec<String>>::deserialize(field("main_outcomes")).map_err(|e| format!("`main_outcomes`: {e}"))?;
        if let Some(unknown) = main.iter().flatten().chain(requirements.iter().map(|r| &r.outcome)).find(|name| !outcome_names.contains(name)) {
            return Err(format!("`{unknown}` is not a column of outcomes.csv"));
        }
        let main_outcomes = main.unwrap_or_else(|| main_outcomes(&requirements, None, outcome_names));
        Ok(Analysis { sampling, requirements, main_outcomes })
    }

    /// Every requirement's verdict, from the values of each outcome by name (row order).
    pub fn verdicts(&self, outcome: &dyn Fn(&str) -> Option<Vec<f64>>) -> Vec<RequirementResult> {
        self.requirements.iter().filter_map(|r| outcome(&r.outcome).map(|values| r.evaluate(&values))).collect()
    }

    /// The inputs (name, values) ranked by rank correlation for each main outcome.
    pub fn sensitivity(&self, inputs: &[(&str, Vec<f64>)], outcome: &dyn Fn(&str) -> Option<Vec<f64>>) -> Vec<Sensitivity> {
        self.main_outcomes.iter().filter_map(|name| outcome(name).map(|values| Sensitivity::rank(name, &values, inputs))).collect()
    }
}

/// What a verdict in `summary.json` says the requirement was (its other fields are results).
#[derive(Deserialize)]
struct Stated {
    name: String,
    outcome: String,
    #[serde(default)]
    min: Option<f64>,
    #[serde(default)]
    max: Option<f64>,
    required_probability: f64,
    confidence: f64,
}

impl Stated {
    fn spec(self) -> RequirementSpec {
        RequirementSpec { name: self.name, outcome: self.outcome, min: self.min, max: self.max, probability: self.required_probability, confidence: self.confidence }
    }
}

/// Requirement outcomes, then the given main outcomes or the first
/// [`DEFAULT_MAIN_OUTCOMES`] columns, each once.
fn main_outcomes(requirements: &[RequirementSpec], given: Option<&[String]>, outcome_names: &[String]) -> Vec<String> {
    let defaults = &outcome_names[..DEFAULT_MAIN_OUTCOMES.min(outcome_names.len())];
    let mut main: Vec<String> = Vec::new();
    for name in requirements.iter().map(|r| &r.outcome).chain(given.unwrap_or(defaults)) {
        if !main.contains(name) {
            main.push(name.clone());
        }
    }
    main
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(list: &[&str]) -> Vec<String> {
        list.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn main_outcomes_put_requirements_first_and_default_to_the_first_three_columns() {
        let columns = names(&["a", "b", "c", "d"]);
        let requirement = |outcome: &str| RequirementSpec { name: outcome.into(), outcome: outcome.into(), min: None, max: Some(1.0), probability: 0.9, confidence: 0.9 };
        assert_eq!(main_outcomes(&[], None, &columns), names(&["a", "b", "c"]));
        assert_eq!(main_outcomes(&[requirement("d"), requirement("b")], None, &columns), names(&["d", "b", "a", "c"]));
        assert_eq!(main_outcomes(&[requirement("c")], Some(&names(&["d", "c"])), &columns), names(&["c", "d"]));
        assert_eq!(main_outcomes(&[], None, &names(&["x"])), names(&["x"]));
    }
}
