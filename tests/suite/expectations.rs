//! Scenes that state what they demonstrate: `[[expect]]` measured by `skyfleet run`, printed
//! beside the expected value and written to `--report`; event times in the summary; study
//! plots that read no system font.

use crate::common;

use std::path::Path;

use common::{out_dir, skyfleet, skyfleet_ok};

/// The measured value on the summary line that starts with `label`.
fn measured(stdout: &str, label: &str) -> f64 {
    let line = stdout.lines().map(str::trim).find(|l| l.starts_with(label)).unwrap_or_else(|| panic!("no `{label}` line in {stdout}"));
    line[label.len()..].split_whitespace().next().and_then(|v| v.parse().ok()).unwrap_or_else(|| panic!("no value in {line}"))
}

#[test]
fn the_phugoid_run_prints_its_period_within_one_percent_of_68_4_s() {
    let stdout = skyfleet_ok(&["run", "scenes/phugoid.toml", "--no-record", "--quiet"]);
    let period = measured(&stdout, "phugoid period");
    assert!((period - 68.4365).abs() < 0.01 * 68.4365, "period {period} s: {stdout}");
    assert!(stdout.contains("expected 68.4365 ± 0.684 s   pass"), "{stdout}");
    let zeta = measured(&stdout, "phugoid damping ratio");
    assert!((zeta - 0.024708).abs() < 0.0025, "ζ {zeta}");
}

#[test]
fn the_glide_names_its_ground_contact_time_in_the_summary_and_the_report() {
    let out = out_dir("expect", "glide");
    let report = out.join("glide.json");
    let stdout = skyfleet_ok(&["run", "scenes/glide.toml", "--no-record", "--quiet", "--report", report.to_str().unwrap()]);
    assert!(stdout.contains("ground_contact              1  (aircraft 0 at 385.08 s)"), "{stdout}");
    let contact = measured(&stdout, "ground contact");
    assert!((contact - 385.08).abs() < 0.01, "{contact}");
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    let entries = json["expectations"].as_array().unwrap();
    assert_eq!(entries.len(), 2);
    assert_eq!(entries[0]["quantity"], "event_time");
    assert_eq!(entries[0]["event"], "ground_contact");
    assert_eq!(entries[0]["unit"], "s");
    assert!((entries[0]["measured"].as_f64().unwrap() - 385.08).abs() < 0.01);
    assert_eq!(entries[0]["passed"], true);
    assert_eq!(entries[1]["signal"], "north_m");
    assert!((entries[1]["measured"].as_f64().unwrap() - 50188.1).abs() < 1.0, "{}", entries[1]);
}

#[test]
fn every_shipped_demonstration_meets_what_it_declares() {
    // The README's promises: each scene measures them, and all pass (exit 4 otherwise).
    let promised = [
        ("phugoid", 2),
        ("doublet", 2),
        ("aileron_roll", 2),
        ("level_turn", 2),
        ("glide", 2),
        ("climb_10km", 3),
    ];
    for (scene, count) in promised {
        let path = format!("scenes/{scene}.toml");
        let stdout = skyfleet_ok(&["run", &path, "--no-record", "--quiet", "--fail-on-expect"]);
        assert!(stdout.contains(&format!("measured ({count} of {count} as expected):")), "{scene}: {stdout}");
    }
}

#[test]
fn a_missed_expectation_is_marked_and_fails_the_run_when_asked() {
    let out = out_dir("expect", "missed");
    let aircraft = std::fs::canonicalize("scenes/aircraft/transport.toml").unwrap();
    let text = std::fs::read_to_string("scenes/aileron_roll.toml").unwrap();
    let text = text.replace("aircraft/transport.toml", aircraft.to_str().unwrap()).replace("expected = 0.294746", "expected = 0.35");
    let scene = out.join("roll.toml");
    std::fs::write(&scene, text).unwrap();
    let plain = skyfleet(&["run", scene.to_str().unwrap(), "--no-record", "--quiet"]);
    assert_eq!(plain.status.code(), Some(0));
    let stdout = String::from_utf8_lossy(&plain.stdout);
    assert!(stdout.contains("measured (1 of 2 as expected):"), "{stdout}");
    assert!(stdout.contains("expected 0.35 ± 0.003 s   FAIL"), "{stdout}");
    let strict = skyfleet(&["run", scene.to_str().unwrap(), "--no-record", "--quiet", "--fail-on-expect"]);
    assert_eq!(strict.status.code(), Some(4));
    assert_eq!(String::from_utf8_lossy(&strict.stderr).trim_end(), "error: 1 of 2 expectations missed: roll time constant");
}

#[test]
fn check_accepts_every_shipped_scene_with_its_expectations() {
    for scene in ["phugoid", "doublet", "aileron_roll", "level_turn", "glide", "climb_10km"] {
        let path = format!("scenes/{scene}.toml");
        let stdout = skyfleet_ok(&["check", &path]);
        assert!(stdout.starts_with(&format!("{path}: ok")), "{stdout}");
    }
}

/// Every file of a folder, by name, with its bytes.
fn files(folder: &Path) -> Vec<(String, Vec<u8>)> {
    let mut found: Vec<_> = std::fs::read_dir(folder).unwrap().flatten().map(|e| (e.file_name().to_string_lossy().into_owned(), std::fs::read(e.path()).unwrap())).collect();
    found.sort();
    found
}

#[test]
fn study_plots_are_the_same_bytes_with_and_without_system_fonts() {
    let run = |name: &str, hide_fonts: bool| {
        let out = out_dir("expect-plots", name);
        let mut command = std::process::Command::new(env!("CARGO_BIN_EXE_skyfleet"));
        command.args(["montecarlo", "scenes/studies/glide_drag_mc.toml", "--samples", "24", "--no-record", "--quiet", "--out"]).arg(&out);
        if hide_fonts {
            // An empty fontconfig configuration and no font folders: no system font is found.
            // (beside the study's folder, which a study refuses to share with other files).
            let fonts = out_dir("expect-plots", "no-fonts-config");
            let empty = fonts.join("fonts.conf");
            std::fs::write(&empty, "<?xml version=\"1.0\"?><fontconfig></fontconfig>\n").unwrap();
            command.env("FONTCONFIG_FILE", &empty).env("FONTCONFIG_PATH", &fonts).env("XDG_DATA_HOME", &fonts).env("HOME", &fonts).env_remove("SKYFLEET_FONT");
        }
        let output = command.output().unwrap();
        assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
        files(&out.join("plots"))
    };
    let (with, without) = (run("fonts", false), run("no-fonts", true));
    assert!(with.len() >= 10, "{} plots", with.len());
    for ((name, one), (other, two)) in with.iter().zip(&without) {
        assert_eq!(name, other);
        assert!(one == two, "{name} differs without system fonts");
    }
    // The text is drawn: the SVG histogram holds its title as glyphs.
    let (_, svg) = with.iter().find(|(name, _)| name == "hist_ground_contact_time_s.svg").expect("the ground-contact histogram");
    let svg = String::from_utf8_lossy(svg);
    assert!(svg.contains("24 samples of study glide_drag_mc (seed"), "title");
    assert!(svg.contains("mean = "), "the mean marker's legend");
}
