//! The trajectory fan's data: altitude and airspeed over time of the first `fan_samples`
//! flown samples, kept in `fan.json` beside the outcome table so that `skyfleet merge` can
//! draw the same fan a single run draws.
//!
//! Values are f32 (what the plots need) written by serde_json's shortest round trip, so a
//! fan read back holds exactly the values it was written from.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::MonteCarloError;
use crate::model::input_file::{MAX_STUDY_FILE_BYTES, read_text};

/// The fan's file in a study folder.
pub const FAN_FILE: &str = "fan.json";

/// Altitude and airspeed of the fan's samples: `times_s`, then [time][slot] values.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Fan {
    /// How many samples the study's fan holds at most (`[monte_carlo] fan_samples`).
    pub fan_samples: u64,
    /// Sample index of each slot, ascending.
    pub samples: Vec<u64>,
    pub times_s: Vec<f64>,
    pub altitude_m: Vec<f32>,
    pub airspeed_mps: Vec<f32>,
}

impl Fan {
    /// Writes `fan.json` into `folder`.
    pub fn write(&self, folder: &Path) -> Result<(), MonteCarloError> {
        let path = folder.join(FAN_FILE);
        let text = serde_json::to_string(self).map_err(|e| file_error(&path, e.to_string()))?;
        crate::whole_file::write_whole(&path, (text + "\n").as_bytes()).map_err(|e| file_error(&path, e.source.to_string()))
    }

    /// Reads `folder`'s `fan.json`; `None` if the folder has none.
    pub fn read(folder: &Path) -> Result<Option<Fan>, MonteCarloError> {
        let path = folder.join(FAN_FILE);
        let text = match read_text(&path, MAX_STUDY_FILE_BYTES) {
            Ok(text) => text,
            Err(error) if error.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(error) => return Err(file_error(&path, error.to_string())),
        };
        let fan: Fan = serde_json::from_str(&text).map_err(|e| file_error(&path, e.to_string()))?;
        let cells = fan.times_s.len() * fan.samples.len();
        if fan.altitude_m.len() != cells || fan.airspeed_mps.len() != cells {
            return Err(file_error(&path, format!("{} times × {} samples need {cells} values per quantity", fan.times_s.len(), fan.samples.len())));
        }
        Ok(Some(fan))
    }

    /// The shards' fans as one study's: the first `fan_samples` samples of all of them by
    /// sample index, which is the fan a single run records (shards are contiguous ranges of
    /// samples, and each shard's fan holds its own first samples).
    pub fn merge(parts: Vec<Fan>) -> Result<Fan, MonteCarloError> {
        let mut parts = parts.into_iter();
        let first = parts.next().ok_or_else(|| MonteCarloError::Merge("no fans given".into()))?;
        let (fan_samples, times_s) = (first.fan_samples, first.times_s.clone());
        let mut columns: Vec<(u64, Vec<f32>, Vec<f32>)> = Vec::new();
        for part in std::iter::once(first).chain(parts) {
            if part.fan_samples != fan_samples || part.times_s != times_s {
                return Err(MonteCarloError::Merge("the fans are not from the same study (fan_samples or sampling times differ)".into()));
            }
            for (slot, &sample) in part.samples.iter().enumerate() {
                let column = |values: &[f32]| values.iter().skip(slot).step_by(part.samples.len()).copied().collect();
                columns.push((sample, column(&part.altitude_m), column(&part.airspeed_mps)));
            }
        }
        columns.sort_by_key(|(sample, _, _)| *sample);
        columns.dedup_by_key(|(sample, _, _)| *sample);
        columns.truncate(fan_samples as usize);
        let row_major = |pick: fn(&(u64, Vec<f32>, Vec<f32>)) -> &Vec<f32>| {
            (0..times_s.len()).flat_map(|time| columns.iter().map(move |column| pick(column)[time])).collect()
        };
        Ok(Fan {
            fan_samples,
            samples: columns.iter().map(|(sample, _, _)| *sample).collect(),
            altitude_m: row_major(|column| &column.1),
            airspeed_mps: row_major(|column| &column.2),
            times_s,
        })
    }
}

fn file_error(path: &Path, message: String) -> MonteCarloError {
    MonteCarloError::File { path: path.display().to_string(), message }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fan of `samples` at times 0, 1, 2 whose values encode (sample, time).
    fn fan(fan_samples: u64, samples: &[u64]) -> Fan {
        let cell = |time: usize, sample: u64| (sample * 10 + time as u64) as f32;
        let values: Vec<f32> = (0..3).flat_map(|time| samples.iter().map(move |&s| cell(time, s))).collect();
        Fan { fan_samples, samples: samples.to_vec(), times_s: vec![0.0, 1.0, 2.0], altitude_m: values.clone(), airspeed_mps: values.iter().map(|v| -v).collect() }
    }

    #[test]
    fn merged_shards_give_the_single_runs_first_samples() {
        // A 7-sample study with a 4-sample fan, flown as shards [0, 3) and [3, 7).
        let merged = Fan::merge(vec![fan(4, &[3, 4, 5, 6]), fan(4, &[0, 1, 2])]).unwrap();
        assert_eq!(merged, fan(4, &[0, 1, 2, 3]));
        // Fewer samples than the fan holds: all of them.
        assert_eq!(Fan::merge(vec![fan(9, &[0, 2]), fan(9, &[4])]).unwrap(), fan(9, &[0, 2, 4]));
        assert!(Fan::merge(vec![fan(4, &[0]), fan(5, &[1])]).is_err(), "different studies");
    }

    #[test]
    fn a_fan_reads_back_exactly() {
        let folder = std::env::temp_dir().join(format!("skyfleet-test-{}-fan", std::process::id()));
        std::fs::create_dir_all(&folder).unwrap();
        let mut written = fan(4, &[0, 1]);
        written.altitude_m[0] = 8000.123_5;
        written.airspeed_mps[1] = f32::MIN_POSITIVE;
        written.write(&folder).unwrap();
        assert_eq!(Fan::read(&folder).unwrap(), Some(written));
        std::fs::remove_file(folder.join(FAN_FILE)).unwrap();
        assert_eq!(Fan::read(&folder).unwrap(), None);
    }
}
