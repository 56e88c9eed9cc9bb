//! Refusing a fleet that cannot fit in memory before allocating it (issue #16, item 9): the
//! bytes it needs against what the machine and the process may still use, so a too-large
//! fleet fails with one line (exit 2) instead of an abort with a backtrace.

use super::CliError;

/// Bytes one aircraft takes while flying: `bench` (engine and plain-loop copy) grows its
/// peak resident memory by 0.63 KiB per aircraft from 20 000 to 80 000 aircraft; rounded up
/// to 1 KiB for the observation outputs, the trace and a recorder's frames.
pub const BYTES_PER_AIRCRAFT: u64 = 1024;

/// Refuses `aircraft` aircraft when they would need more than the memory available.
pub fn check_fleet_fits(what: &str, aircraft: u64) -> Result<(), CliError> {
    let needed = aircraft.saturating_mul(BYTES_PER_AIRCRAFT);
    let Some(available) = available_bytes() else { return Ok(()) };
    if needed <= available {
        return Ok(());
    }
    let gib = |bytes: u64| bytes as f64 / (1u64 << 30) as f64;
    Err(CliError::input(format!(
        "{what}: {aircraft} aircraft need about {:.2} GiB ({BYTES_PER_AIRCRAFT} bytes each) but {:.2} GiB is available (MemAvailable and the address-space limit): fly at most {} aircraft here",
        gib(needed),
        gib(available),
        available / BYTES_PER_AIRCRAFT
    )))
}

/// The smaller of the machine's available memory and what the address-space limit
/// (RLIMIT_AS, `prlimit --as`) leaves this process; `None` where neither can be read.
fn available_bytes() -> Option<u64> {
    let meminfo = std::fs::read_to_string("/proc/meminfo").ok();
    let machine = meminfo.as_deref().and_then(|text| field_kib(text, "MemAvailable:")).map(|kib| kib * 1024);
    let limit = std::fs::read_to_string("/proc/self/limits").ok().and_then(|text| address_space_limit(&text));
    let used = std::fs::read_to_string("/proc/self/status").ok().and_then(|text| field_kib(&text, "VmSize:")).map_or(0, |kib| kib * 1024);
    let process = limit.map(|limit| limit.saturating_sub(used));
    [machine, process].into_iter().flatten().min()
}

/// The number of KiB after `key` in a `/proc` status-like text.
fn field_kib(text: &str, key: &str) -> Option<u64> {
    text.lines().find_map(|line| line.strip_prefix(key))?.split_whitespace().next()?.parse().ok()
}

/// The soft "Max address space" of `/proc/self/limits`, bytes (`None` when unlimited).
fn address_space_limit(text: &str) -> Option<u64> {
    let line = text.lines().find(|line| line.starts_with("Max address space"))?;
    line.trim_start_matches("Max address space").split_whitespace().next()?.parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_the_limit_and_the_available_memory() {
        let limits = "Limit                     Soft Limit           Hard Limit           Units\nMax address space         4294967296           unlimited            bytes\n";
        assert_eq!(address_space_limit(limits), Some(4294967296));
        assert_eq!(address_space_limit("Max address space         unlimited            unlimited            bytes\n"), None);
        assert_eq!(field_kib("MemTotal:  100 kB\nMemAvailable:   2048 kB\n", "MemAvailable:"), Some(2048));
    }
}
