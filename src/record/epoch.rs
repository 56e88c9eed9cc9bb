//! UTC instants as nanoseconds since the Unix epoch: the recording's log time is the scene's
//! start epoch plus simulated time (never the wall clock), so recordings are deterministic.
//! Parsing and formatting are [`crate::model::utc`]'s (the `time` crate's calendar).

pub use crate::model::utc::{NS_PER_S, format_utc};

/// Earliest accepted start: 1980-01-01T00:00:00Z (viewers reject time ranges in 1970).
pub const EARLIEST_START_NS: u64 = 315_532_800 * NS_PER_S;

/// Start epoch used when a scene names none: 2025-01-01T00:00:00Z.
pub const DEFAULT_START_NS: u64 = 1_735_689_600 * NS_PER_S;

/// Parses `YYYY-MM-DDTHH:MM:SS[.fraction]Z` (RFC 3339 in UTC; `+00:00` is accepted for `Z`,
/// a space for `T`) into nanoseconds since 1970-01-01T00:00:00Z ([`crate::model::utc::parse_utc_ns`]).
pub fn parse_utc_ns(text: &str) -> Result<u64, String> {
    crate::model::utc::parse_utc_ns(text).ok_or_else(|| format!("'{text}' is not a UTC time like 2025-06-01T12:00:00Z"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_the_constants_and_rejects_bad_times_with_one_message() {
        assert_eq!(parse_utc_ns("2025-01-01T00:00:00Z"), Ok(DEFAULT_START_NS));
        assert_eq!(parse_utc_ns("1980-01-01T00:00:00Z"), Ok(EARLIEST_START_NS));
        assert_eq!(format_utc(EARLIEST_START_NS), "1980-01-01T00:00:00.000Z");
        for text in ["2023-02-29T00:00:00Z", "2025-01-01T00:00:00", "2025-13-01T00:00:00Z", "1969-12-31T23:59:59Z", "garbage"] {
            assert_eq!(parse_utc_ns(text), Err(format!("'{text}' is not a UTC time like 2025-06-01T12:00:00Z")));
        }
    }
}
