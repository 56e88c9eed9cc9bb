//! UTC instants as nanoseconds since 1970-01-01T00:00:00Z, read from and written as RFC 3339
//! text. Civil-date conversions (proleptic Gregorian calendar, UTC, no leap-second table) are
//! the `time` crate's; this module only reads and writes the text forms scenes and the CLI use.
//! A scene's `start_epoch` and `skyfleet record-demo --start` share this parser.

/// Nanoseconds per second.
pub const NS_PER_S: u64 = 1_000_000_000;

/// Parses `YYYY-MM-DDTHH:MM:SS[.fraction]Z` (RFC 3339 in UTC; `+00:00` is accepted for `Z`,
/// a space for `T`, up to 9 fraction digits, `:60` as a leap second that is the next minute's
/// `:00`) into nanoseconds since 1970-01-01T00:00:00Z; `None` if it is not such a time, names
/// a date that does not exist (2025-02-30), is before 1970 or after 2554 (u64 nanoseconds).
pub fn parse_utc_ns(text: &str) -> Option<u64> {
    let trimmed = text.trim();
    let body = trimmed.strip_suffix('Z').or_else(|| trimmed.strip_suffix("+00:00"))?;
    let (date, time) = body.split_once(['T', ' '])?;
    let [year, month, day] = fields::<3>(date, '-')?;
    let (clock, fraction) = time.split_once('.').unwrap_or((time, ""));
    let [hour, minute, second] = fields::<3>(clock, ':')?;
    let nanos = fraction_ns(fraction)?;
    let (second, leap_second) = if second == 60 { (59, 1) } else { (second, 0) };
    let instant = utc_instant([year, month, day, hour, minute, second]).filter(|_| year >= 1970)?;
    let seconds = u64::try_from(instant.unix_timestamp()).ok()? + leap_second;
    seconds.checked_mul(NS_PER_S)?.checked_add(nanos)
}

/// The UTC instant of a civil date and time of day; `None` if any field is out of its range
/// (month 1–12, the month's days, hour 0–23, minute and second 0–59, year 0–9999).
fn utc_instant([year, month, day, hour, minute, second]: [u32; 6]) -> Option<time::OffsetDateTime> {
    let narrow = |value: u32| u8::try_from(value).ok();
    let month = time::Month::try_from(narrow(month)?).ok()?;
    let date = time::Date::from_calendar_date(i32::try_from(year).ok()?, month, narrow(day)?).ok()?;
    let clock = time::Time::from_hms(narrow(hour)?, narrow(minute)?, narrow(second)?).ok()?;
    Some(time::PrimitiveDateTime::new(date, clock).assume_utc())
}

/// Formats nanoseconds since the epoch as `YYYY-MM-DDTHH:MM:SS.mmmZ`.
pub fn format_utc(ns: u64) -> String {
    let millis = (ns % NS_PER_S) / 1_000_000;
    // Every u64 of nanoseconds (up to 2554) is within the `time` crate's years 0–9999.
    match time::OffsetDateTime::from_unix_timestamp((ns / NS_PER_S) as i64) {
        Ok(t) => format!(
            "{:04}-{:02}-{:02}T{:02}:{:02}:{:02}.{millis:03}Z",
            t.year(),
            u8::from(t.month()),
            t.day(),
            t.hour(),
            t.minute(),
            t.second()
        ),
        Err(_) => format!("{ns} ns after 1970-01-01T00:00:00Z"),
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_formats_round_trip() {
        assert_eq!(parse_utc_ns("2025-01-01T00:00:00Z"), Some(1_735_689_600 * NS_PER_S));
        assert_eq!(parse_utc_ns("1980-01-01T00:00:00Z"), Some(315_532_800 * NS_PER_S));
        let ns = parse_utc_ns("2024-02-29T23:59:58.25Z").unwrap();
        assert_eq!(ns, 1_709_251_198_250_000_000, "Python's datetime(2024, 2, 29, 23, 59, 58.25, UTC).timestamp()");
        assert_eq!(format_utc(ns), "2024-02-29T23:59:58.250Z");
        assert_eq!(parse_utc_ns("2025-06-01 12:00:00.123456789+00:00"), Some(1_748_779_200_123_456_789));
        assert_eq!(parse_utc_ns("2016-12-31T23:59:60Z"), parse_utc_ns("2017-01-01T00:00:00Z"), "a leap second is the next minute");
        assert_eq!(format_utc(0), "1970-01-01T00:00:00.000Z");
        assert_eq!(format_utc(u64::MAX), "2554-07-21T23:34:33.709Z");
    }

    #[test]
    fn every_day_from_1970_to_2500_round_trips() {
        for day in 0..194_000u64 {
            let ns = day * 86_400 * NS_PER_S + 45_296_789 * 1_000_000;
            assert_eq!(parse_utc_ns(&format_utc(ns)), Some(ns), "day {day}: {}", format_utc(ns));
        }
    }

    #[test]
    fn rejects_bad_times_and_dates_that_do_not_exist() {
        for text in [
            "2023-02-29T00:00:00Z",
            "1900-02-29T00:00:00Z",
            "2025-01-01T00:00:00",
            "2025-13-01T00:00:00Z",
            "2025-04-31T00:00:00Z",
            "2025-01-01T24:00:00Z",
            "2025-01-01T00:60:00Z",
            "2025-01-01T00:00:61Z",
            "1969-12-31T23:59:59Z",
            "2600-01-01T00:00:00Z",
            "2025-01-01T00:00:00.1234567890Z",
            "2025-02-31T00:00:00Z",
            "2025-+1-01T00:00:00Z",
            "2025-1-1T00:00:00+01:00",
            "garbage",
        ] {
            assert_eq!(parse_utc_ns(text), None, "{text}");
        }
    }
}
