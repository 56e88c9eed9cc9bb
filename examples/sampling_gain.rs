//! How much closer Sobol points get than random ones on the shipped glide study
//! (`scenes/studies/glide_drag_mc.toml`): the error of the mean range (final_north_m) and
//! glide time (ground_contact_time_s) against a large Sobol reference, at equal sample counts.
//! Prints the table of `docs/montecarlo.md` and writes `docs/montecarlo-sampling-gain.png`.
//!
//! `cargo run --release --example sampling_gain [-- REFERENCE_SAMPLES SEEDS LARGEST]`
//! (defaults 4096, 8, 1024): one reference run, then for each of SEEDS seeds one random and
//! one Sobol run of LARGEST samples, whose first 16, 32, …, LARGEST samples give the
//! estimates (a Sobol prefix of 2^k points is itself a scrambled net).

use std::path::Path;
use std::time::Instant;

use plotters::prelude::*;
use skyfleet::montecarlo::sampling::SamplingPlan;
use skyfleet::montecarlo::{RunOptions, Study, plots};

const STUDY: &str = "scenes/studies/glide_drag_mc.toml";
const OUTCOMES: [&str; 2] = ["final_north_m", "ground_contact_time_s"];
const FIGURE: &str = "docs/montecarlo-sampling-gain.png";
/// The reference's seed; the compared runs use seeds 1..=SEEDS.
const REFERENCE_SEED: u64 = 1_000_003;

/// The means of [`OUTCOMES`] over the first n samples, for each n in `counts`.
fn prefix_means(plan: SamplingPlan, samples: u64, seed: u64, counts: &[usize]) -> Vec<[f64; 2]> {
    let mut study = Study::from_scene(skyfleet::scene::load(Path::new(STUDY)).expect("the glide study loads")).expect("it is a study");
    study.override_run(Some(samples), Some(seed)).expect("sample count within range");
    study.override_sampling(plan).expect("two dispersions");
    let table = study.run(&RunOptions::new(2), &mut |_, _| {}).expect("the study flies").table();
    let columns = OUTCOMES.map(|name| table.outcome_column(name).expect("the study reports it"));
    counts.iter().map(|&n| columns.each_ref().map(|c| c[..n].iter().sum::<f64>() / n as f64)).collect()
}

fn main() {
    let arguments: Vec<u64> = std::env::args().skip(1).map(|a| a.parse().expect("whole numbers")).collect();
    let argument = |k: usize, default: u64| arguments.get(k).copied().unwrap_or(default);
    let (reference_samples, seeds, largest) = (argument(0, 4096), argument(1, 8), argument(2, 1024));
    let counts: Vec<usize> = (4..).map(|k| 1usize << k).take_while(|&n| n as u64 <= largest).collect();
    let started = Instant::now();
    let reference = prefix_means(SamplingPlan::Sobol, reference_samples, REFERENCE_SEED, &[reference_samples as usize])[0];
    println!("reference: {reference_samples} Sobol samples (seed {REFERENCE_SEED}) in {:.1} s: mean final_north_m {:.3} m, ground_contact_time_s {:.4} s", started.elapsed().as_secs_f64(), reference[0], reference[1]);
    let mut squared = vec![vec![vec![0.0; counts.len()]; 2]; 2]; // [plan][outcome][count]
    for seed in 1..=seeds {
        for (p, plan) in [SamplingPlan::Random, SamplingPlan::Sobol].into_iter().enumerate() {
            let started = Instant::now();
            for (c, means) in prefix_means(plan, largest, seed, &counts).iter().enumerate() {
                for o in 0..2 {
                    squared[p][o][c] += (means[o] - reference[o]).powi(2);
                }
            }
            eprintln!("seed {seed} {}: {:.1} s", plan.name(), started.elapsed().as_secs_f64());
        }
    }
    let rms: Vec<Vec<Vec<f64>>> = squared.iter().map(|plan| plan.iter().map(|o| o.iter().map(|s| (s / seeds as f64).sqrt()).collect()).collect()).collect();
    println!("| samples | range, random (m) | range, Sobol (m) | random/Sobol | glide time, random (s) | glide time, Sobol (s) | random/Sobol |");
    println!("|---|---|---|---|---|---|---|");
    for (c, n) in counts.iter().enumerate() {
        println!(
            "| {n} | {:.1} | {:.1} | {:.1} | {:.3} | {:.3} | {:.1} |",
            rms[0][0][c], rms[1][0][c], rms[0][0][c] / rms[1][0][c], rms[0][1][c], rms[1][1][c], rms[0][1][c] / rms[1][1][c]
        );
    }
    println!("RMS over {seeds} seeds of |mean − reference|; {:.0} s in all", started.elapsed().as_secs_f64());
    draw(&counts, &rms, seeds).expect("the figure is drawn");
    println!("wrote {FIGURE}");
}

/// Two log-log panels, range and glide time: RMS error against samples, random and Sobol.
fn draw(counts: &[usize], rms: &[Vec<Vec<f64>>], seeds: u64) -> Result<(), Box<dyn std::error::Error>> {
    plots::register_font()?;
    let root = BitMapBackend::new(FIGURE, (1200, 520)).into_drawing_area();
    root.fill(&WHITE)?;
    let panels = root.split_evenly((1, 2));
    let x = (counts[0] as f64 * 0.9)..(*counts.last().unwrap() as f64 * 1.1);
    let ticks: Vec<f64> = counts.iter().map(|&n| n as f64).collect();
    for (o, (panel, unit)) in panels.iter().zip(["m", "s"]).enumerate() {
        let all = rms.iter().flat_map(|plan| plan[o].iter().copied());
        let (low, high) = all.fold((f64::INFINITY, 0.0f64), |(l, h), v| (l.min(v), h.max(v)));
        let mut builder = ChartBuilder::on(panel);
        builder.margin(16);
        builder.caption(format!("{}: RMS error of the mean, {seeds} seeds", OUTCOMES[o]), ("sans-serif", 18)).x_label_area_size(40).y_label_area_size(70);
        let mut chart = builder.build_cartesian_2d(x.clone().log_scale().with_key_points(ticks.clone()), ((low * 0.7)..(high * 1.4)).log_scale())?;
        let mut mesh = chart.configure_mesh();
        mesh.x_desc("samples").y_desc(format!("RMS error ({unit})")).x_label_formatter(&|n| format!("{n:.0}")).y_label_formatter(&|e| format!("{e}"));
        mesh.draw()?;
        for (p, (name, colour)) in [("random", RGBColor(200, 50, 40)), ("Sobol (Owen-scrambled)", RGBColor(40, 90, 200))].into_iter().enumerate() {
            let line: Vec<(f64, f64)> = counts.iter().zip(&rms[p][o]).map(|(&n, &e)| (n as f64, e)).collect();
            chart.draw_series(LineSeries::new(line.clone(), colour.stroke_width(2)))?.label(name).legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2)));
            chart.draw_series(line.iter().map(|&p| Circle::new(p, 3, colour.filled())))?;
        }
        // N^(-1/2) through the first random point: the plain Monte Carlo rate.
        let start = rms[0][o][0] * (counts[0] as f64).sqrt();
        let slope = counts.iter().map(|&n| (n as f64, start / (n as f64).sqrt()));
        chart.draw_series(LineSeries::new(slope, RGBColor(150, 150, 150)))?.label("N^-1/2").legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], RGBColor(150, 150, 150)));
        chart.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).draw()?;
    }
    root.present()?;
    Ok(())
}
