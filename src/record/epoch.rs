//! UTC instants as nanoseconds since the Unix epoch: the recording's log time is the scene's
//! start epoch plus simulated time (never the wall clock), so recordings are deterministic.
//!
//! Civil-date conversions are H. Hinnant's `days_from_civil` / `civil_from_days`
//! (<https://howardhinnant.github.io/date_algorithms.html>), proleptic Gregorian calendar.

/// Nanoseconds per second.
pub const NS_PER_S: u64 = 1_000_000_000;

/// Earliest accepted start: 1980-01-01T00:00:00Z (viewers reject time ranges in 1970).
pub const EARLIEST_START_NS: u64 = 315_532_800 * NS_PER_S;

/// Start epoch used when a scene names none: 2025-01-01T00:00:00Z.
pub const DEFAULT_START_NS: u64 = 1_735_689_600 * NS_PER_S;

/// Parses `YYYY-MM-DDTHH:MM:SS[.fraction]Z` (RFC 3339 in UTC; `+00:00` is accepted for `Z`,
/// a space for `T`) into nanoseconds since 1970-01-01T00:00:00Z.
pub fn parse_utc_ns(text: &str) -> Result<u64, String> {
    let bad = || format!("'{text}' is not a UTC time like 2025-06-01T12:00:00Z");
    let trimmed = text.trim();
    let body = trimmed.strip_suffix('Z').or_else(|| trimmed.strip_suffix("+00:00")).ok_or_else(bad)?;
    let (date, time) = body.split_once(['T', ' ']).ok_or_else(bad)?;
    let [year, month, day] = fields::<3>(date, '-').ok_or_else(bad)?;
    let (clock, fraction) = time.split_once('.').unwrap_or((time, ""));
    let [hour, minute, second] = fields::<3>(clock, ':').ok_or_else(bad)?;
    let in_range = (1..=12).contains(&month) && (1..=days_in_month(year, month)).contains(&day);
    if !in_range || hour > 23 || minute > 59 || second > 60 || year < 1970 {
        return Err(bad());
    }
    let nanos = fraction_ns(fraction).ok_or_else(bad)?;
    let days = days_from_civil(year, month, day);
    let seconds = days as u64 * 86_400 + hour as u64 * 3600 + minute as u64 * 60 + second as u64;
    seconds.checked_mul(NS_PER_S).and_then(|ns| ns.checked_add(nanos)).ok_or_else(bad)
}

/// Formats nanoseconds since the epoch as `YYYY-MM-DDTHH:MM:SS.mmmZ`.
pub fn format_utc(ns: u64) -> String {
    let seconds = ns / NS_PER_S;
    let millis = (ns % NS_PER_S) / 1_000_000;
    let (year, month, day) = civil_from_days((seconds / 86_400) as i64);
    let of_day = seconds % 86_400;
    format!(
        "{year:04}-{month:02}-{day:02}T{:02}:{:02}:{:02}.{millis:03}Z",
        of_day / 3600,
        (of_day / 60) % 60,
        of_day % 60
    )
}

fn fields<const N: usize>(text: &str, separator: char) -> Option<[u32; N]> {
    let mut out = [0u32; N];
    let mut parts = text.split(separator);
    for slot in &mut out {
        let part = parts.next()?;
        if part.is_empty() || !part.bytes().all(|b| b.is_ascii_digit()) {
            return None;
        }
        *slot = part.parse().ok()?;
    }
    parts.next().is_none().then_some(out)
}

fn fraction_ns(fraction: &str) -> Option<u64> {
    if fraction.len() > 9 || !fraction.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    if fraction.is_empty() {
        return Some(0);
    }
    let value: u64 = fraction.parse().ok()?;
    Some(value * 10u64.pow(9 - fraction.len() as u32))
}

fn is_leap(year: u32) -> bool {
    (year.is_multiple_of(4) && !year.is_multiple_of(100)) || year.is_multiple_of(400)
}

fn days_in_month(year: u32, month: u32) -> u32 {
    match month {
        2 if is_leap(year) => 29,
        2 => 28,
        4 | 6 | 9 | 11 => 30,
        _ => 31,
    }
}

/// Days since 1970-01-01 of a civil date (Hinnant's `days_from_civil`).
fn days_from_civil(year: u32, month: u32, day: u32) -> i64 {
    let y = year as i64 - i64::from(month <= 2);
    let era = y.div_euclid(400);
    let yoe = y - era * 400;
    let m = month as i64;
    let doy = (153 * (if m > 2 { m - 3 } else { m + 9 }) + 2) / 5 + day as i64 - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    era * 146_097 + doe - 719_468
}

/// Civil date of a day count since 1970-01-01 (Hinnant's `civil_from_days`).
fn civil_from_days(days: i64) -> (i64, u32, u32) {
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let month = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    (yoe + era * 400 + i64::from(month <= 2), month, day)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_formats_round_trip() {
        assert_eq!(parse_utc_ns("2025-01-01T00:00:00Z"), Ok(DEFAULT_START_NS));
        assert_eq!(parse_utc_ns("1980-01-01T00:00:00Z"), Ok(EARLIEST_START_NS));
        let ns = parse_utc_ns("2024-02-29T23:59:58.25Z").unwrap();
        assert_eq!(format_utc(ns), "2024-02-29T23:59:58.250Z");
        assert!(parse_utc_ns("2023-02-29T00:00:00Z").is_err());
        assert!(parse_utc_ns("2025-01-01T00:00:00").is_err());
        assert!(parse_utc_ns("2025-13-01T00:00:00Z").is_err());
        assert!(parse_utc_ns("garbage").is_err());
    }
}
