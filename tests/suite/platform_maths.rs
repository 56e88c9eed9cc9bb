//! The results do not depend on the platform's maths library. glibc picks its `asin`, `sin`,
//! `pow` … at load time by CPU (FMA code on a CPU that has FMA), and the two give different
//! bits for about one argument in a thousand (measured: 17 273 of 20 million asin arguments
//! in ±0.35), so anything the model computes through the platform libm would differ between
//! two cluster nodes, a laptop without FMA, or macOS. `GLIBC_TUNABLES` makes glibc take its
//! non-FMA code here, as such a CPU would.

use std::path::Path;
use std::process::Command;

use crate::common;

/// What glibc is told so that it runs the code it runs on a CPU without AVX2 and FMA.
const WITHOUT_FMA: &str = "glibc.cpu.hwcaps=-AVX2,-FMA";

/// Whether this CPU has FMA, so that glibc would pick other code than under [`WITHOUT_FMA`]
/// (on a CPU without it, both runs below take the same code and cannot differ).
fn cpu_has_fma() -> bool {
    std::fs::read_to_string("/proc/cpuinfo").is_ok_and(|info| info.split_whitespace().any(|flag| flag == "fma"))
}

/// Runs `skyfleet ARGS` (which must succeed), with glibc's default or its non-FMA maths.
fn skyfleet_with_glibc(without_fma: bool, args: &[&str]) {
    let mut command = Command::new(common::skyfleet_binary());
    if without_fma {
        command.env("GLIBC_TUNABLES", WITHOUT_FMA);
    }
    let output = command.args(args).output().expect("skyfleet runs");
    assert!(output.status.success(), "skyfleet {args:?}: {}", String::from_utf8_lossy(&output.stderr));
}

fn read(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The climb study's outcomes (the autopilot's altitude hold commands γ_c = asin(ḣ_c/V) at
/// every step; 200 dispersed samples, of which 42 differed in their last bits while
/// that asin was the platform's), the single climb's trace and its recording (map positions
/// and attitude quaternions) are the same bytes whichever maths glibc runs.
#[test]
fn the_climb_gives_the_same_bits_whatever_maths_glibc_picks_for_the_cpu() {
    if !cpu_has_fma() {
        eprintln!("this CPU has no FMA: glibc runs the same maths both ways, nothing to compare");
        return;
    }
    let out = common::out_dir("platform-maths", "climb");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let study = root.join("scenes/studies/climb_10km_mc.toml");
    let climb = root.join("scenes/climb_10km.toml");
    for (name, without_fma) in [("default", false), ("without-fma", true)] {
        let dir = out.join(name);
        let (study_out, trace, recording) = (dir.join("study"), dir.join("climb.csv"), dir.join("climb.mcap"));
        let study_args = ["montecarlo", study.to_str().unwrap(), "--samples", "200", "--no-plots", "--no-record", "--quiet", "--out", study_out.to_str().unwrap()];
        skyfleet_with_glibc(without_fma, &study_args);
        let run_args = ["run", climb.to_str().unwrap(), "--quiet", "--trace", trace.to_str().unwrap(), "--out", recording.to_str().unwrap()];
        skyfleet_with_glibc(without_fma, &run_args);
    }
    for file in ["study/outcomes.csv", "study/summary.json", "climb.csv", "climb.mcap"] {
        let (default, without_fma) = (read(&out.join("default").join(file)), read(&out.join("without-fma").join(file)));
        assert!(default.len() > 1000, "{file}: {} bytes", default.len());
        assert!(default == without_fma, "{file} differs when glibc runs its maths without FMA");
    }
}
