//! Writes `docs/flight-envelope.png`: where each shipped aircraft can be trimmed in steady
//! level flight, over geometric altitude 0–12 km and Mach 0.3–0.85, coloured by the
//! reason the trim fails elsewhere.
//!
//! `cargo run --release --example flight_envelope`
//!
//! Labels need a TrueType font; the first of a few common system paths (or the file named
//! by `SKYFLEET_FONT`) is used, and without one the chart is drawn unlabelled.

use std::path::{Path, PathBuf};

use plotters::prelude::*;
use skyfleet::model::airspeed::SpeedSpec;
use skyfleet::model::{AircraftDefinition, FlightModel};
use skyfleet::trim::{self, TrimError, TrimRequest};

const ALTITUDE_STEP_M: f64 = 250.0;
const ALTITUDE_MAX_M: f64 = 12_000.0;
const MACH_MIN: f64 = 0.3;
const MACH_MAX: f64 = 0.85;
const MACH_STEP: f64 = 0.01;

/// Outcome classes and their colours.
const CLASSES: [(&str, RGBColor); 6] = [
    ("trimmed", RGBColor(60, 170, 90)),
    ("thrust insufficient", RGBColor(215, 70, 60)),
    ("alpha beyond validity", RGBColor(70, 110, 200)),
    ("tail cannot balance", RGBColor(150, 80, 180)),
    ("too much thrust at idle", RGBColor(240, 160, 40)),
    ("other", RGBColor(140, 140, 140)),
];

fn class_of(result: &Result<trim::TrimPoint, TrimError>) -> usize {
    match result {
        Ok(_) => 0,
        Err(TrimError::ThrustInsufficient { .. }) => 1,
        Err(TrimError::AlphaTooLarge { .. }) => 2,
        Err(TrimError::TailCannotBalance { .. }) => 3,
        Err(TrimError::IdleThrustTooHigh { .. }) => 4,
        Err(_) => 5,
    }
}

/// (altitude, Mach, class) over the grid.
fn envelope(model: &FlightModel) -> Vec<(f64, f64, usize)> {
    let altitude_steps = (ALTITUDE_MAX_M / ALTITUDE_STEP_M).round() as usize;
    let mach_steps = ((MACH_MAX - MACH_MIN) / MACH_STEP).round() as usize;
    let mut cells = Vec::new();
    for i in 0..=altitude_steps {
        let altitude_m = ALTITUDE_STEP_M * i as f64;
        for j in 0..=mach_steps {
            let mach = MACH_MIN + MACH_STEP * j as f64;
            let result = trim::trim(model, &TrimRequest::level(altitude_m, SpeedSpec::Mach(mach)));
            cells.push((altitude_m, mach, class_of(&result)));
        }
    }
    cells
}

/// Registers a system TrueType font as "sans-serif"; false when none is found.
fn register_font() -> bool {
    let mut candidates: Vec<PathBuf> = std::env::var_os("SKYFLEET_FONT").map(PathBuf::from).into_iter().collect();
    candidates.extend(
        ["/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf", "/usr/share/fonts/TTF/DejaVuSans.ttf", "/Library/Fonts/Arial.ttf"]
            .map(PathBuf::from),
    );
    for path in candidates {
        if let Ok(bytes) = std::fs::read(&path) {
            let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
            if plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).is_ok() {
                return true;
            }
        }
    }
    false
}

type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;

fn draw_panel(area: &Area, title: &str, cells: &[(f64, f64, usize)], labelled: bool) -> Result<(), Box<dyn std::error::Error>> {
    let mut builder = ChartBuilder::on(area);
    builder.margin(12);
    if labelled {
        builder.caption(title, ("sans-serif", 22)).x_label_area_size(40).y_label_area_size(60);
    }
    let mut chart = builder.build_cartesian_2d(MACH_MIN - 0.005..MACH_MAX + 0.005, -0.125..12.125)?;
    let mut mesh = chart.configure_mesh();
    mesh.disable_mesh();
    if labelled {
        mesh.x_desc("Mach number").y_desc("geometric altitude (km)");
    } else {
        mesh.x_labels(0).y_labels(0);
    }
    mesh.draw()?;
    let (half_mach, half_km) = (MACH_STEP / 2.0, ALTITUDE_STEP_M / 2000.0);
    chart.draw_series(cells.iter().map(|&(altitude_m, mach, class)| {
        let km = altitude_m / 1000.0;
        Rectangle::new([(mach - half_mach, km - half_km), (mach + half_mach, km + half_km)], CLASSES[class].1.filled())
    }))?;
    if labelled {
        let frame = [(0.315, 0.2), (0.49, 3.7)];
        chart.draw_series(std::iter::once(Rectangle::new(frame, WHITE.filled())))?;
        chart.draw_series(std::iter::once(Rectangle::new(frame, BLACK.stroke_width(1))))?;
        for (index, (name, colour)) in CLASSES.iter().enumerate() {
            let y = 3.25 - 0.55 * index as f64;
            chart.draw_series(std::iter::once(Rectangle::new([(0.32, y - 0.2), (0.335, y + 0.2)], colour.filled())))?;
            chart.draw_series(std::iter::once(Text::new(name.to_string(), (0.34, y + 0.2), ("sans-serif", 14).into_font().color(&BLACK))))?;
        }
    }
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root_dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    std::fs::create_dir_all(root_dir.join("docs"))?;
    let output = root_dir.join("docs/flight-envelope.png");
    let labelled = register_font();
    let root = BitMapBackend::new(&output, (1400, 640)).into_drawing_area();
    root.fill(&WHITE)?;
    let panels = root.split_evenly((1, 2));
    for (panel, name) in panels.iter().zip(["transport", "bizjet"]) {
        let definition = AircraftDefinition::from_file(&root_dir.join(format!("scenes/aircraft/{name}.toml")))?;
        let model = FlightModel::new(&definition)?;
        let cells = envelope(&model);
        let trimmed = cells.iter().filter(|c| c.2 == 0).count();
        println!("{name}: {trimmed} of {} grid points trimmed", cells.len());
        draw_panel(panel, &format!("{name}: steady level trim"), &cells, labelled)?;
    }
    root.present()?;
    println!("wrote {}{}", output.display(), if labelled { "" } else { " (no font found: unlabelled)" });
    Ok(())
}
