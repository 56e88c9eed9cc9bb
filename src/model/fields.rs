//! The one set of names for the fields of x and u in every output and input: trace CSV
//! headers, report and trim JSON, linearisation matrices, scene `[[expect]] signal`, study
//! outcome `quantity`, the Python bindings and the MCAP schemas (`record/schema.rs`).
//!
//! They are the field names of [`State`](crate::State) and [`Controls`](crate::Controls):
//! what the value is, then its unit (`altitude_m`, `roll_rate_radps`), so a column read
//! anywhere needs no table of symbols to be understood.
//!
//! The chapter's symbols with units (`V_mps`, `h_m`, `gamma1_rad`, …, [`STATE_SYMBOLS`]),
//! the names outputs used before, stay accepted as aliases where a file names a field
//! ([`state_index`]); outputs always write the names here.

use crate::state::{CONTROL_COUNT, STATE_COUNT};

/// Names of the states in x order (eqs 1.1–1.9): the fields of [`State`](crate::State).
pub const STATE_FIELDS: [&str; STATE_COUNT] = [
    "airspeed_mps",
    "bank_rad",
    "flight_path_rad",
    "heading_rad",
    "roll_rate_radps",
    "pitch_rate_radps",
    "alpha_rad",
    "east_m",
    "north_m",
    "altitude_m",
    "engine_speed",
];

/// Names of the inputs in u order: the fields of [`Controls`](crate::Controls).
pub const CONTROL_FIELDS: [&str; CONTROL_COUNT] = ["fuel_demand", "tail_rad", "aileron_rad", "flap_rad"];

/// The chapter's symbols for x (V, γ1, γ2, γ3, p, q, α, e, n, h, ω) with units: the names
/// outputs used before [`STATE_FIELDS`], accepted in inputs as aliases.
pub const STATE_SYMBOLS: [&str; STATE_COUNT] =
    ["V_mps", "gamma1_rad", "gamma2_rad", "gamma3_rad", "p_radps", "q_radps", "alpha_rad", "e_m", "n_m", "h_m", "omega"];

/// The index in x of a state named by its field name or its old symbol.
pub fn state_index(name: &str) -> Option<usize> {
    let position = |names: &[&str]| names.iter().position(|n| *n == name);
    position(&STATE_FIELDS).or_else(|| position(&STATE_SYMBOLS))
}

/// The field name of a state named by its field name or old symbol (`h_m` → `altitude_m`);
/// any other name unchanged, for validation to report.
pub fn canonical_state(name: &str) -> String {
    state_index(name).map_or_else(|| name.to_string(), |index| STATE_FIELDS[index].to_string())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::State;

    /// Each name is the `State` field at its index: set one field through `from_array` and
    /// read it back by the field the name says.
    #[test]
    fn state_fields_follow_the_struct_order() {
        let fields: [fn(&State) -> f64; STATE_COUNT] = [
            |x| x.airspeed_mps,
            |x| x.bank_rad,
            |x| x.flight_path_rad,
            |x| x.heading_rad,
            |x| x.roll_rate_radps,
            |x| x.pitch_rate_radps,
            |x| x.alpha_rad,
            |x| x.east_m,
            |x| x.north_m,
            |x| x.altitude_m,
            |x| x.engine_speed,
        ];
        for (index, read) in fields.iter().enumerate() {
            let state = State::from_array(std::array::from_fn(|i| if i == index { 1.0 } else { 0.0 }));
            assert_eq!(read(&state), 1.0, "{}", STATE_FIELDS[index]);
        }
    }

    #[test]
    fn old_symbols_are_aliases_of_the_fields() {
        assert_eq!(state_index("h_m"), Some(9));
        assert_eq!(state_index("altitude_m"), Some(9));
        assert_eq!(canonical_state("gamma3_rad"), "heading_rad");
        assert_eq!(canonical_state("omega"), "engine_speed");
        assert_eq!(canonical_state("V_mp"), "V_mp");
        assert_eq!(state_index("V_mp"), None);
    }
}
