//! Plots of a study's questions, each as PNG and SVG beside the histograms:
//!
//! - `convergence_OUTCOME`: the running mean of each main outcome against the sample count,
//!   with its 95 % Student-t band;
//! - `requirement_K`: requirement K's running estimate and one-sided lower bound against the
//!   sample count, with the probability it asks for;
//! - `scatter_OUTCOME_vs_INPUT`: each main outcome against each dispersed input (the first
//!   [`SCATTER_POINTS`] samples with both values), titled with Spearman's ρ over all of them.
//!
//! Every curve is computed from the rows in sample order, so merged shards draw the single
//! run's plots byte for byte.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use super::MonteCarloError;
use super::convergence::{running_mean, running_probability};
use super::files::OutcomeTable;
use super::intervals::CONFIDENCE;
use super::plots::{Drawn, both, constant_value, draw_constant, four_figures, in_words, span};
use super::requirements::RequirementSpec;
use super::sensitivity::spearman;

/// Most points drawn in one scatter.
pub const SCATTER_POINTS: usize = 4000;

const BLUE: RGBColor = RGBColor(40, 90, 200);
const RED: RGBColor = RGBColor(200, 50, 40);

/// Writes the convergence, requirement and scatter plots of `table`'s analysis into `folder`.
pub fn analysis_plots(table: &OutcomeTable, folder: &Path) -> Result<Vec<PathBuf>, MonteCarloError> {
    std::fs::create_dir_all(folder).map_err(|e| MonteCarloError::Plot { path: folder.display().to_string(), message: e.to_string() })?;
    let mut written = Vec::new();
    for name in &table.analysis.main_outcomes {
        let Some(values) = table.outcome_column(name).filter(|v| v.iter().any(|v| v.is_finite())) else { continue };
        let stem = folder.join(format!("convergence_{name}"));
        both(&stem, &mut written, |a| draw_convergence(a, name, &values), |a| draw_convergence(a, name, &values))?;
        for (j, input) in table.input_names.iter().enumerate() {
            let inputs = table.input_column(j);
            let stem = folder.join(format!("scatter_{name}_vs_{}", file_safe(input)));
            both(&stem, &mut written, |a| draw_scatter(a, name, &values, input, &inputs), |a| draw_scatter(a, name, &values, input, &inputs))?;
        }
    }
    for (k, requirement) in table.analysis.requirements.iter().enumerate() {
        let Some(values) = table.outcome_column(&requirement.outcome).filter(|v| !v.is_empty()) else { continue };
        let stem = folder.join(format!("requirement_{k}"));
        both(&stem, &mut written, |a| draw_requirement(a, requirement, &values), |a| draw_requirement(a, requirement, &values))?;
    }
    Ok(written)
}

/// A dispersion path as part of a file name: letters, digits and `_`, the rest `_`.
pub fn file_safe(path: &str) -> String {
    path.chars().map(|c| if c.is_ascii_alphanumeric() || c == '_' { c } else { '_' }).collect()
}

type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A labelled cartesian chart over the given ranges.
fn frame<'a, DB: DrawingBackend>(area: &'a DrawingArea<DB, Shift>, title: &str, axes: [&str; 2], x: (f64, f64), y: (f64, f64)) -> Result<Chart<'a, DB>, String> {
    let mut chart = ChartBuilder::on(area)
        .margin(14)
        .caption(title, ("sans-serif", 18))
        .x_label_area_size(40)
        .y_label_area_size(80)
        .build_cartesian_2d(x.0..x.1, y.0..y.1)
        .map_err(|e| e.to_string())?;
    chart.configure_mesh().x_desc(axes[0]).y_desc(axes[1]).draw().map_err(|e| e.to_string())?;
    Ok(chart)
}

fn draw_convergence<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, name: &str, values: &[f64]) -> Drawn {
    let curve = running_mean(values, CONFIDENCE);
    let last = *curve.last().ok_or("no values")?;
    // The y range covers the band from a tenth of the samples on (the first few samples' band
    // is wide); the rest is clamped to it.
    let settled = curve.iter().filter(|p| p.samples * 10 >= last.samples && p.low.is_finite());
    let (low, high) = settled.fold((last.mean, last.mean), |(l, h), p| (l.min(p.low), h.max(p.high)));
    let (low, high) = span(low, high);
    let pad = 0.05 * (high - low);
    let (low, high) = (low - pad, high + pad);
    let clamp = |v: f64| v.clamp(low, high);
    let title = format!("{}: running mean, its {:.0} % interval (Student t), the final mean; {} samples", in_words(name), 100.0 * CONFIDENCE, last.samples);
    if let Some(value) = constant_value(values) {
        return draw_constant(area, &title, &format!("constant: {value} in every sample"));
    }
    let mut chart = frame(area, &title, ["samples", &in_words(name)], (1.0, (last.samples as f64).max(2.0)), (low, high))?;
    let banded: Vec<_> = curve.iter().filter(|p| p.low.is_finite()).collect();
    let upper = banded.iter().map(|p| (p.samples as f64, clamp(p.high)));
    let lower = banded.iter().rev().map(|p| (p.samples as f64, clamp(p.low)));
    chart.draw_series(std::iter::once(Polygon::new(upper.chain(lower).collect::<Vec<_>>(), BLUE.mix(0.25).filled()))).map_err(|e| e.to_string())?;
    let final_mean = [(1.0, last.mean), (last.samples as f64, last.mean)];
    chart.draw_series(LineSeries::new(final_mean, RGBColor(120, 120, 120))).map_err(|e| e.to_string())?;
    chart.draw_series(LineSeries::new(curve.iter().map(|p| (p.samples as f64, clamp(p.mean))), BLUE.stroke_width(2))).map_err(|e| e.to_string())?;
    Ok(())
}

fn draw_requirement<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, requirement: &RequirementSpec, values: &[f64]) -> Drawn {
    let curve = running_probability(values, requirement);
    let n = curve.last().ok_or("no samples")?.samples;
    let settled = curve.iter().filter(|p| p.samples * 10 >= n).map(|p| p.lower_bound);
    let low = settled.fold(requirement.probability, f64::min);
    let low = (low - 0.05 * (1.0 - low)).max(0.0);
    let high = 1.0 + 0.02 * (1.0 - low);
    let title = format!("{}: met fraction (grey), {:.0} % lower bound (blue), required {} (red)", requirement.name, 100.0 * requirement.confidence, requirement.probability);
    let mut chart = frame(area, &title, ["samples", &format!("P({} met)", requirement.outcome)], (1.0, (n as f64).max(2.0)), (low, high))?;
    let at = |pick: fn(&super::convergence::RunningProbability) -> f64| curve.iter().map(move |p| (p.samples as f64, pick(p).clamp(low, high)));
    chart.draw_series(LineSeries::new([(1.0, requirement.probability), (n as f64, requirement.probability)], RED.stroke_width(2))).map_err(|e| e.to_string())?;
    chart.draw_series(LineSeries::new(at(|p| p.estimate), RGBColor(120, 120, 120))).map_err(|e| e.to_string())?;
    chart.draw_series(LineSeries::new(at(|p| p.lower_bound), BLUE.stroke_width(2))).map_err(|e| e.to_string())?;
    Ok(())
}

fn draw_scatter<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, name: &str, outcome: &[f64], input: &str, inputs: &[f64]) -> Drawn {
    let pairs: Vec<(f64, f64)> = inputs.iter().zip(outcome).filter(|(x, y)| x.is_finite() && y.is_finite()).map(|(x, y)| (*x, *y)).collect();
    let extent = |pick: fn(&(f64, f64)) -> f64| span(pairs.iter().map(pick).fold(f64::INFINITY, f64::min), pairs.iter().map(pick).fold(f64::NEG_INFINITY, f64::max));
    let ((x0, x1), (y0, y1)) = if pairs.is_empty() { ((0.0, 1.0), (0.0, 1.0)) } else { (extent(|p| p.0), extent(|p| p.1)) };
    let (dx, dy) = (0.04 * (x1 - x0), 0.04 * (y1 - y0));
    let rho = spearman(inputs, outcome).map_or_else(|| "–".to_string(), |r| format!("{r:.3}"));
    let title = format!("sensitivity of {} to {input}: Spearman ρ = {rho} ({} samples)", in_words(name), pairs.len());
    if let Some(value) = constant_value(outcome) {
        return draw_constant(area, &title, &format!("{name} is constant ({value}): it depends on no input"));
    }
    let mut chart = frame(area, &title, [&in_words(input), &in_words(name)], (x0 - dx, x1 + dx), (y0 - dy, y1 + dy))?;
    let points = pairs.iter().take(SCATTER_POINTS).map(|&p| Circle::new(p, 2, BLUE.mix(0.6).filled()));
    chart.draw_series(points).map_err(|e| e.to_string())?;
    let corner = (x0 - dx + 0.03 * (x1 - x0 + 2.0 * dx), y1 + dy - 0.05 * (y1 - y0 + 2.0 * dy));
    let text = format!("ρ = {rho}; mean {} = {}", in_words(name), four_figures(pairs.iter().map(|p| p.1).sum::<f64>() / pairs.len().max(1) as f64));
    chart.draw_series(std::iter::once(Text::new(text, corner, ("sans-serif", 18).into_font().color(&RED)))).map_err(|e| e.to_string())?;
    Ok(())
}
