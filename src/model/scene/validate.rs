//! Every scene value against its allowed range. Errors carry the key path so the loader can
//! point at the line.

use std::collections::BTreeMap;

use super::error::{KeyPath, nearest};
use super::format::*;
use crate::pilot::{ControlChannel, Shape};
use crate::AircraftDefinition;
use crate::aircraft::Range;
use crate::trim::MAX_TRIM_MACH;

pub type Invalid = (KeyPath, String);

/// Most aircraft one scene may spawn.
pub const MAX_AIRCRAFT: usize = 10_000_000;

fn check(at: &KeyPath, value: f64, range: Range) -> Result<(), Invalid> {
    if range.contains(value) {
        Ok(())
    } else {
        Err((at.clone(), format!("{at} = {value} is outside the allowed range {range}")))
    }
}

/// A recording rate: in (0, 1/dt_s] and a whole number of steps per sample.
fn output_rate(at: &KeyPath, rate_hz: f64, dt_s: f64) -> Result<(), Invalid> {
    check(at, rate_hz, Range::above(0.0, 1.0 / dt_s, "Hz (at most 1/dt_s)"))?;
    if steps_per_sample(rate_hz, dt_s).is_none() {
        let steps = 1.0 / (rate_hz * dt_s);
        return Err(invalid(at, format!("{rate_hz} Hz is not a whole number of dt_s = {dt_s} s steps (1/rate/dt_s = {steps:.4})")));
    }
    Ok(())
}

/// `pose_rate_hz`: 0 (off) or `fleet_rate_hz` divided by a whole number (the poses are
/// drawn from fleet snapshots), after `fleet_rate_hz` itself passed.
fn pose_rate(at: &KeyPath, rate_hz: f64, fleet_rate_hz: f64, dt_s: f64) -> Result<(), Invalid> {
    if rate_hz == 0.0 {
        return Ok(());
    }
    output_rate(at, rate_hz, dt_s)?;
    let fleet_steps = steps_per_sample(fleet_rate_hz, dt_s).unwrap_or(0);
    match pose_steps_per_sample(rate_hz, fleet_steps, dt_s) {
        Some(_) => Ok(()),
        None => Err(invalid(at, format!("{rate_hz} Hz is not fleet_rate_hz = {fleet_rate_hz} Hz divided by a whole number (like {} or {} Hz), nor 0 (off)", fleet_rate_hz / 2.0, fleet_rate_hz / 5.0))),
    }
}

fn invalid(at: &KeyPath, reason: impl std::fmt::Display) -> Invalid {
    (at.clone(), format!("{at}: {reason}"))
}

/// Validates everything but the aircraft references; returns the start epoch in ns.
pub fn scene(file: &SceneFile) -> Result<u64, Invalid> {
    let epoch = simulation(&file.simulation)?;
    let root = KeyPath::root();
    if file.fleet.is_empty() {
        return Err((root.key("fleet"), "the scene has no [[fleet]] groups: nothing to fly".to_string()));
    }
    let mut total = 0usize;
    for (index, group) in file.fleet.iter().enumerate() {
        let at = root.key("fleet").index(index);
        fleet_group(group, &at, &file.simulation)?;
        total = total.saturating_add(group.count);
    }
    if total > MAX_AIRCRAFT {
        return Err((root.key("fleet"), format!("the scene spawns {total} aircraft; at most {MAX_AIRCRAFT} are allowed")));
    }
    output(&file.output, &root.key("output"), total, &file.simulation)?;
    super::expect::validate(&file.expect, total, file.simulation.duration_s)?;
    Ok(epoch)
}

/// Longest simulated time of a scene, s (`simulation.duration_s` and `--duration`).
pub const MAX_DURATION_S: f64 = 1e7;

fn simulation(simulation: &Simulation) -> Result<u64, Invalid> {
    let at = KeyPath::root().key("simulation");
    check(&at.key("dt_s"), simulation.dt_s, Range::above(0.0, 1.0, "s"))?;
    check(&at.key("duration_s"), simulation.duration_s, Range::above(0.0, MAX_DURATION_S, "s"))?;
    let steps = simulation.duration_s / simulation.dt_s;
    if (steps - steps.round()).abs() > 1e-6 * steps.max(1.0) {
        return Err(invalid(
            &at.key("duration_s"),
            format!(
                "{} s is not a whole number of steps of dt_s = {} s ({steps:.4} steps)",
                simulation.duration_s, simulation.dt_s
            ),
        ));
    }
    check(&at.key("threads"), simulation.threads as f64, Range::closed(1.0, 256.0, ""))?;
    parse_epoch_ns(&simulation.start_epoch).map_err(|reason| invalid(&at.key("start_epoch"), reason))
}

fn fleet_group(group: &FleetGroup, at: &KeyPath, simulation: &Simulation) -> Result<(), Invalid> {
    check(&at.key("count"), group.count as f64, Range::closed(1.0, MAX_AIRCRAFT as f64, ""))?;
    spawn(&group.spawn, &at.key("spawn"))?;
    initial(&group.initial, &at.key("initial"))?;
    for (index, signal) in group.inputs.iter().enumerate() {
        input(signal, &at.key("inputs").index(index))?;
    }
    if let Some(autopilot) = &group.autopilot {
        autopilot_section(autopilot, &at.key("autopilot"), simulation)?;
    }
    Ok(())
}

fn spawn(spawn: &Spawn, at: &KeyPath) -> Result<(), Invalid> {
    check(&at.key("spacing_m"), spawn.spacing_m, Range::closed(0.0, 1e5, "m"))?;
    check(&at.key("line_heading_deg"), spawn.line_heading_deg, Range::closed(-360.0, 360.0, "deg"))?;
    check(&at.key("box_east_m"), spawn.box_east_m, Range::closed(0.0, 1e6, "m"))?;
    check(&at.key("box_north_m"), spawn.box_north_m, Range::closed(0.0, 1e6, "m"))?;
    check(&at.key("box_height_m"), spawn.box_height_m, Range::closed(0.0, 5000.0, "m"))
}

fn initial(initial: &Initial, at: &KeyPath) -> Result<(), Invalid> {
    let top = match initial.altitude_reference {
        AltitudeReference::Geometric => 20_063.0,
        AltitudeReference::Pressure => 20_000.0,
    };
    check(&at.key("altitude_m"), initial.altitude_m, Range::closed(0.0, top, "m"))?;
    let speeds = [
        ("mach", initial.mach, Range::above(0.0, 0.95, "")),
        ("tas_mps", initial.tas_mps, Range::above(0.0, 330.0, "m/s")),
        ("eas_mps", initial.eas_mps, Range::above(0.0, 330.0, "m/s")),
        ("cas_mps", initial.cas_mps, Range::above(0.0, 330.0, "m/s")),
    ];
    let given: Vec<_> = speeds.iter().filter(|(_, value, _)| value.is_some()).collect();
    if given.len() != 1 {
        return Err(invalid(at, "give exactly one speed: mach, tas_mps, eas_mps or cas_mps"));
    }
    for (key, value, range) in given {
        check(&at.key(key), value.unwrap_or_default(), *range)?;
    }
    check(&at.key("heading_deg"), initial.heading_deg, Range::closed(-360.0, 360.0, "deg"))?;
    check(&at.key("flight_path_deg"), initial.flight_path_deg, Range::closed(-30.0, 30.0, "deg"))?;
    check(&at.key("bank_deg"), initial.bank_deg, Range::closed(-80.0, 80.0, "deg"))?;
    check(&at.key("east_m"), initial.east_m, Range::closed(-1e7, 1e7, "m"))?;
    check(&at.key("north_m"), initial.north_m, Range::closed(-1e7, 1e7, "m"))?;
    check(&at.key("flap_deg"), initial.flap_deg, Range::closed(0.0, 40.0, "deg"))?;
    untrimmed(initial, at)
}

fn untrimmed(initial: &Initial, at: &KeyPath) -> Result<(), Invalid> {
    let explicit = [("alpha_deg", initial.alpha_deg), ("tail_deg", initial.tail_deg), ("fuel_demand", initial.fuel_demand)];
    if initial.idle_glide && (!initial.trim || initial.flight_path_deg != 0.0) {
        return Err(invalid(&at.key("idle_glide"), "needs trim = true and no flight_path_deg (the glide solves γ2)"));
    }
    if initial.trim {
        if let Some(mach) = initial.mach.filter(|mach| *mach > MAX_TRIM_MACH) {
            let at = at.key("mach");
            return Err((at.clone(), format!("{at} = {mach} is beyond the trim limit {MAX_TRIM_MACH} (the model is valid to about Mach 0.9): lower it or set trim = false")));
        }
        if let Some((key, _)) = explicit.iter().chain([("engine_speed", initial.engine_speed)].iter()).find(|(_, v)| v.is_some()) {
            return Err(invalid(&at.key(key), "is set by the trim; remove it or set trim = false"));
        }
        return Ok(());
    }
    if let Some((key, _)) = explicit.iter().find(|(_, v)| v.is_none()) {
        return Err(invalid(&at.key(key), "is required when trim = false"));
    }
    check(&at.key("alpha_deg"), initial.alpha_deg.unwrap_or_default(), Range::closed(-15.0, 20.0, "deg"))?;
    check(&at.key("tail_deg"), initial.tail_deg.unwrap_or_default(), Range::closed(-40.0, 40.0, "deg"))?;
    check(&at.key("fuel_demand"), initial.fuel_demand.unwrap_or_default(), Range::closed(0.135, 1.0, ""))?;
    if let Some(speed) = initial.engine_speed {
        check(&at.key("engine_speed"), speed, Range::closed(0.325, 1.0, ""))?;
    }
    Ok(())
}

fn input(signal: &InputSignal, at: &KeyPath) -> Result<(), Invalid> {
    let amplitude_range = match signal.control {
        ControlChannel::Fuel => Range::closed(-1.0, 1.0, "(fuel-demand units)"),
        _ => Range::closed(-40.0, 40.0, "deg"),
    };
    check(&at.key("amplitude"), signal.amplitude, amplitude_range)?;
    check(&at.key("start_s"), signal.start_s, Range::closed(0.0, 1e7, "s"))?;
    check(&at.key("duration_s"), signal.duration_s, Range::closed(0.0, 1e7, "s"))?;
    let needs_duration = matches!(signal.shape, Shape::Ramp | Shape::Pulse | Shape::Doublet);
    if needs_duration && signal.duration_s <= 0.0 {
        return Err(invalid(&at.key("duration_s"), format!("a {:?} needs duration_s > 0", signal.shape).to_lowercase()));
    }
    if signal.shape == Shape::Sine {
        check(&at.key("period_s"), signal.period_s, Range::above(0.0, 1e5, "s"))?;
    }
    Ok(())
}

fn autopilot_section(autopilot: &AutopilotSection, at: &KeyPath, simulation: &Simulation) -> Result<(), Invalid> {
    check(&at.key("max_vertical_speed_mps"), autopilot.max_vertical_speed_mps, Range::above(0.0, 50.0, "m/s"))?;
    check(&at.key("bank_limit_deg"), autopilot.bank_limit_deg, Range::above(0.0, 60.0, "deg"))?;
    targets(&autopilot.targets, at)?;
    let mut previous = 0.0;
    for (index, change) in autopilot.schedule.iter().enumerate() {
        let here = at.key("schedule").index(index);
        check(&here.key("at_s"), change.at_s, Range::closed(previous, simulation.duration_s, "s"))?;
        targets(&change.targets, &here)?;
        previous = change.at_s;
    }
    Ok(())
}

fn targets(targets: &TargetsSection, at: &KeyPath) -> Result<(), Invalid> {
    let optional = [
        ("altitude_m", targets.altitude_m, Range::closed(0.0, 20_063.0, "m")),
        ("vertical_speed_mps", targets.vertical_speed_mps, Range::closed(-50.0, 50.0, "m/s")),
        ("cas_mps", targets.cas_mps, Range::above(0.0, 330.0, "m/s")),
        ("tas_mps", targets.tas_mps, Range::above(0.0, 330.0, "m/s")),
        ("mach", targets.mach, Range::above(0.0, 0.95, "")),
        ("heading_deg", targets.heading_deg, Range::closed(-360.0, 360.0, "deg")),
        ("bank_deg", targets.bank_deg, Range::closed(-60.0, 60.0, "deg")),
    ];
    for (key, value, range) in optional {
        if let Some(value) = value {
            check(&at.key(key), value, range)?;
        }
    }
    let exclusive = [
        ("altitude_m", targets.altitude_m.is_some(), "vertical_speed_mps", targets.vertical_speed_mps.is_some()),
        ("heading_deg", targets.heading_deg.is_some(), "bank_deg", targets.bank_deg.is_some()),
    ];
    for (first, has_first, second, has_second) in exclusive {
        if has_first && has_second {
            return Err(invalid(&at.key(second), format!("cannot be held together with {first}")));
        }
    }
    let speeds = [targets.cas_mps, targets.tas_mps, targets.mach].iter().filter(|s| s.is_some()).count();
    if speeds > 1 {
        return Err(invalid(at, "give at most one airspeed target: cas_mps, tas_mps or mach"));
    }
    Ok(())
}

fn output(output: &Output, at: &KeyPath, total: usize, simulation: &Simulation) -> Result<(), Invalid> {
    let defaults = Output::default();
    for (key, rate_hz, default_hz) in [("fleet_rate_hz", output.fleet_rate_hz, defaults.fleet_rate_hz), ("watch_rate_hz", output.watch_rate_hz, defaults.watch_rate_hz)] {
        output_rate(&at.key(key), rate_hz, simulation.dt_s).map_err(|(at, message)| match rate_hz == default_hz {
            // A default rate is not written in the file: point at the dt_s that rules it out.
            true => (KeyPath::root().key("simulation").key("dt_s"), format!("{message}; {rate_hz} Hz is the default of {at}: set {at}, or a shorter dt_s")),
            false => (at, message),
        })?;
    }
    if let Some(rate_hz) = output.pose_rate_hz {
        pose_rate(&at.key("pose_rate_hz"), rate_hz, output.fleet_rate_hz, simulation.dt_s)?;
    }
    check(&at.key("origin_latitude_deg"), output.origin_latitude_deg, Range::closed(-85.0, 85.0, "deg"))?;
    check(&at.key("origin_longitude_deg"), output.origin_longitude_deg, Range::closed(-180.0, 180.0, "deg"))?;
    if let Some(watch) = &output.watch {
        for (index, &id) in watch.iter().enumerate() {
            if id as usize >= total {
                return Err(invalid(&at.key("watch").index(index), format!("aircraft {id} does not exist (ids 0..{total})")));
            }
            if watch[..index].contains(&id) {
                return Err(invalid(&at.key("watch").index(index), format!("aircraft {id} is already in the watch list")));
            }
        }
    }
    Ok(())
}

/// Tolerance on "a whole number of steps" for sample rates, relative.
const WHOLE_STEPS_TOLERANCE: f64 = 1e-6;

/// Steps between two samples at `rate_hz` (> 0) with steps of `dt_s`, when 1/rate/dt is a
/// whole number ≥ 1; `None` otherwise. The recorder and scene validation share this rule.
pub fn steps_per_sample(rate_hz: f64, dt_s: f64) -> Option<u64> {
    let steps = 1.0 / (rate_hz * dt_s);
    let whole = steps.round();
    let is_whole = rate_hz.is_finite() && rate_hz > 0.0 && whole >= 1.0 && (steps - whole).abs() <= WHOLE_STEPS_TOLERANCE * whole;
    is_whole.then_some(whole as u64)
}

/// Every group's `aircraft` names a loaded type (or the scene has exactly one).
pub fn fleet_references(file: &SceneFile, types: &BTreeMap<String, AircraftDefinition>) -> Result<(), Invalid> {
    for (index, group) in file.fleet.iter().enumerate() {
        let at = KeyPath::root().key("fleet").index(index).key("aircraft");
        match &group.aircraft {
            Some(name) if types.contains_key(name) => {}
            Some(name) => {
                let hint = nearest(name, types.keys().map(String::as_str)).map(|n| format!("; did you mean `{n}`?")).unwrap_or_default();
                return Err(invalid(&at, format!("no aircraft type `{name}` in [aircraft]{hint}")));
            }
            None if types.len() == 1 => {}
            None => return Err(invalid(&at, format!("required: the scene defines {} aircraft types", types.len()))),
        }
    }
    Ok(())
}

/// Steps between two `/fleet/poses` samples at `rate_hz` (0: off, `Some(0)`) drawn from
/// fleet snapshots every `fleet_steps` steps: `Some` when 1/rate is a whole number of fleet
/// intervals (none when the fleet is off). The recorder and scene validation share this rule.
pub fn pose_steps_per_sample(rate_hz: f64, fleet_steps: u64, dt_s: f64) -> Option<u64> {
    if rate_hz == 0.0 {
        return Some(0);
    }
    steps_per_sample(rate_hz, dt_s).filter(|steps| fleet_steps != 0 && steps.is_multiple_of(fleet_steps))
}

/// Accepted start epochs: 2000-01-01T00:00:00Z up to 2201-01-01T00:00:00Z (excluded).
const EPOCH_RANGE_NS: std::ops::Range<u64> = 946_684_800 * crate::utc::NS_PER_S..7_289_654_400 * crate::utc::NS_PER_S;

/// RFC 3339 UTC (`YYYY-MM-DDTHH:MM:SS[.frac]Z`, [`crate::utc::parse_utc_ns`]) to nanoseconds
/// since the Unix epoch; years 2000–2200.
pub fn parse_epoch_ns(text: &str) -> Result<u64, String> {
    crate::utc::parse_utc_ns(text)
        .filter(|ns| EPOCH_RANGE_NS.contains(ns))
        .ok_or_else(|| format!("'{text}' is not a UTC time like 2026-06-01T12:00:00Z (year 2000–2200)"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn start_epochs_are_real_dates_from_2000_to_2200() {
        assert_eq!(parse_epoch_ns("2026-06-01T12:00:00Z"), Ok(1_780_315_200 * crate::utc::NS_PER_S));
        assert_eq!(parse_epoch_ns("2000-01-01T00:00:00Z"), Ok(946_684_800 * crate::utc::NS_PER_S));
        assert!(parse_epoch_ns("2200-12-31T23:59:59.999999999Z").is_ok());
        // 2025-02-31 was read as 2025-03-03 before the `time` crate checked the day of the month.
        for text in ["2025-02-31T00:00:00Z", "2025-04-31T00:00:00Z", "1999-12-31T23:59:59Z", "2201-01-01T00:00:00Z", "yesterday"] {
            assert_eq!(parse_epoch_ns(text), Err(format!("'{text}' is not a UTC time like 2026-06-01T12:00:00Z (year 2000–2200)")));
        }
    }
}
