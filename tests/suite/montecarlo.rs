//! Monte Carlo studies: determinism across threads and shards (byte-identical files), the
//! statistics against a case with a known answer, the percentiles against an independent
//! computation, the copula's correlation, and positioned errors for bad sections.

use std::path::{Path, PathBuf};

use skyfleet::montecarlo::files::OutcomeTable;
use skyfleet::montecarlo::stats::Statistics;
use skyfleet::montecarlo::{RunOptions, Shard, Study, StudyResults};
use skyfleet::scene::load::from_text;

/// The scene path the texts are read "from" (aircraft files resolve from its folder).
const AT: &str = "scenes/studies/test_study.toml";

/// A short study exercising every kind of dispersion target and distribution.
const STUDY: &str = r#"
[simulation]
dt_s = 0.01
duration_s = 2.0

[aircraft.transport]
file = "../aircraft/transport.toml"

[[fleet]]
aircraft = "transport"
count = 1
initial = { altitude_m = 5000.0, mach = 0.6, heading_deg = 0.0 }

[[fleet.inputs]]
control = "tail"
shape = "doublet"
start_s = 0.5
amplitude = 0.5
duration_s = 1.0

[fleet.autopilot]
heading_deg = 0.0

[[fleet.autopilot.schedule]]
at_s = 1.0
heading_deg = 5.0

[monte_carlo]
samples = 300
seed = 7
fan_samples = 10

[[monte_carlo.dispersion]]
path = "aircraft.transport.mass_kg"
distribution = "normal"
std = 2000.0

[[monte_carlo.dispersion]]
path = "aircraft.transport.engine.time_constant_s"
distribution = "log_normal"
std = 0.1

[[monte_carlo.dispersion]]
path = "fleet[0].initial.altitude_m"
distribution = "truncated_normal"
std = 100.0
min = 4850.0
max = 5150.0

[[monte_carlo.dispersion]]
path = "fleet[0].inputs[0].start_s"
distribution = "uniform"
min = 0.2
max = 0.8

[[monte_carlo.dispersion]]
path = "fleet[0].autopilot.schedule[0].at_s"
distribution = "choice"
values = [0.8, 1.0, 1.2]
weights = [1.0, 2.0, 1.0]

[[monte_carlo.correlation]]
paths = ["aircraft.transport.mass_kg", "fleet[0].initial.altitude_m"]
coefficient = 0.5

[[monte_carlo.outcome]]
name = "max_pitch_rate"
kind = "max"
quantity = "pitch_rate_radps"

[[monte_carlo.outcome]]
name = "time_to_2_deg"
kind = "time_to_heading"
value = 2.0
tolerance = 0.5
"#;

fn study(text: &str) -> Study {
    let scene = from_text(text, Path::new(AT)).expect("the test scene loads");
    Study::from_scene(scene).expect("the study section is valid")
}

fn study_error(text: &str) -> String {
    let scene = from_text(text, Path::new(AT)).expect("the test scene loads");
    Study::from_scene(scene).expect_err("the study section is rejected").to_string()
}

/// Small parallel threshold and chunks, so 300 samples take the parallel paths.
fn options(threads: usize, shard: Shard) -> RunOptions {
    RunOptions { shard, parallel: Some((32, 16)), ..RunOptions::new(threads) }
}

fn fly(study: &Study, threads: usize, shard: Shard) -> StudyResults {
    study.run(&options(threads, shard), &mut |_, _| {}).expect("the study flies")
}

fn folder(name: &str) -> PathBuf {
    let path = crate::common::test_temp(&format!("mc-test-{name}"));
    let _ = std::fs::remove_dir_all(&path);
    path
}

fn files(folder: &Path) -> (Vec<u8>, Vec<u8>) {
    (std::fs::read(folder.join("outcomes.csv")).unwrap(), std::fs::read(folder.join("summary.json")).unwrap())
}

#[test]
fn one_and_two_threads_write_identical_files() {
    let study = study(STUDY);
    let (one, two) = (folder("threads1"), folder("threads2"));
    fly(&study, 1, Shard::WHOLE).table().write(&one, Shard::WHOLE).unwrap();
    let results = fly(&study, 2, Shard::WHOLE);
    results.table().write(&two, Shard::WHOLE).unwrap();
    assert_eq!(files(&one), files(&two), "outcomes.csv and summary.json differ between 1 and 2 threads");
    assert_eq!(results.rows.len(), 300);
    assert!(results.rows.iter().all(|r| r.status == "flying"), "every sample flies");
    let csv = String::from_utf8(files(&one).0).unwrap();
    assert!(csv.starts_with("sample,status,aircraft.transport.mass_kg,aircraft.transport.engine.time_constant_s,fleet[0].initial.altitude_m,"));
    // Dispersions reach the flight: masses differ, the altitude stays in its truncation.
    let altitudes: Vec<f64> = results.rows.iter().map(|r| r.inputs[2]).collect();
    assert!(altitudes.iter().all(|h| (4850.0..=5150.0).contains(h)));
    let choices: Vec<f64> = results.rows.iter().map(|r| r.inputs[4]).collect();
    assert!(choices.iter().all(|c| [0.8, 1.0, 1.2].contains(c)));
    let heading = results.outcome_names.iter().position(|n| n == "final_heading_deg").unwrap();
    let headings = Statistics::of(&results.rows.iter().map(|r| r.outcomes[heading]).collect::<Vec<_>>());
    assert!(headings.std.unwrap() > 0.0 && headings.max.unwrap() > 0.05, "the scheduled heading change turned the samples: {headings:?}");
    for dir in [one, two] {
        let _ = std::fs::remove_dir_all(dir);
    }
}

#[test]
fn an_old_state_symbol_names_the_same_outcome_quantity() {
    // `q_radps`, the name outputs used before `pitch_rate_radps`, still selects q.
    let small = STUDY.replace("samples = 300", "samples = 8").replace("fan_samples = 10", "fan_samples = 2");
    let alias = small.replace("quantity = \"pitch_rate_radps\"", "quantity = \"q_radps\"");
    assert_ne!(alias, small);
    let (new, old) = (fly(&study(&small), 1, Shard::WHOLE), fly(&study(&alias), 1, Shard::WHOLE));
    assert_eq!(new.outcome_names, old.outcome_names);
    let column = new.outcome_names.iter().position(|n| n == "max_pitch_rate").unwrap();
    let values = |results: &StudyResults| results.rows.iter().map(|row| row.outcomes[column]).collect::<Vec<_>>();
    assert_eq!(values(&new).len(), 8);
    assert!(values(&new).iter().all(|q| q.is_finite()), "{:?}", values(&new));
    assert_eq!(values(&new), values(&old));
}

#[test]
fn two_shards_merged_equal_one_run() {
    let study = study(STUDY);
    let (whole, first, second, merged) = (folder("whole"), folder("shard0"), folder("shard1"), folder("merged"));
    fly(&study, 1, Shard::WHOLE).table().write(&whole, Shard::WHOLE).unwrap();
    for (dir, index) in [(&first, 0), (&second, 1)] {
        let shard = Shard { index, count: 2 };
        let results = fly(&study, 2, shard);
        assert_eq!(results.rows.len(), 150);
        results.table().write(dir, shard).unwrap();
    }
    // Merge in the "wrong" order: rows are sorted by sample index.
    let parts = vec![OutcomeTable::read(&second).unwrap(), OutcomeTable::read(&first).unwrap()];
    OutcomeTable::merge(parts).unwrap().write(&merged, Shard::WHOLE).unwrap();
    assert_eq!(files(&whole), files(&merged), "2 shards merged differ from 1 run");
    // An incomplete set is refused.
    let error = OutcomeTable::merge(vec![OutcomeTable::read(&first).unwrap()]).unwrap_err().to_string();
    assert!(error.contains("missing"), "{error}");
    for dir in [whole, first, second, merged] {
        let _ = std::fs::remove_dir_all(dir);
    }
}

#[test]
fn draws_depend_only_on_seed_and_index() {
    let study = study(STUDY);
    let direct = study.sampler.draw(123);
    let _ = study.sampler.draw(5);
    assert_eq!(study.sampler.draw(123), direct);
    let mut other = study.clone();
    other.override_run(None, Some(8)).unwrap();
    assert_ne!(other.sampler.draw(123), direct, "another seed gives another draw");
}

#[test]
fn correlated_normals_have_the_declared_correlation() {
    let study = study(STUDY);
    let n = 4000;
    let pairs: Vec<(f64, f64)> = (0..n).map(|i| study.sampler.normals(i)).map(|z| (z[0], z[2])).collect();
    let mean = |f: &dyn Fn(&(f64, f64)) -> f64| pairs.iter().map(f).sum::<f64>() / n as f64;
    let (ma, mb) = (mean(&|p| p.0), mean(&|p| p.1));
    let cov = mean(&|p| (p.0 - ma) * (p.1 - mb));
    let (sa, sb) = (mean(&|p| (p.0 - ma).powi(2)).sqrt(), mean(&|p| (p.1 - mb).powi(2)).sqrt());
    let rho = cov / (sa * sb);
    // Standard error of ρ̂ ≈ (1 − ρ²)/√n = 0.012.
    assert!((rho - 0.5).abs() < 0.05, "sample correlation {rho}");
}

/// Level trimmed flight due North with only the start North position dispersed: the final
/// North position is the start plus the same distance for every sample, so its statistics
/// are the input's shifted by that distance, and the input's are those of N(0, 1000²).
const LINEAR: &str = r#"
[simulation]
dt_s = 0.01
duration_s = 1.0

[aircraft.transport]
file = "../aircraft/transport.toml"

[[fleet]]
aircraft = "transport"
count = 1
initial = { altitude_m = 5000.0, mach = 0.6, heading_deg = 0.0 }

[monte_carlo]
samples = 2000
seed = 11
outcomes = ["final_north_m", "distance_flown_m", "final_altitude_m", "max_load_factor"]

[[monte_carlo.dispersion]]
path = "fleet[0].initial.north_m"
distribution = "normal"
std = 1000.0
"#;

#[test]
fn statistics_of_a_linear_outcome_have_the_known_answer() {
    let study = study(LINEAR);
    let results = fly(&study, 2, Shard::WHOLE);
    let summary = results.table().summary(Shard::WHOLE);
    let (input, north, distance, load) =
        (&summary.inputs[0].statistics, &summary.outcomes[0].statistics, &summary.outcomes[1].statistics, &summary.outcomes[3].statistics);
    let n = 2000.0_f64;
    // The input is N(0, 1000²): its mean within 4 standard errors, its std within 4 of its own.
    assert!(input.mean.unwrap().abs() < 4.0 * 1000.0 / n.sqrt(), "{input:?}");
    assert!((input.std.unwrap() - 1000.0).abs() < 4.0 * 1000.0 / (2.0 * n).sqrt(), "{input:?}");
    // Distance flown: V·T of the trimmed flight (M 0.6 at 5 km: a = 320.545 m/s).
    let flown = distance.mean.unwrap();
    assert!((flown - 0.6 * 320.545).abs() < 0.5, "distance {flown}");
    assert!(distance.std.unwrap() < 1e-6);
    // Every statistic of the outcome is the input's shifted by the distance (std unchanged).
    let pairs = [
        (input.mean, north.mean),
        (input.min, north.min),
        (input.p1, north.p1),
        (input.p5, north.p5),
        (input.p50, north.p50),
        (input.p95, north.p95),
        (input.p99, north.p99),
        (input.max, north.max),
    ];
    for (a, b) in pairs {
        assert!((b.unwrap() - a.unwrap() - flown).abs() < 1e-6, "{a:?} + {flown} vs {b:?}");
    }
    assert!((north.std.unwrap() - input.std.unwrap()).abs() < 1e-6);
    assert_eq!(north.count, 2000);
    // Trimmed level flight: n = L/W = 1 (cos γ = 1, thrust along the path up to α).
    assert!((load.max.unwrap() - 1.0).abs() < 0.01, "{load:?}");
}

/// Type-7 percentile, computed independently: walk the empirical CDF's points
/// (k/(n − 1), x_k) and interpolate between the two around p.
fn naive_percentile(values: &[f64], p: f64) -> f64 {
    let mut sorted = values.to_vec();
    sorted.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let n = sorted.len();
    if n == 1 {
        return sorted[0];
    }
    for k in 0..n - 1 {
        let (p0, p1) = (k as f64 / (n - 1) as f64, (k + 1) as f64 / (n - 1) as f64);
        if p >= p0 && p <= p1 {
            let w = (p - p0) / (p1 - p0);
            return sorted[k] * (1.0 - w) + sorted[k + 1] * w;
        }
    }
    sorted[n - 1]
}

#[test]
fn percentiles_match_an_independent_computation() {
    // Known values (numpy.percentile, default "linear"): 1..10 → p1 1.09, p5 1.45, p50 5.5, p95 9.55, p99 9.91.
    let s = Statistics::of(&(1..=10).map(f64::from).collect::<Vec<_>>());
    for (got, want) in [(s.p1, 1.09), (s.p5, 1.45), (s.p50, 5.5), (s.p95, 9.55), (s.p99, 9.91)] {
        assert!((got.unwrap() - want).abs() < 1e-12, "{got:?} vs {want}");
    }
    // Pseudo-random data of many sizes, with NaNs left out.
    let mut x = 0x2545F4914F6CDD1Du64;
    let mut next = || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 11) as f64 / (1u64 << 53) as f64 * 200.0 - 50.0
    };
    for n in [1usize, 2, 3, 7, 10, 101, 1000, 4321] {
        let values: Vec<f64> = (0..n).map(|_| next()).collect();
        let mut with_nan = values.clone();
        with_nan.insert(n / 2, f64::NAN);
        let s = Statistics::of(&with_nan);
        assert_eq!(s.count, n);
        for (got, p) in [(s.p1, 0.01), (s.p5, 0.05), (s.p50, 0.5), (s.p95, 0.95), (s.p99, 0.99)] {
            let want = naive_percentile(&values, p);
            assert!((got.unwrap() - want).abs() <= 1e-12 * want.abs().max(1.0), "n {n}, p {p}: {got:?} vs {want}");
        }
        let mean = values.iter().sum::<f64>() / n as f64;
        assert!((s.mean.unwrap() - mean).abs() < 1e-12 * mean.abs().max(1.0));
        assert_eq!(s.min.unwrap(), values.iter().copied().fold(f64::INFINITY, f64::min));
        assert_eq!(s.max.unwrap(), values.iter().copied().fold(f64::NEG_INFINITY, f64::max));
    }
}

fn with_section(section: &str) -> String {
    let nominal = LINEAR.split("[monte_carlo]").next().unwrap();
    format!("{nominal}[monte_carlo]\nsamples = 10\n{section}")
}

#[test]
fn bad_sections_are_rejected_with_positions_and_allowed_values() {
    let text = with_section("[[monte_carlo.dispersion]]\npath = \"aircraft.transport.mass\"\ndistribution = \"normal\"\nstd = 1.0\n");
    let line = text.lines().position(|l| l.starts_with("path =")).unwrap() + 1;
    let error = study_error(&text);
    assert!(error.contains(&format!("test_study.toml:{line}:8:")) && error.contains("no field `mass`") && error.contains("mass_kg"), "{error}");
    let error = study_error(&with_section("[[monte_carlo.dispersion]]\npath = \"fleet[0].initial.altitude\"\ndistribution = \"normal\"\nstd = 1.0\n"));
    assert!(error.contains("altitude_m") && error.contains("allowed"), "{error}");
    let error = study_error(&with_section("[[monte_carlo.dispersion]]\npath = \"fleet[0].initial.mach\"\ndistribution = \"gaussian\"\nstd = 1.0\n"));
    assert!(error.contains(&format!(":{}:", line + 1)) && error.contains("truncated_normal"), "{error}");
    let error = study_error(&with_section("[[monte_carlo.dispersion]]\npath = \"fleet[0].initial.mach\"\ndistribution = \"uniform\"\nmin = 0.5\n"));
    assert!(error.contains("max"), "{error}");
    let error = study_error(&with_section("[[monte_carlo.dispersion]]\npath = \"fleet[0].initial.cas_mps\"\ndistribution = \"normal\"\nstd = 1.0\n"));
    assert!(error.contains("not set in the scene"), "{error}");
    let error = study_error(&with_section("outcomes = [\"max_altitude\"]\n"));
    assert!(error.contains("max_altitude_m"), "{error}");
    let error = study_error(&with_section("sample = 3\n"));
    assert!(error.contains("samples"), "{error}");
}

#[test]
fn invalid_samples_are_reported_not_flown() {
    // Mach drawn up to 1.2: the scene allows at most 0.95, so some samples are invalid.
    let text = with_section("[[monte_carlo.dispersion]]\npath = \"fleet[0].initial.mach\"\ndistribution = \"uniform\"\nmin = 0.5\nmax = 1.2\n");
    let results = fly(&study(&text), 1, Shard::WHOLE);
    let invalid = results.rows.iter().filter(|r| r.status == "invalid").count();
    assert!(invalid > 0 && invalid < 10, "{invalid} invalid of 10");
    assert!(results.rows.iter().filter(|r| r.status == "invalid").all(|r| r.outcomes.iter().all(|v| v.is_nan())));
    assert!(results.rejections[0].1.contains("mach"), "{:?}", results.rejections);
}

/// The test study with a sampling plan and two requirements.
fn planned(plan: &str) -> String {
    let requirements = "[[monte_carlo.requirement]]\nname = \"holds its altitude\"\noutcome = \"final_altitude_m\"\nmin = 4800.0\nmax = 5200.0\nprobability = 0.9\nconfidence = 0.9\n\n\
                        [[monte_carlo.requirement]]\nname = \"gentle pitch\"\noutcome = \"max_pitch_rate\"\nmax = 0.5\nprobability = 0.99\nconfidence = 0.95\n";
    format!("{}\n{requirements}", STUDY.replace("[monte_carlo]\n", &format!("[monte_carlo]\nsampling = \"{plan}\"\n")))
}

#[test]
fn shards_merged_equal_one_run_with_every_sampling_plan() {
    for plan in ["random", "sobol", "latin_hypercube"] {
        let study = study(&planned(plan));
        let (whole, first, second, merged) = (folder(&format!("{plan}-whole")), folder(&format!("{plan}-0")), folder(&format!("{plan}-1")), folder(&format!("{plan}-merged")));
        let summary = fly(&study, 1, Shard::WHOLE).table().write(&whole, Shard::WHOLE).unwrap();
        assert_eq!(summary.requirements.len(), 2);
        for (dir, index) in [(&first, 0), (&second, 1)] {
            let shard = Shard { index, count: 2 };
            fly(&study, 2, shard).table().write(dir, shard).unwrap();
        }
        let parts = vec![OutcomeTable::read(&second).unwrap(), OutcomeTable::read(&first).unwrap()];
        OutcomeTable::merge(parts).unwrap().write(&merged, Shard::WHOLE).unwrap();
        assert_eq!(files(&whole), files(&merged), "{plan}: 2 shards merged differ from 1 run");
        let text = String::from_utf8(files(&merged).1).unwrap();
        assert_eq!(text.contains(&format!("\"sampling\": \"{plan}\"")), plan != "random", "{plan}: {text}");
        for dir in [whole, first, second, merged] {
            let _ = std::fs::remove_dir_all(dir);
        }
    }
    // Shards of different plans are not one study.
    let (a, b) = (folder("mixed-0"), folder("mixed-1"));
    fly(&study(&planned("sobol")), 1, Shard { index: 0, count: 2 }).table().write(&a, Shard { index: 0, count: 2 }).unwrap();
    fly(&study(&planned("random")), 1, Shard { index: 1, count: 2 }).table().write(&b, Shard { index: 1, count: 2 }).unwrap();
    let error = OutcomeTable::merge(vec![OutcomeTable::read(&a).unwrap(), OutcomeTable::read(&b).unwrap()]).unwrap_err().to_string();
    assert!(error.contains("sampling plan"), "{error}");
}

#[test]
fn sobol_and_latin_hypercube_points_feed_the_same_marginals_one_per_stratum() {
    // The uniform dispersion fleet[0].inputs[0].start_s on [0.2, 0.8]: its values are
    // u·0.6 + 0.2 for the plan's u, so 2^8 Sobol points (and any Latin hypercube) put one
    // value in each of the N equal strata of [0.2, 0.8].
    for (plan, samples) in [("sobol", 256u64), ("latin_hypercube", 300)] {
        let mut study = study(&planned(plan));
        study.override_run(Some(samples), None).unwrap();
        let values: Vec<f64> = (0..samples).map(|i| study.sampler.draw(i)[3]).collect();
        let mut strata: Vec<u64> = values.iter().map(|v| ((v - 0.2) / 0.6 * samples as f64).floor() as u64).collect();
        strata.sort_unstable();
        assert_eq!(strata, (0..samples).collect::<Vec<_>>(), "{plan}");
        // The other marginals hold too: the truncated normal within its bounds, the choice
        // among its values.
        assert!((0..samples).map(|i| study.sampler.draw(i)).all(|v| (4850.0..=5150.0).contains(&v[2]) && [0.8, 1.0, 1.2].contains(&v[4])));
    }
}

#[test]
fn sobol_points_depend_only_on_seed_and_index_latin_hypercubes_on_the_size_too() {
    let mut sobol = study(&planned("sobol"));
    let direct = sobol.sampler.draw(123);
    sobol.override_run(Some(1000), None).unwrap();
    assert_eq!(sobol.sampler.draw(123), direct, "a Sobol point does not depend on the study's size");
    sobol.override_run(None, Some(8)).unwrap();
    assert_ne!(sobol.sampler.draw(123), direct, "another seed scrambles another sequence");
    let mut latin = study(&planned("latin_hypercube"));
    let direct = latin.sampler.draw(123);
    assert_eq!(latin.sampler.draw(123), direct);
    latin.override_run(Some(1000), None).unwrap();
    assert_ne!(latin.sampler.draw(123), direct, "a Latin hypercube of another size is another design");
    // The random plan's draws are today's: the ChaCha8 normals of (seed, i).
    assert_eq!(study(&planned("random")).sampler.draw(123), study(STUDY).sampler.draw(123));
}

#[test]
fn bad_requirements_are_rejected_with_positions_and_allowed_values() {
    let requirement = |body: &str| with_section(&format!("[[monte_carlo.requirement]]\nname = \"r\"\noutcome = \"final_north_m\"\n{body}"));
    let text = requirement("max = 1.0\nprobability = 1.0\nconfidence = 0.9\n");
    let line = text.lines().position(|l| l.starts_with("probability")).unwrap() + 1;
    assert!(study_error(&text).ends_with(&format!("test_study.toml:{line}:15: monte_carlo.requirement[0].probability = 1 is outside the allowed range (0, 1)")), "{}", study_error(&text));
    let cases = [
        (
            requirement("max = 1.0\nprobability = 0.9\nconfidence = 0.9\n").replace("\"final_north_m\"", "\"final_north\""),
            "monte_carlo.requirement[0].outcome: `final_north` is not an outcome of this study; did you mean `final_north_m`?",
        ),
        (requirement("probability = 0.9\nconfidence = 0.9\n"), "give `min`, `max` or both"),
        (requirement("min = 2.0\nmax = 1.0\nprobability = 0.9\nconfidence = 0.9\n"), "monte_carlo.requirement[0].max = 1 must be greater than min = 2"),
        (requirement("max = 1.0\nprobability = 0.9\n"), "missing field `confidence`"),
        (with_section("sampling = \"halton\"\n"), "monte_carlo.sampling: unknown variant `halton`, expected one of `random`, `sobol`, `latin_hypercube`"),
        (with_section("main_outcomes = [\"final_north\"]\n"), "monte_carlo.main_outcomes[0]: `final_north` is not an outcome of this study; did you mean `final_north_m`?"),
    ];
    for (text, expected) in cases {
        let error = study_error(&text);
        assert!(error.contains(expected), "{error}");
    }
}

#[test]
fn the_study_id_names_a_sampling_plan_and_keeps_todays_ids_for_random() {
    use skyfleet::montecarlo::sampling::SamplingPlan;
    use skyfleet::montecarlo::shard_dir::study_id;
    // Shards flown with --sampling sobol are not the study's random shards (shard.json).
    let mut study = study(STUDY);
    let today = study_id(&study);
    study.override_sampling(SamplingPlan::Random).unwrap();
    assert_eq!(study_id(&study), today);
    study.override_sampling(SamplingPlan::Sobol).unwrap();
    let sobol = study_id(&study);
    study.override_sampling(SamplingPlan::LatinHypercube).unwrap();
    assert!(sobol != today && study_id(&study) != today && study_id(&study) != sobol);
}
