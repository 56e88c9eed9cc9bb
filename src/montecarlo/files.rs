//! The study's files: `outcomes.csv` (one row per sample), `summary.json` (statistics), and
//! merging shards' tables back into the single-run files.
//!
//! Both are functions of the rows alone (plus the study size and seed), written with a fixed
//! column order and Rust's shortest round-trip float formatting (`{:?}`; NaN as an empty
//! cell), so the same samples give the same bytes however they were flown, and a table read
//! back gives exactly the values it was written from.

use std::fmt::Write as _;
use std::path::Path;

use serde::Serialize;

use super::analysis::Analysis;
use super::intervals::{CONFIDENCE, Happened, Intervals};
use super::requirements::RequirementResult;
use super::sampling::SamplingPlan;
use super::sensitivity::Sensitivity;
use super::stats::Statistics;
use super::study::{STATUSES, SampleRow, StudyResults};
use super::{MonteCarloError, Shard};
use crate::model::input_file::{MAX_STUDY_FILE_BYTES, read_text};

/// A study's table: what `outcomes.csv` holds, with the study's size and seed.
#[derive(Clone, Debug, PartialEq)]
pub struct OutcomeTable {
    pub samples: u64,
    pub seed: u64,
    pub input_names: Vec<String>,
    pub outcome_names: Vec<String>,
    pub rows: Vec<SampleRow>,
    /// Sampling plan, requirements and main outcomes (stated in `summary.json`).
    pub analysis: Analysis,
}

/// `summary.json`.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    /// Samples of the whole study.
    pub samples: u64,
    pub seed: u64,
    /// The sampling plan, absent for `random`.
    #[serde(skip_serializing_if = "is_random")]
    pub sampling: SamplingPlan,
    /// `I/K` for one shard, absent for a whole (or merged) study.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shard: Option<String>,
    /// Rows in this table.
    pub rows: usize,
    /// Rows per status, in a fixed order.
    pub statuses: Vec<StatusCount>,
    pub inputs: Vec<Named>,
    pub outcomes: Vec<Named>,
    /// The requirements' verdicts, absent without requirements.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub requirements: Vec<RequirementResult>,
    /// Outcomes with convergence and sensitivity plots.
    pub main_outcomes: Vec<String>,
    /// For each main outcome, the inputs ranked by |Spearman ρ|.
    pub sensitivity: Vec<Sensitivity>,
}

fn is_random(plan: &SamplingPlan) -> bool {
    *plan == SamplingPlan::Random
}

#[derive(Clone, Debug, Serialize)]
pub struct StatusCount {
    pub status: String,
    pub count: usize,
}

/// Statistics of one named column.
#[derive(Clone, Debug, Serialize)]
pub struct Named {
    pub name: String,
    #[serde(flatten)]
    pub statistics: Statistics,
    /// Confidence intervals of the mean and the percentiles.
    pub intervals: Intervals,
    /// Outcomes only: the fraction of samples with a value and its interval.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub happened: Option<Happened>,
}

impl Named {
    /// The statistics and intervals of one column; `rows` (outcomes) adds how often it has a value.
    fn of(name: &str, values: &[f64], rows: Option<usize>) -> Self {
        let statistics = Statistics::of(values);
        let intervals = Intervals::of(values, &statistics, CONFIDENCE);
        let happened = rows.and_then(|rows| Happened::of(statistics.count as u64, rows as u64, CONFIDENCE));
        Named { name: name.to_string(), statistics, intervals, happened }
    }
}

/// A cell's value: empty is a missing value (NaN); anything else must be a finite number
/// (`to_csv` never writes NaN, inf or text, so they mean a damaged or edited table).
fn cell_value(text: &str, column: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        _ if text.is_empty() => Ok(f64::NAN),
        Ok(value) if value.is_finite() => Ok(value),
        _ => Err(format!("column `{column}`: '{text}' is not a finite number (an empty cell is a missing value)")),
    }
}

fn cell(value: f64) -> String {
    if value.is_nan() { String::new() } else { format!("{value:?}") }
}

impl OutcomeTable {
    /// The CSV text: `sample,status,<inputs>,<outcomes>`, by the `csv` crate (a name with a
    /// comma, quote or line break is quoted, RFC 4180; `\n` ends every record).
    pub fn to_csv(&self, origin: &Path) -> Result<String, MonteCarloError> {
        let header = ["sample", "status"].into_iter().map(str::to_string).chain(self.input_names.iter().cloned()).chain(self.outcome_names.iter().cloned());
        let mut writer = csv::Writer::from_writer(Vec::with_capacity(16 * (self.rows.len() + 1) * (2 + self.input_names.len() + self.outcome_names.len())));
        let failed = |e: csv::Error| MonteCarloError::File { path: origin.display().to_string(), message: e.to_string() };
        writer.write_record(header).map_err(failed)?;
        for row in &self.rows {
            let values = row.inputs.iter().chain(&row.outcomes).map(|v| cell(*v));
            writer.write_record([row.index.to_string(), row.status.clone()].into_iter().chain(values)).map_err(failed)?;
        }
        let bytes = writer.into_inner().map_err(|e| failed(e.into_error().into()))?;
        String::from_utf8(bytes).map_err(|e| MonteCarloError::File { path: origin.display().to_string(), message: e.to_string() })
    }

    /// Parses `outcomes.csv` text (its study size and seed come from the summary), by the
    /// `csv` crate: quoted fields, `\r\n` or `\n` line ends; blank lines are skipped. An error
    /// names the text line its record starts on and the column.
    pub fn from_csv(text: &str, samples: u64, seed: u64, origin: &str) -> Result<Self, MonteCarloError> {
        let bad = |line: u64, message: String| MonteCarloError::File { path: origin.to_string(), message: format!("line {line}: {message}") };
        let mut records = csv::ReaderBuilder::new().has_headers(false).flexible(true).from_reader(text.as_bytes()).into_records();
        // The text line of a record's first character: the crate's count misses the `\n` of
        // a `\r\n` (its record starts at that `\n`) and breaks inside quoted cells.
        let line_at = |position: Option<&csv::Position>| {
            let start = position.map_or(0, |p| p.byte() as usize);
            let first = text.bytes().skip(start).take_while(|b| matches!(b, b'\r' | b'\n')).count() + start;
            text.bytes().take(first).filter(|&b| b == b'\n').count() as u64 + 1
        };
        let unreadable = |e: csv::Error| bad(line_at(e.position()), e.to_string());
        let header = records.next().ok_or_else(|| bad(1, "empty file".into()))?.map_err(unreadable)?;
        let header: Vec<&str> = header.iter().collect();
        if header.len() < 2 || header[0] != "sample" || header[1] != "status" {
            return Err(bad(1, "the header must start with sample,status".into()));
        }
        let outcome_start = header.iter().position(|h| !h.contains('.') && !h.contains('[') && *h != "sample" && *h != "status").unwrap_or(header.len());
        let input_names: Vec<String> = header[2..outcome_start].iter().map(|s| s.to_string()).collect();
        let outcome_names: Vec<String> = header[outcome_start..].iter().map(|s| s.to_string()).collect();
        let mut rows = Vec::new();
        for record in records {
            let cells = record.map_err(unreadable)?;
            let line = || line_at(cells.position());
            if cells.len() != header.len() {
                return Err(bad(line(), format!("{} cells, the header has {}", cells.len(), header.len())));
            }
            let index = cells[0].parse().map_err(|_| bad(line(), format!("sample '{}' is not an index", &cells[0])))?;
            let values = cells.iter().skip(2).zip(&header[2..]).map(|(c, column)| cell_value(c, column).map_err(|m| bad(line(), m))).collect::<Result<Vec<_>, _>>()?;
            let (inputs, outcomes) = values.split_at(input_names.len());
            rows.push(SampleRow { index, status: cells[1].to_string(), inputs: inputs.to_vec(), outcomes: outcomes.to_vec() });
        }
        Ok(OutcomeTable { samples, seed, input_names, outcome_names, rows, analysis: Analysis::default() })
    }

    /// Statistics of every column, over the rows in order.
    pub fn summary(&self, shard: Shard) -> Summary {
        let inputs = self.input_names.iter().enumerate().map(|(j, name)| Named::of(name, &self.input_column(j), None)).collect();
        let outcomes = self.outcome_names.iter().enumerate().map(|(j, name)| Named::of(name, &self.outcome_values(j), Some(self.rows.len()))).collect();
        let statuses = STATUSES.iter().map(|s| StatusCount { status: s.to_string(), count: self.rows.iter().filter(|r| r.status == *s).count() }).collect();
        Summary {
            samples: self.samples,
            seed: self.seed,
            sampling: self.analysis.sampling,
            shard: (!shard.is_whole()).then(|| shard.to_string()),
            rows: self.rows.len(),
            statuses,
            inputs,
            outcomes,
            requirements: self.analysis.verdicts(&|name| self.outcome_column(name)),
            main_outcomes: self.analysis.main_outcomes.clone(),
            sensitivity: self.analysis.sensitivity(&self.inputs(), &|name| self.outcome_column(name)),
        }
    }

    /// The values of outcome `name` in row order (`None` if the table has no such column).
    pub fn outcome_column(&self, name: &str) -> Option<Vec<f64>> {
        let j = self.outcome_names.iter().position(|n| n == name)?;
        Some(self.outcome_values(j))
    }

    /// The values of outcome `j` in row order.
    pub fn outcome_values(&self, j: usize) -> Vec<f64> {
        self.rows.iter().map(|r| r.outcomes[j]).collect()
    }

    /// The values of input `j` in row order.
    pub fn input_column(&self, j: usize) -> Vec<f64> {
        self.rows.iter().map(|r| r.inputs[j]).collect()
    }

    /// Every input's name and values in row order.
    pub fn inputs(&self) -> Vec<(&str, Vec<f64>)> {
        self.input_names.iter().enumerate().map(|(j, name)| (name.as_str(), self.input_column(j))).collect()
    }

    /// Writes `outcomes.csv` and `summary.json` into `folder` (created if needed).
    pub fn write(&self, folder: &Path, shard: Shard) -> Result<Summary, MonteCarloError> {
        std::fs::create_dir_all(folder).map_err(|e| io_error(folder, e))?;
        let csv = folder.join("outcomes.csv");
        crate::whole_file::write_whole(&csv, self.to_csv(&csv)?.as_bytes()).map_err(|e| io_error(&csv, e.source))?;
        let summary = self.summary(shard);
        let json = folder.join("summary.json");
        let mut text = serde_json::to_string_pretty(&summary).map_err(|e| MonteCarloError::File { path: json.display().to_string(), message: e.to_string() })?;
        text.push('\n');
        crate::whole_file::write_whole(&json, text.as_bytes()).map_err(|e| io_error(&json, e.source))?;
        Ok(summary)
    }

    /// Reads a study folder's `outcomes.csv`, with the size and seed from its `summary.json`.
    pub fn read(folder: &Path) -> Result<Self, MonteCarloError> {
        let json_path = folder.join("summary.json");
        let json: serde_json::Value = serde_json::from_str(&read_text(&json_path, MAX_STUDY_FILE_BYTES).map_err(|e| io_error(&json_path, e))?)
            .map_err(|e| MonteCarloError::File { path: json_path.display().to_string(), message: e.to_string() })?;
        let number = |key: &str| {
            json.get(key).and_then(serde_json::Value::as_u64).ok_or_else(|| MonteCarloError::File { path: json_path.display().to_string(), message: format!("no `{key}`") })
        };
        let (samples, seed) = (number("samples")?, number("seed")?);
        let csv_path = folder.join("outcomes.csv");
        let text = read_text(&csv_path, MAX_STUDY_FILE_BYTES).map_err(|e| io_error(&csv_path, e))?;
        let mut table = Self::from_csv(&text, samples, seed, &csv_path.display().to_string())?;
        table.analysis = Analysis::from_summary(&json, &table.outcome_names).map_err(|message| MonteCarloError::File { path: json_path.display().to_string(), message })?;
        Ok(table)
    }

    /// Combines shard tables of one study: same columns, size and seed, every sample exactly
    /// once; rows sorted by sample index.
    pub fn merge(parts: Vec<OutcomeTable>) -> Result<Self, MonteCarloError> {
        let mut parts = parts.into_iter();
        let mut merged = parts.next().ok_or_else(|| MonteCarloError::Merge("no folders given".into()))?;
        for part in parts {
            if (part.samples, part.seed, &part.input_names, &part.outcome_names) != (merged.samples, merged.seed, &merged.input_names, &merged.outcome_names) {
                return Err(MonteCarloError::Merge(format!(
                    "the tables are not from the same study (samples {} vs {}, seed {} vs {}, or different columns)",
                    part.samples, merged.samples, part.seed, merged.seed
                )));
            }
            if part.analysis != merged.analysis {
                return Err(MonteCarloError::Merge("the tables are not from the same study (sampling plan, requirements or main outcomes differ)".into()));
            }
            merged.rows.extend(part.rows);
        }
        merged.rows.sort_by_key(|r| r.index);
        for (expected, row) in merged.rows.iter().enumerate() {
            if row.index != expected as u64 {
                let what = if row.index < expected as u64 { "twice" } else { "missing" };
                let sample = if what == "twice" { row.index } else { expected as u64 };
                return Err(MonteCarloError::Merge(format!("sample {sample} is {what} (give every shard of the study exactly once)")));
            }
        }
        if merged.rows.len() as u64 != merged.samples {
            return Err(MonteCarloError::Merge(format!("samples {}..{} are missing (give every shard)", merged.rows.len(), merged.samples)));
        }
        Ok(merged)
    }
}

fn io_error(path: &Path, error: std::io::Error) -> MonteCarloError {
    MonteCarloError::File { path: path.display().to_string(), message: error.to_string() }
}

/// Widest name column of the summary table; longer names get a line of their own.
const NAME_WIDTH: usize = 24;

/// Relative spread below which an outcome is shown as constant: max − min ≤ 1e-9 ·
/// max(|min|, |max|) (rounding noise of a value that cannot vary, not a dispersion).
pub const CONSTANT_RELATIVE_TOLERANCE: f64 = 1e-9;

/// The single value of a column whose samples all agree within
/// [`CONSTANT_RELATIVE_TOLERANCE`], if there are at least two samples.
pub fn constant_value(statistics: &Statistics) -> Option<f64> {
    let (min, max) = (statistics.min?, statistics.max?);
    (statistics.count >= 2 && max - min <= CONSTANT_RELATIVE_TOLERANCE * min.abs().max(max.abs())).then_some(statistics.mean.unwrap_or(min))
}

/// The statistics as an aligned text table at most 120 columns wide: count, mean, std, min,
/// p5, p50, p95, max (p1 and p99 are in summary.json), constant columns as `constant V`.
pub fn summary_table(summary: &Summary) -> String {
    let mut out = String::new();
    let columns = ["count", "mean", "std", "min", "p5", "p50", "p95", "max"];
    let width = summary.outcomes.iter().chain(&summary.inputs).map(|n| n.name.len()).max().unwrap_or(8).clamp(8, NAME_WIDTH);
    let _ = write!(out, "{:<width$}", "");
    for c in columns {
        let _ = write!(out, " {c:>11}");
    }
    out.push('\n');
    for (title, rows) in [("inputs", &summary.inputs), ("outcomes", &summary.outcomes)] {
        let _ = writeln!(out, "{title}:");
        for named in rows {
            out.push_str(&statistics_line(named, width));
        }
    }
    let _ = writeln!(
        out,
        "{:.0} % intervals: under count the fraction of samples with a value (Clopper–Pearson), under mean Student t,\n\
         under the percentiles order statistics (- where too few samples); constant: max − min ≤ {:e} × |value|",
        100.0 * CONFIDENCE,
        CONSTANT_RELATIVE_TOLERANCE
    );
    out
}

/// One column's statistics (its name on a line of its own when too long), then its intervals.
fn statistics_line(named: &Named, width: usize) -> String {
    let s = &named.statistics;
    let mut out = String::new();
    let name = if named.name.len() > width {
        let _ = writeln!(out, "{}", named.name);
        ""
    } else {
        named.name.as_str()
    };
    let _ = write!(out, "{name:<width$} {:>11}", s.count);
    if let Some(value) = constant_value(s) {
        let _ = writeln!(out, "  constant {}", short(value));
        return out;
    }
    for value in [s.mean, s.std, s.min, s.p5, s.p50, s.p95, s.max] {
        let _ = write!(out, " {:>11}", value.map_or_else(|| "-".to_string(), short));
    }
    out.push('\n');
    out.push_str(&interval_lines(named, width));
    out
}

/// The low and high lines of a column's intervals, under the statistics they bound.
fn interval_lines(named: &Named, width: usize) -> String {
    let cell = |value: Option<f64>| value.map_or_else(|| "-".to_string(), short);
    let percent = |fraction: f64| format!("{:.1} %", 100.0 * fraction);
    let mut out = String::new();
    for (side, label) in [(0, "low"), (1, "high")] {
        let happened = named.happened.as_ref().map_or_else(String::new, |h| percent(h.interval[side]));
        let mean = named.intervals.mean.map(|m| m[side]);
        let _ = write!(out, "{:<width$} {happened:>11} {:>11} {:>11} {:>11}", format!("  {:.0} % {label}", 100.0 * named.intervals.confidence), cell(mean), "", "");
        let [_, p5, p50, p95, _] = named.intervals.percentiles();
        for interval in [p5, p50, p95] {
            let _ = write!(out, " {:>11}", cell(interval[side]));
        }
        out.push('\n');
    }
    out
}

/// A number in at most 11 characters with 5 significant digits.
fn short(value: f64) -> String {
    let magnitude = value.abs();
    if magnitude != 0.0 && !(1e-3..1e6).contains(&magnitude) { format!("{value:.4e}") } else { format!("{:.*}", decimals(magnitude), value) }
}

fn decimals(magnitude: f64) -> usize {
    if magnitude == 0.0 { 1 } else { (4 - magnitude.log10().floor() as i64).clamp(0, 7) as usize }
}

impl StudyResults {
    /// The outcome table of these results.
    pub fn table(&self) -> OutcomeTable {
        OutcomeTable {
            samples: self.samples,
            seed: self.seed,
            input_names: self.input_names.clone(),
            outcome_names: self.outcome_names.clone(),
            rows: self.rows.clone(),
            analysis: self.analysis.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(input_names: &[&str], outcome_names: &[&str], rows: &[(u64, &str, [f64; 2])]) -> OutcomeTable {
        OutcomeTable {
            samples: rows.len() as u64,
            seed: 7,
            input_names: input_names.iter().map(|s| s.to_string()).collect(),
            outcome_names: outcome_names.iter().map(|s| s.to_string()).collect(),
            rows: rows.iter().map(|&(index, status, [input, outcome])| SampleRow { index, status: status.into(), inputs: vec![input], outcomes: vec![outcome] }).collect(),
            analysis: Analysis::default(),
        }
    }

    #[test]
    fn plain_names_are_written_unquoted_with_shortest_round_trip_numbers() {
        let t = table(&["aircraft.mass_kg"], &["final_east_m"], &[(0, "flying", [0.1, f64::NAN]), (1, "landed", [-2.5e-300, 1e21])]);
        let text = t.to_csv(Path::new("outcomes.csv")).unwrap();
        assert_eq!(text, "sample,status,aircraft.mass_kg,final_east_m\n0,flying,0.1,\n1,landed,-2.5e-300,1e21\n");
    }

    #[test]
    fn names_with_commas_and_quotes_round_trip_through_write_and_merge() {
        let names = (["wind.\"gust\",east_mps"], ["range, \"ground\" m"]);
        let rows = [(1, "flying", [1.5, 2.0]), (0, "landed", [-0.25, f64::NAN])];
        let (first, second) = (table(&names.0, &names.1, &rows[..1]), table(&names.0, &names.1, &rows[1..]));
        let text = first.to_csv(Path::new("a.csv")).unwrap();
        assert_eq!(text, "sample,status,\"wind.\"\"gust\"\",east_mps\",\"range, \"\"ground\"\" m\"\n1,flying,1.5,2.0\n");
        let read = |t: &OutcomeTable| OutcomeTable::from_csv(&t.to_csv(Path::new("x.csv")).unwrap(), 2, 7, "x.csv").unwrap();
        let (a, b) = (read(&first), read(&second));
        assert_eq!((a.input_names.clone(), a.outcome_names.clone()), (vec![names.0[0].to_string()], vec![names.1[0].to_string()]));
        let merged = OutcomeTable::merge(vec![a, b]).unwrap();
        assert_eq!(merged.rows.iter().map(|r| (r.index, r.inputs[0])).collect::<Vec<_>>(), [(0, -0.25), (1, 1.5)]);
        assert!(merged.rows[0].outcomes[0].is_nan() && merged.rows[1].outcomes[0] == 2.0);
    }

    #[test]
    fn bad_records_name_the_line_they_start_on_and_the_column() {
        let error = |text: &str| OutcomeTable::from_csv(text, 2, 7, "o.csv").unwrap_err().to_string();
        let header = "sample,status,a.x_m,b_m\n";
        assert_eq!(error(""), "o.csv: line 1: empty file");
        assert_eq!(error("index,status\n"), "o.csv: line 1: the header must start with sample,status");
        assert_eq!(error(&format!("{header}0,flying,1.0,2.0\n1,flying,1.0\n")), "o.csv: line 3: 3 cells, the header has 4");
        assert_eq!(error(&format!("{header}0,flying,1.0,inf\n")), "o.csv: line 2: column `b_m`: 'inf' is not a finite number (an empty cell is a missing value)");
        assert_eq!(error(&format!("{header}x,flying,1.0,2.0\n")), "o.csv: line 2: sample 'x' is not an index");
        // CRLF line ends, a quoted cell, a blank line, and a quoted line break (lines 2–3).
        assert_eq!(error(&format!("{header}0,flying,1.0,2.0\r\n1,flying,1.0,\"1e999\"\r\n")), "o.csv: line 3: column `b_m`: '1e999' is not a finite number (an empty cell is a missing value)");
        assert_eq!(error(&format!("{header}\n0,\"fly\ning\",1.0,2.0\r\n1,flying,1.0,\"1e999\"\r\n")), "o.csv: line 5: column `b_m`: '1e999' is not a finite number (an empty cell is a missing value)");
    }
}
