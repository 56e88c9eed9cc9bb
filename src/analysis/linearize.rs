//! The linear model of eqs 1.82–1.83 about a trim with its matrices named by state, input,
//! interface and output, the eigenvalues and the named modes: what `skyfleet linearize`
//! prints and `skyfleet.linearize` returns.

use nalgebra::DMatrix;
use serde_json::{Map, Value, json};

use super::trim::{Trimmed, trim_json};
use crate::linear::{self, INTERFACE_NAMES, LinearModel, Mode, OUTPUT_NAMES, StateSpace};
use crate::model::fields::{CONTROL_FIELDS, STATE_FIELDS};

/// The linearisation about a trim: the full model, its longitudinal and lateral parts, and
/// the modes of each (longitudinal, lateral, full).
pub struct Linearized {
    pub linear: LinearModel,
    pub full: StateSpace,
    pub longitudinal: StateSpace,
    pub lateral: StateSpace,
    pub systems: [(&'static str, Vec<Mode>); 3],
}

/// One named matrix: rows and columns labelled.
pub struct Named<'a> {
    pub name: &'static str,
    pub rows: Vec<&'static str>,
    pub columns: Vec<&'static str>,
    pub values: &'a DMatrix<f64>,
}

impl Linearized {
    pub fn new(trimmed: &Trimmed) -> Self {
        let linear = linear::linearize(&trimmed.model, &trimmed.point);
        let (full, longitudinal, lateral) = (linear.full(), linear.longitudinal(), linear.lateral());
        let speed = trimmed.point.true_airspeed_mps;
        let systems = [
            ("longitudinal", linear::modes(&longitudinal, speed)),
            ("lateral", linear::modes(&lateral, speed)),
            ("full", linear::modes(&full, speed)),
        ];
        Linearized { linear, full, longitudinal, lateral, systems }
    }

    /// The matrices in print order.
    pub fn named_matrices(&self) -> Vec<Named<'_>> {
        let (linear, lon, lat) = (&self.linear, &self.longitudinal, &self.lateral);
        let (x, u, v, y) = (STATE_FIELDS.to_vec(), CONTROL_FIELDS.to_vec(), INTERFACE_NAMES.to_vec(), OUTPUT_NAMES.to_vec());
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

    /// Everything as one JSON object (`linearize --json`).
    pub fn to_json(&self, trimmed: &Trimmed) -> Value {
        let matrix_values: Map<String, Value> = self
            .named_matrices()
            .iter()
            .map(|m| (m.name.to_string(), json!({"rows": m.rows, "columns": m.columns, "values": matrix_rows(m.values)})))
            .collect();
        let spaces = [&self.longitudinal, &self.lateral, &self.full];
        let modes: Map<String, Value> = self
            .systems
            .iter()
            .zip(spaces)
            .map(|((name, modes), space)| (name.to_string(), json!(modes.iter().map(|m| mode_json(m, &space.states)).collect::<Vec<_>>())))
            .collect();
        json!({
            "trim": trim_json(&trimmed.definition.name, &trimmed.point),
            "states": STATE_FIELDS, "inputs": CONTROL_FIELDS, "interface": INTERFACE_NAMES, "outputs": OUTPUT_NAMES,
            "matrices": matrix_values,
            "eigenvalues": {
                "longitudinal": eigenvalues_json(&self.longitudinal),
                "lateral": eigenvalues_json(&self.lateral),
                "full": eigenvalues_json(&self.full),
            },
            "modes": modes,
        })
    }
}

fn matrix_rows(values: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..values.nrows()).map(|i| values.row(i).iter().copied().collect()).collect()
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
