//! `skyfleet linearize`: the linear model of eqs 1.82–1.83 about a trim, with the matrices
//! named by state, input, interface and output, the eigenvalues and the mode table. The
//! table form prints the modes first, then the trim, and the matrices only with
//! `--matrices`; the CSV form prints every matrix, then the modes.
//!
//! Exit codes as `skyfleet trim` (2 bad input, 3 no equilibrium).

use super::CliError;
use super::trim::{ConditionArgs, trim_text};
use crate::analysis::linearize::{Linearized, Named};
use crate::linear::Mode;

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
    /// Also print the matrices after the modes and the trim (the table form; CSV always has them).
    #[arg(long)]
    matrices: bool,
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

pub fn run(args: &LinearizeArgs) -> Result<(), CliError> {
    let trimmed = args.condition.solve()?;
    let linearized = Linearized::new(&trimmed);
    if args.json {
        println!("{}", serde_json::to_string_pretty(&linearized.to_json(&trimmed)).unwrap_or_default());
        return Ok(());
    }
    match args.format {
        MatrixFormat::Table => {
            println!("{}", mode_table(&linearized.systems));
            print!("{}", trim_text(&trimmed.definition.name, &trimmed.point));
            for matrix in linearized.named_matrices().iter().filter(|_| args.matrices) {
                println!("\n{}", matrix_table(matrix).trim_end());
            }
        }
        MatrixFormat::Csv => {
            for matrix in &linearized.named_matrices() {
                println!("{}", matrix_csv(matrix));
            }
            print!("{}", mode_csv(&linearized.systems));
        }
    }
    Ok(())
}
