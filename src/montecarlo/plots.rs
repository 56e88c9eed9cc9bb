//! Plots of a study, each as PNG and SVG (plotters): a histogram per outcome and trajectory
//! fans of altitude and airspeed against time (every fan sample as a thin line, with the
//! 5–95 % and 25–75 % bands and the median across them at each time).
//!
//! Labels need a TrueType font: `SKYFLEET_FONT` or a common system path; without one the
//! plots are drawn unlabelled.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;

use super::MonteCarloError;
use super::files::OutcomeTable;
use super::stats::percentile_sorted;
use super::fan::Fan;

const SIZE: (u32, u32) = (900, 560);

/// Registers a system font as "sans-serif" once; false when none was found.
pub fn labelled() -> bool {
    static FOUND: OnceLock<bool> = OnceLock::new();
    *FOUND.get_or_init(|| {
        let mut candidates: Vec<PathBuf> = std::env::var_os("SKYFLEET_FONT").map(PathBuf::from).into_iter().collect();
        candidates.extend(["/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf", "/usr/share/fonts/TTF/DejaVuSans.ttf", "/Library/Fonts/Arial.ttf"].map(PathBuf::from));
        candidates.into_iter().any(|path| match std::fs::read(&path) {
            Ok(bytes) => plotters::style::register_font("sans-serif", FontStyle::Normal, Box::leak(bytes.into_boxed_slice())).is_ok(),
            Err(_) => false,
        })
    })
}

/// Writes `hist_NAME.{png,svg}` for every outcome with values; returns the files written.
pub fn histograms(table: &OutcomeTable, folder: &Path) -> Result<Vec<PathBuf>, MonteCarloError> {
    std::fs::create_dir_all(folder).map_err(|e| MonteCarloError::Plot { path: folder.display().to_string(), message: e.to_string() })?;
    let mut written = Vec::new();
    for (j, name) in table.outcome_names.iter().enumerate() {
        let values: Vec<f64> = table.rows.iter().map(|r| r.outcomes[j]).filter(|v| v.is_finite()).collect();
        if values.is_empty() {
            continue;
        }
        let stem = folder.join(format!("hist_{name}"));
        both(&stem, &mut written, |area| draw_histogram(area, name, &values), |area| draw_histogram(area, name, &values))?;
    }
    Ok(written)
}

/// Writes `fan_altitude.{png,svg}` and `fan_airspeed.{png,svg}`.
pub fn fans(fan: &Fan, folder: &Path) -> Result<Vec<PathBuf>, MonteCarloError> {
    let mut written = Vec::new();
    if fan.samples.is_empty() || fan.times_s.len() < 2 {
        return Ok(written);
    }
    std::fs::create_dir_all(folder).map_err(|e| MonteCarloError::Plot { path: folder.display().to_string(), message: e.to_string() })?;
    for (stem, values, label) in [("fan_altitude", &fan.altitude_m, "altitude (m)"), ("fan_airspeed", &fan.airspeed_mps, "true airspeed (m/s)")] {
        let path = folder.join(stem);
        let title = format!("{label}: {} samples, 5–95 % and 25–75 % bands, median", fan.samples.len());
        both(&path, &mut written, |a| draw_fan(a, &title, label, fan, values), |a| draw_fan(a, &title, label, fan, values))?;
    }
    Ok(written)
}

pub(super) type Drawn = Result<(), String>;

/// Draws one figure to `stem.png` and `stem.svg`.
pub(super) fn both(
    stem: &Path,
    written: &mut Vec<PathBuf>,
    bitmap: impl Fn(&DrawingArea<BitMapBackend, Shift>) -> Drawn,
    svg: impl Fn(&DrawingArea<SVGBackend, Shift>) -> Drawn,
) -> Result<(), MonteCarloError> {
    let png = stem.with_extension("png");
    let failed = |path: &Path, message: String| MonteCarloError::Plot { path: path.display().to_string(), message };
    {
        let root = BitMapBackend::new(&png, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(|e| failed(&png, e.to_string()))?;
        bitmap(&root).map_err(|m| failed(&png, m))?;
        root.present().map_err(|e| failed(&png, e.to_string()))?;
    }
    let svg_path = stem.with_extension("svg");
    {
        let root = SVGBackend::new(&svg_path, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(|e| failed(&svg_path, e.to_string()))?;
        svg(&root).map_err(|m| failed(&svg_path, m))?;
        root.present().map_err(|e| failed(&svg_path, e.to_string()))?;
    }
    written.push(png);
    written.push(svg_path);
    Ok(())
}

/// The plotted range of values, widened when they are all equal.
pub(super) fn span(low: f64, high: f64) -> (f64, f64) {
    if high > low { (low, high) } else { (low - 0.5 * low.abs().max(1.0) * 1e-3, high + 0.5 * high.abs().max(1.0) * 1e-3) }
}

fn draw_histogram<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, name: &str, values: &[f64]) -> Drawn {
    let (low, high) = span(values.iter().copied().fold(f64::INFINITY, f64::min), values.iter().copied().fold(f64::NEG_INFINITY, f64::max));
    let bins = ((values.len() as f64).sqrt().ceil() as usize).clamp(5, 50);
    let width = (high - low) / bins as f64;
    let mut counts = vec![0usize; bins];
    for v in values {
        counts[(((v - low) / width) as usize).min(bins - 1)] += 1;
    }
    let top = *counts.iter().max().unwrap_or(&1) as f64 * 1.08;
    let labels = labelled();
    let mut builder = ChartBuilder::on(area);
    builder.margin(14);
    if labels {
        builder.caption(format!("{name} ({} samples)", values.len()), ("sans-serif", 22)).x_label_area_size(40).y_label_area_size(60);
    }
    let mut chart = builder.build_cartesian_2d(low..high, 0.0..top).map_err(|e| e.to_string())?;
    let mut mesh = chart.configure_mesh();
    if labels {
        mesh.x_desc(name).y_desc("samples");
    } else {
        mesh.x_labels(0).y_labels(0);
    }
    mesh.draw().map_err(|e| e.to_string())?;
    let colour = RGBColor(70, 110, 180);
    chart
        .draw_series(counts.iter().enumerate().map(|(k, &n)| {
            let x0 = low + k as f64 * width;
            Rectangle::new([(x0, 0.0), (x0 + width, n as f64)], colour.mix(0.8).filled())
        }))
        .map_err(|e| e.to_string())?;
    Ok(())
}

fn draw_fan<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, title: &str, label: &str, fan: &Fan, values: &[f32]) -> Drawn {
    let slots = fan.samples.len();
    let at = |t: usize, s: usize| f64::from(values[t * slots + s]);
    let bands: Vec<[f64; 5]> = (0..fan.times_s.len())
        .map(|t| {
            let mut column: Vec<f64> = (0..slots).map(|s| at(t, s)).filter(|v| v.is_finite()).collect();
            column.sort_by(f64::total_cmp);
            if column.is_empty() {
                return [f64::NAN; 5];
            }
            [0.05, 0.25, 0.5, 0.75, 0.95].map(|p| percentile_sorted(&column, p))
        })
        .collect();
    let finite = values.iter().map(|v| f64::from(*v)).filter(|v| v.is_finite());
    let (low, high) = span(finite.clone().fold(f64::INFINITY, f64::min), finite.fold(f64::NEG_INFINITY, f64::max));
    let pad = 0.04 * (high - low);
    let end = *fan.times_s.last().unwrap_or(&1.0);
    let labels = labelled();
    let mut builder = ChartBuilder::on(area);
    builder.margin(14);
    if labels {
        builder.caption(title, ("sans-serif", 20)).x_label_area_size(40).y_label_area_size(70);
    }
    let mut chart = builder.build_cartesian_2d(0.0..end, (low - pad)..(high + pad)).map_err(|e| e.to_string())?;
    let mut mesh = chart.configure_mesh();
    if labels {
        mesh.x_desc("time (s)").y_desc(label);
    } else {
        mesh.x_labels(0).y_labels(0);
    }
    mesh.draw().map_err(|e| e.to_string())?;
    let times = &fan.times_s;
    for (outer, inner, shade) in [(0, 4, 0.18), (1, 3, 0.35)] {
        let upper = times.iter().zip(&bands).map(|(t, b)| (*t, b[inner]));
        let lower = times.iter().zip(&bands).rev().map(|(t, b)| (*t, b[outer]));
        let outline: Vec<(f64, f64)> = upper.chain(lower).collect();
        chart.draw_series(std::iter::once(Polygon::new(outline, RGBColor(40, 90, 200).mix(shade).filled()))).map_err(|e| e.to_string())?;
    }
    for s in 0..slots.min(200) {
        let line = times.iter().enumerate().map(|(t, time)| (*time, at(t, s)));
        chart.draw_series(LineSeries::new(line, RGBColor(90, 90, 90).mix(0.25))).map_err(|e| e.to_string())?;
    }
    let median = times.iter().zip(&bands).map(|(t, b)| (*t, b[2]));
    chart.draw_series(LineSeries::new(median, RGBColor(10, 40, 140).stroke_width(2))).map_err(|e| e.to_string())?;
    Ok(())
}
