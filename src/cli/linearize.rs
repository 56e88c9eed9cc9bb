//! `skyfleet linearize`: the linear model of eqs 1.82–1.83 about a trim, with the matrices
//! named by state, input, interface and output, the eigenvalues and the mode table.
//!
//! Exit codes as `skyfleet trim` (2 bad input, 3 no equilibrium).

use nalgebra::DMatrix;
use serde_json::{Map, Value, json};

use super::CliError;
use super::trim::{ConditionArgs, trim_json, trim_text};
use crate::linear::{self, INTERFACE_NAMES, LinearModel, Mode, OUTPUT_NAMES, StateSpace};
use crate::model::state::{CONTROL_NAMES, STATE_NAMES};

/// Text layout of the matrices.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum MatrixFormat {
    /// Aligned columns.
    #[default]
    Table,
    /// One CSV block per matrix, its name in the first header cell.
    Csv,
}

#[derive(clap::Args, Debug)]
pub struct LinearizeArgs {
    #[command(flatten)]
    condition: ConditionArgs,
    /// Print everything as one JSON object.
    #[arg(long)]
    json: bool,
    #[arg(long, value_enum, default_value_t = MatrixFormat::Table)]
    format: MatrixFormat,
}

/// One named matrix: rows and columns labelled.
struct Named<'a> {
    name: &'static str,
    rows: Vec<&'static str>,
    columns: Vec<&'static str>,
    values: &'a DMatrix<f64>,
}

fn named_matrices<'a>(linear: &'a LinearModel, lon: &'a StateSpace, lat: &'a StateSpace) -> Vec<Named<'a>> {
    let (x, u, v, y) = (STATE_NAMES.to_vec(), CONTROL_NAMES.to_vec(), INTERFACE_NAMES.to_vec(), OUTPUT_NAMES.to_vec());
    vec![
        Named { name: "A_prime", rows: x.clone(), columns: x.clone(), values: &linear.a_prime },
        Named { name: "B_prime", rows: x.clone(), columns: u.clone(), values: &linear.b_prime },
        Named { name: "A_lon", rows: lon.states.clone(), columns: lon.states.clone(), values: &lon.a },
        Named { name: "B_lon", rows: lon.states.clone(), columns: lon.inputs.clone(), values: &lon.b },
        Named { name: "A_lat", rows: lat.states.clone(), columns: lat.states.clone(), values: &lat.a },
        Named { name: "B_lat", rows: lat.states.clone(), columns: lat.inputs.clone(), values: &lat.b },
        Named { name: "A", rows: x.clone(), columns: x.clone(), values: &linear.a },
        Named { name: "B", rows: x.clone(), columns: v.clone(), values: &linear.b },
        Named { name: "C", rows: y.clone(), columns: x.clone(), values: &linear.c },
        Named { name: "D", rows: y, columns: u.clone(), values: &linear.d },
        Named { name: "E", rows: v.clone(), columns: x, values: &linear.e },
        Named { name: "F", rows: v, columns: u, values: &linear.f },
    ]
}

fn matrix_rows(values: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..values.nrows()).map(|i| values.row(i).iter().copied().collect()).collect()
}

fn matrix_table(matrix: &Named) -> String {
    let width = matrix.columns.iter().map(|c| c.len()).max().unwrap_or(0).max(13);
    let label = matrix.rows.iter().map(|r| r.len()).max().unwrap_or(0).max(matrix.name.len());
    let mut out = format!("{:<label$}", matrix.name);
    for column in &matrix.columns {
        out.push_str(&format!(" {column:>width$}"));
    }
    out.push('\n');
    for (i, row) in matrix.rows.iter().enumerate() {
        out.push_str(&format!("{row:<label$}"));
        for j in 0..matrix.columns.len() {
            out.push_str(&format!(" {:>width$.6e}", matrix.values[(i, j)]));
        }
        out.push('\n');
    }
    out
}

fn matrix_csv(matrix: &Named) -> String {
    let mut out = format!("{},{}\n", matrix.name, matrix.columns.join(","));
    for (i, row) in matrix.rows.iter().enumerate() {
        let cells: Vec<String> = (0..matrix.columns.len()).map(|j| format!("{:e}", matrix.values[(i, j)])).collect();
        out.push_str(&format!("{row},{}\n", cells.join(",")));
    }
    out
}

fn optional(value: Option<f64>) -> String {
    value.map_or_else(|| "-".to_string(), |v| format!("{v:.6}"))
}

fn mode_line(system: &str, mode: &Mode) -> String {
    let lambda = mode.eigenvalue;
    let eigenvalue = if mode.is_pair { format!("{:.6} ± {:.6}j", lambda.re, lambda.im) } else { format!("{:.6}", lambda.re) };
    format!(
        "{system:<12} {:<22} {eigenvalue:>24} {:>10.6} {:>10} {:>10} {:>10} {:>10} {:>10}  {}\n",
        mode.name,
        mode.natural_frequency_radps,
        optional(mode.damping_ratio),
        optional(mode.period_s),
        optional(mode.time_constant_s),
        optional(mode.time_to_half_s),
        optional(mode.time_to_double_s),
        mode.dominant_state
    )
}

fn mode_table(systems: &[(&str, Vec<Mode>)]) -> String {
    let mut out = format!(
        "{:<12} {:<22} {:>24} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10}  {}\n",
        "system", "mode", "eigenvalue_per_s", "wn_radps", "zeta", "period_s", "tau_s", "t_half_s", "t_double_s", "dominant"
    );
    for (system, modes) in systems {
        for mode in modes {
            out.push_str(&mode_line(system, mode));
        }
    }
    out
}

fn mode_csv(systems: &[(&str, Vec<Mode>)]) -> String {
    let mut out = "modes,system,re_per_s,im_per_s,wn_radps,zeta,period_s,tau_s,t_half_s,t_double_s,dominant\n".to_string();
    let cell = |value: Option<f64>| value.map_or_else(String::new, |v| format!("{v:e}"));
    for (system, modes) in systems {
        for m in modes {
            out.push_str(&format!(
                "{},{system},{:e},{:e},{:e},{},{},{},{},{},{}\n",
                m.name,
                m.eigenvalue.re,
                m.eigenvalue.im,
                m.natural_frequency_radps,
                cell(m.damping_ratio),
                cell(m.period_s),
                cell(m.time_constant_s),
                cell(m.time_to_half_s),
                cell(m.time_to_double_s),
                m.dominant_state
            ));
        }
    }
    out
}

fn mode_json(mode: &Mode, states: &[&str]) -> Value {
    let vector: Map<String, Value> =
        states.iter().zip(&mode.eigenvector).map(|(s, c)| (s.to_string(), json!([c.re, c.im]))).collect();
    json!({
        "name": mode.name,
        "eigenvalue": [mode.eigenvalue.re, mode.eigenvalue.im],
        "is_pair": mode.is_pair,
        "natural_frequency_radps": mode.natural_frequency_radps,
        "damping_ratio": mode.damping_ratio,
        "period_s": mode.period_s,
        "time_constant_s": mode.time_constant_s,
        "time_to_half_s": mode.time_to_half_s,
        "time_to_double_s": mode.time_to_double_s,
        "dominant_state": mode.dominant_state,
        "eigenvector": vector,
    })
}

fn eigenvalues_json(space: &StateSpace) -> Value {
    json!(linear::eigenvalues(&space.a).iter().map(|l| [l.re, l.im]).collect::<Vec<_>>())
}

pub fn run(args: &LinearizeArgs) -> Result<(), CliError> {
    let (definition, model, point) = args.condition.solve()?;
    let linear = linear::linearize(&model, &point);
    let (full, lon, lat) = (linear.full(), linear.longitudinal(), linear.lateral());
    let speed = point.true_airspeed_mps;
    let systems = [
        ("longitudinal", linear::modes(&lon, speed)),
        ("lateral", linear::modes(&lat, speed)),
        ("full", linear::modes(&full, speed)),
    ];
    let matrices = named_matrices(&linear, &lon, &lat);
    if args.json {
        let matrix_values: Map<String, Value> = matrices
            .iter()
            .map(|m| (m.name.to_string(), json!({"rows": m.rows, "columns": m.columns, "values": matrix_rows(m.values)})))
            .collect();
        let modes: Map<String, Value> = systems
            .iter()
            .zip([&lon, &lat, &full])
            .map(|((name, modes), space)| (name.to_string(), json!(modes.iter().map(|m| mode_json(m, &space.states)).collect::<Vec<_>>())))
            .collect();
        let out = json!({
            "trim": trim_json(&definition.name, &point),
            "states": STATE_NAMES, "inputs": CONTROL_NAMES, "interface": INTERFACE_NAMES, "outputs": OUTPUT_NAMES,
            "matrices": matrix_values,
            "eigenvalues": {"longitudinal": eigenvalues_json(&lon), "lateral": eigenvalues_json(&lat), "full": eigenvalues_json(&full)},
            "modes": modes,
        });
        println!("{}", serde_json::to_string_pretty(&out).unwrap_or_default());
        return Ok(());
    }
    let render = |m: &Named| if args.format == MatrixFormat::Csv { matrix_csv(m) } else { matrix_table(m) };
    if args.format == MatrixFormat::Table {
        println!("{}", trim_text(&definition.name, &point));
    }
    for matrix in &matrices {
        println!("{}", render(matrix));
    }
    match args.format {
        MatrixFormat::Table => print!("{}", mode_table(&systems)),
        MatrixFormat::Csv => print!("{}", mode_csv(&systems)),
    }
    Ok(())
}
