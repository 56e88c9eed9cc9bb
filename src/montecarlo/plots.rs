//! Plots of a study, each as PNG and SVG (plotters): a histogram per outcome (integer counts
//! per bin, the mean and the 5th, 50th and 95th percentiles marked, the study, its sample
//! count and seed in the title) and trajectory fans of altitude and airspeed against time
//! (every fan sample as a thin line, under the 5–95 % and 25–75 % bands and the median, with
//! a legend). An outcome with one value in every sample is stated as constant, not drawn.
//!
//! Text is set in DejaVu Sans, built into the binary (`assets/fonts/`, Bitstream Vera
//! licence): no system font is read, so a plot is the same bytes on every machine.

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

/// DejaVu Sans 2.37, the only font plots use.
const FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Registers the built-in font as "sans-serif" (once per process).
pub fn register_font() -> Result<(), String> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let registered = *REGISTERED.get_or_init(|| plotters::style::register_font("sans-serif", FontStyle::Normal, FONT).is_ok());
    if registered { Ok(()) } else { Err("the built-in font DejaVu Sans cannot be read".to_string()) }
}

/// What a histogram's title says of its study.
#[derive(Clone, Copy, Debug)]
pub struct StudyLabel<'a> {
    /// The study's name (its scene file's stem).
    pub name: &'a str,
    pub seed: u64,
}

/// A study's name in its plots: its scene file's stem.
pub fn study_name(scene: &std::path::Path) -> String {
    scene.file_stem().map_or_else(|| scene.display().to_string(), |stem| stem.to_string_lossy().into_owned())
}

/// Writes `hist_NAME.{png,svg}` for every outcome with values; returns the files written.
pub fn histograms(table: &OutcomeTable, study: &str, folder: &Path) -> Result<Vec<PathBuf>, MonteCarloError> {
    std::fs::create_dir_all(folder).map_err(|e| MonteCarloError::Plot { path: folder.display().to_string(), message: e.to_string() })?;
    let label = StudyLabel { name: study, seed: table.seed };
    let mut written = Vec::new();
    for (j, name) in table.outcome_names.iter().enumerate() {
        let values: Vec<f64> = table.rows.iter().map(|r| r.outcomes[j]).filter(|v| v.is_finite()).collect();
        if values.is_empty() {
            continue;
        }
        let stem = folder.join(format!("hist_{name}"));
        both(&stem, &mut written, |area| draw_histogram(area, label, name, &values), |area| draw_histogram(area, label, name, &values))?;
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
        let title = format!("{label} against time: {} samples", fan.samples.len());
        both(&path, &mut written, |a| draw_fan(a, &title, label, fan, values), |a| draw_fan(a, &title, label, fan, values))?;
    }
    Ok(written)
}

/// An outcome or input name as an axis label in words with its unit:
/// `ground_contact_time_s` → `ground contact time (s)`; dotted paths stay as written.
pub fn in_words(name: &str) -> String {
    if name.contains('.') || name.contains('[') {
        return name.to_string();
    }
    let units = [("_mps", "m/s"), ("_radps", "rad/s"), ("_kgps", "kg/s"), ("_deg", "°"), ("_rad", "rad"), ("_kg", "kg"), ("_m", "m"), ("_s", "s")];
    match units.iter().find(|(suffix, _)| name.ends_with(suffix)) {
        Some((suffix, unit)) => format!("{} ({unit})", name[..name.len() - suffix.len()].replace('_', " ")),
        None => name.replace('_', " "),
    }
}

/// The value every sample has, when they all have one (to 1e-9 relative).
pub fn constant_value(values: &[f64]) -> Option<f64> {
    let (low, high) = values.iter().copied().filter(|v| v.is_finite()).fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| (l.min(v), h.max(v)));
    (high >= low && high - low <= 1e-9 * low.abs().max(high.abs()).max(1e-300)).then_some(low)
}

/// A figure that states a constant outcome in words instead of drawing it.
pub(super) fn draw_constant<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, title: &str, statement: &str) -> Drawn {
    let (width, height) = area.dim_in_pixel();
    let text = |size: u32| TextStyle::from(("sans-serif", size).into_font()).pos(plotters::style::text_anchor::Pos::new(
        plotters::style::text_anchor::HPos::Center,
        plotters::style::text_anchor::VPos::Center,
    ));
    let centre = (width as i32 / 2, height as i32 / 2);
    area.draw(&Text::new(title.to_string(), (centre.0, 30), text(20))).map_err(|e| e.to_string())?;
    area.draw(&Text::new(statement.to_string(), centre, text(24))).map_err(|e| e.to_string())?;
    Ok(())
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
    register_font().map_err(|m| failed(&png, m))?;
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

const MEAN: RGBColor = RGBColor(200, 40, 30);
const PERCENTILE: RGBColor = RGBColor(30, 30, 30);

fn draw_histogram<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, study: StudyLabel, name: &str, values: &[f64]) -> Drawn {
    let title = format!("{}: {} samples of study {} (seed {})", in_words(name), values.len(), study.name, study.seed);
    if let Some(value) = constant_value(values) {
        return draw_constant(area, &title, &format!("constant: {value} in every sample"));
    }
    let (low, high) = span(values.iter().copied().fold(f64::INFINITY, f64::min), values.iter().copied().fold(f64::NEG_INFINITY, f64::max));
    let bins = ((values.len() as f64).sqrt().ceil() as usize).clamp(5, 50);
    let width = (high - low) / bins as f64;
    let mut counts = vec![0u32; bins];
    for v in values {
        counts[(((v - low) / width) as usize).min(bins - 1)] += 1;
    }
    let top = (f64::from(*counts.iter().max().unwrap_or(&1)) * 1.25).ceil() as u32 + 1;
    let mut chart = ChartBuilder::on(area)
        .margin(14)
        .caption(title, ("sans-serif", 20))
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(low..high, 0u32..top)
        .map_err(|e| e.to_string())?;
    chart.configure_mesh().x_desc(in_words(name)).y_desc("samples per bin").y_label_formatter(&|n| n.to_string()).draw().map_err(|e| e.to_string())?;
    let colour = RGBColor(70, 110, 180);
    chart
        .draw_series(counts.iter().enumerate().map(|(k, &n)| {
            let x0 = low + k as f64 * width;
            Rectangle::new([(x0, 0), (x0 + width, n)], colour.mix(0.8).filled())
        }))
        .map_err(|e| e.to_string())?;
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let mean = values.iter().sum::<f64>() / values.len() as f64;
    let markers = [("mean", mean, MEAN, 3), ("p5", percentile_sorted(&sorted, 0.05), PERCENTILE, 1), ("p50", percentile_sorted(&sorted, 0.5), PERCENTILE, 2), ("p95", percentile_sorted(&sorted, 0.95), PERCENTILE, 1)];
    for (label, x, colour, stroke) in markers {
        let style = colour.stroke_width(stroke);
        chart
            .draw_series(LineSeries::new([(x, 0), (x, top)], style))
            .map_err(|e| e.to_string())?
            .label(format!("{label} = {}", four_figures(x)))
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], style));
    }
    chart.configure_series_labels().position(SeriesLabelPosition::UpperRight).background_style(WHITE.mix(0.85)).border_style(BLACK).draw().map_err(|e| e.to_string())?;
    Ok(())
}

/// Four significant figures in plain notation.
pub(super) fn four_figures(value: f64) -> String {
    if value == 0.0 || !value.is_finite() {
        return format!("{value}");
    }
    let decimals = (3 - value.abs().log10().floor() as i32).clamp(0, 10) as usize;
    format!("{value:.decimals$}")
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
    let mut chart = ChartBuilder::on(area)
        .margin(14)
        .caption(title, ("sans-serif", 20))
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..end, (low - pad)..(high + pad))
        .map_err(|e| e.to_string())?;
    chart.configure_mesh().x_desc("time (s)").y_desc(label).draw().map_err(|e| e.to_string())?;
    let times = &fan.times_s;
    let grey = RGBColor(90, 90, 90).mix(0.25);
    for s in 0..slots.min(200) {
        let line = times.iter().enumerate().map(|(t, time)| (*time, at(t, s)));
        let drawn = chart.draw_series(LineSeries::new(line, grey)).map_err(|e| e.to_string())?;
        if s == 0 {
            drawn.label(format!("each sample ({} drawn)", slots.min(200))).legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], grey));
        }
    }
    for (outer, inner, shade, name) in [(0, 4, 0.18, "5–95 % of samples"), (1, 3, 0.35, "25–75 % of samples")] {
        let upper = times.iter().zip(&bands).map(|(t, b)| (*t, b[inner]));
        let lower = times.iter().zip(&bands).rev().map(|(t, b)| (*t, b[outer]));
        let outline: Vec<(f64, f64)> = upper.chain(lower).collect();
        let fill = RGBColor(40, 90, 200).mix(shade).filled();
        chart
            .draw_series(std::iter::once(Polygon::new(outline, fill)))
            .map_err(|e| e.to_string())?
            .label(name)
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 20, y + 5)], fill));
    }
    let median = times.iter().zip(&bands).map(|(t, b)| (*t, b[2]));
    let style = RGBColor(10, 40, 140).stroke_width(2);
    chart
        .draw_series(LineSeries::new(median, style))
        .map_err(|e| e.to_string())?
        .label("median")
        .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], style));
    chart.configure_series_labels().position(SeriesLabelPosition::UpperRight).background_style(WHITE.mix(0.85)).border_style(BLACK).draw().map_err(|e| e.to_string())?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Dark pixels (every channel below 100) in the rows `rows` of an RGB buffer of SIZE.
    fn dark_pixels(buffer: &[u8], rows: std::ops::Range<u32>) -> usize {
        let row_bytes = (SIZE.0 * 3) as usize;
        buffer[rows.start as usize * row_bytes..rows.end as usize * row_bytes].chunks(3).filter(|p| p.iter().all(|c| *c < 100)).count()
    }

    fn drawn(draw: impl Fn(&DrawingArea<BitMapBackend, Shift>) -> Drawn) -> Vec<u8> {
        register_font().unwrap();
        let mut buffer = vec![0u8; (SIZE.0 * SIZE.1 * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut buffer, SIZE).into_drawing_area();
            root.fill(&WHITE).unwrap();
            draw(&root).unwrap();
            root.present().unwrap();
        }
        buffer
    }

    #[test]
    fn histogram_titles_are_set_in_the_built_in_font() {
        let values: Vec<f64> = (0..400).map(|k| 1000.0 + (k as f64 * 0.37).sin() * 50.0).collect();
        let study = StudyLabel { name: "glide_drag_mc", seed: 7 };
        let buffer = drawn(|area| draw_histogram(area, study, "final_north_m", &values));
        // The caption occupies the top 40 rows: its glyphs are dark pixels; an empty title
        // band (no font) has none.
        assert!(dark_pixels(&buffer, 0..40) > 300, "{} dark pixels in the title band", dark_pixels(&buffer, 0..40));
    }

    #[test]
    fn a_constant_outcome_is_stated_not_drawn() {
        let values = vec![0.0; 50];
        let buffer = drawn(|area| draw_histogram(area, StudyLabel { name: "s", seed: 1 }, "time_to_airspeed_target_s", &values));
        assert!(dark_pixels(&buffer, 260..300) > 300, "the statement in the middle");
        assert_eq!(constant_value(&[1.0, 1.0 + 1e-15]), Some(1.0));
        assert_eq!(constant_value(&[1.0, 1.001]), None);
    }

    #[test]
    fn names_read_as_words_with_units() {
        assert_eq!(in_words("ground_contact_time_s"), "ground contact time (s)");
        assert_eq!(in_words("max_airspeed_mps"), "max airspeed (m/s)");
        assert_eq!(in_words("max_load_factor"), "max load factor");
        assert_eq!(in_words("aircraft.transport.drag.zero_lift"), "aircraft.transport.drag.zero_lift");
    }
}
