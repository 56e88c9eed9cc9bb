//! `skyfleet bench`'s timing and report, shared by the synthetic cruise fleet
//! (`bench.rs`) and a scene's fleet (`bench_scene.rs`).

use std::path::Path;
use std::time::Instant;

use super::CliError;
use crate::integrator::Integrator;
use crate::maths::lanes::InstructionSet;

/// How a bench times and reports (from `BenchArgs`).
#[derive(Clone, Copy, Debug)]
pub struct TimingOptions {
    /// Steps to time, after a warm-up of 5 % of them (at least 2).
    pub steps: u64,
    pub threads: usize,
    /// Skip the plain-loop baseline.
    pub no_baseline: bool,
    /// One JSON object instead of text.
    pub json: bool,
}

/// One timed run.
#[derive(Clone, Copy, Debug)]
pub struct Timing {
    pub aircraft_steps_per_s: f64,
    pub bytes_per_aircraft: f64,
}

/// Timed rounds of the engine and of the plain loop, alternating which runs first in each.
/// The first timed run of a process measured up to a fifth slower than later ones (the
/// climb fleet, 300 steps, 2 threads: 16.3–18.1 M/s for whichever of the two ran first,
/// 20.2–21.5 for the other), so one run each, always in the same order, favoured the second.
pub const ROUNDS: usize = 3;

/// A contender's rounds and what the report gives of them.
pub struct Rounds {
    pub rounds: Vec<Timing>,
    /// The median rate; the bytes per aircraft of the first round: the resident-set growth
    /// of a fleet built in a fresh process (the plain loop's after the engine's fleet was
    /// dropped, as when each ran once). Later rounds build into memory the allocator kept
    /// from earlier fleets, so their growth says nothing.
    pub reported: Timing,
}

impl Rounds {
    fn of(rounds: Vec<Timing>) -> Self {
        let reported = Timing { aircraft_steps_per_s: median(&mut rates(&rounds)), bytes_per_aircraft: rounds[0].bytes_per_aircraft };
        Rounds { rounds, reported }
    }

    fn rates(&self) -> Vec<f64> {
        rates(&self.rounds)
    }
}

fn rates(rounds: &[Timing]) -> Vec<f64> {
    rounds.iter().map(|t| t.aircraft_steps_per_s).collect()
}

/// The middle value (the upper middle of an even count); sorts `values`.
pub fn median(values: &mut [f64]) -> f64 {
    values.sort_by(f64::total_cmp);
    values[values.len() / 2]
}

/// [`ROUNDS`] rounds of `engine()` and (if given) `plain()`, each a fresh fleet built,
/// warmed up and timed by [`time_steps`]; the engine first in even rounds, the plain loop
/// first in odd ones. One fleet is alive at a time.
pub fn alternate<E, P>(mut engine: E, mut plain: Option<P>) -> Result<(Rounds, Option<Rounds>), CliError>
where
    E: FnMut() -> Result<Timing, CliError>,
    P: FnMut() -> Timing,
{
    let (mut engine_rounds, mut plain_rounds) = (Vec::with_capacity(ROUNDS), Vec::with_capacity(ROUNDS));
    for round in 0..ROUNDS {
        let plain_first = round % 2 == 1;
        if plain_first {
            plain_rounds.extend(plain.as_mut().map(|plain| plain()));
        }
        engine_rounds.push(engine()?);
        if !plain_first {
            plain_rounds.extend(plain.as_mut().map(|plain| plain()));
        }
    }
    let plain = (!plain_rounds.is_empty()).then(|| Rounds::of(plain_rounds));
    Ok((Rounds::of(engine_rounds), plain))
}

/// Runs a warm-up, then times `run(args.steps)` over `aircraft` aircraft (`run(n)` flies n
/// steps: the engine's and the plain loop's `run`, each waking its pool once); bytes per
/// aircraft are the resident-set growth since `before` (read before the fleet was built).
pub fn time_steps(args: &TimingOptions, aircraft: usize, before: usize, mut run: impl FnMut(u64)) -> Timing {
    run(warmup_steps(args));
    let start = Instant::now();
    run(args.steps);
    let seconds = start.elapsed().as_secs_f64();
    let bytes = resident_bytes().saturating_sub(before) as f64;
    Timing { aircraft_steps_per_s: (aircraft as f64 * args.steps as f64) / seconds, bytes_per_aircraft: bytes / aircraft.max(1) as f64 }
}

/// One line of the text report.
pub fn print_timing(label: &str, timing: &Timing) {
    println!(
        "{label:<11}: {:>7.2} M aircraft-steps/s  {:>7.1} ns/aircraft-step  {:>6.0} bytes/aircraft",
        timing.aircraft_steps_per_s / 1e6,
        1e9 / timing.aircraft_steps_per_s,
        timing.bytes_per_aircraft
    );
}

fn warmup_steps(args: &TimingOptions) -> u64 {
    (args.steps / 20).max(2)
}

/// What a timed run flew, for its report.
pub struct Flown<'a> {
    /// The scene whose fleet it was (`bench --scene`), if any.
    pub scene: Option<&'a Path>,
    pub aircraft: usize,
    pub integrator: Integrator,
    pub dt_s: f64,
}

/// The engine's timing and the plain loop's (if timed), medians of their rounds, as text or
/// one JSON object (with every round's rate).
pub fn report(args: &TimingOptions, flown: &Flown<'_>, ecs_rounds: &Rounds, plain_rounds: Option<&Rounds>) {
    let (ecs, plain) = (&ecs_rounds.reported, plain_rounds.map(|rounds| &rounds.reported));
    let ratio = plain.map(|p| ecs.aircraft_steps_per_s / p.aircraft_steps_per_s);
    let integrator = format!("{:?}", flown.integrator).to_lowercase();
    let kernel = InstructionSet::detected().name();
    if args.json {
        let value = serde_json::json!({
            "scene": flown.scene.map(|path| path.display().to_string()),
            "aircraft": flown.aircraft,
            "steps": args.steps,
            "threads": args.threads,
            "integrator": integrator,
            "dt_s": flown.dt_s,
            "instruction_set": kernel,
            "aircraft_steps_per_s": ecs.aircraft_steps_per_s,
            "ns_per_aircraft_step": 1e9 / ecs.aircraft_steps_per_s,
            "bytes_per_aircraft": ecs.bytes_per_aircraft,
            "plain_aircraft_steps_per_s": plain.map(|p| p.aircraft_steps_per_s),
            "plain_bytes_per_aircraft": plain.map(|p| p.bytes_per_aircraft),
            "ecs_over_plain": ratio,
            "rounds": ROUNDS,
            "aircraft_steps_per_s_rounds": ecs_rounds.rates(),
            "plain_aircraft_steps_per_s_rounds": plain_rounds.map(Rounds::rates),
        });
        println!("{value}");
        return;
    }
    let scene = flown.scene.map(|path| format!("{}: ", path.display())).unwrap_or_default();
    println!(
        "{scene}{} aircraft × {} steps, {} thread(s), {integrator}, dt {} s, {kernel} kernel (medians of {ROUNDS} rounds{})",
        flown.aircraft,
        args.steps,
        args.threads,
        flown.dt_s,
        if plain.is_some() { ", alternating which runs first" } else { "" }
    );
    print_timing("ECS engine", ecs);
    if let (Some(plain), Some(ratio)) = (plain, ratio) {
        print_timing("plain loop", plain);
        println!("ECS / plain: {ratio:.3}");
    }
}

/// Resident set size of this process, bytes (Linux /proc; 0 where unavailable).
pub fn resident_bytes() -> usize {
    let statm = std::fs::read_to_string("/proc/self/statm").unwrap_or_default();
    let pages: usize = statm.split_whitespace().nth(1).and_then(|v| v.parse().ok()).unwrap_or(0);
    pages * 4096
}
