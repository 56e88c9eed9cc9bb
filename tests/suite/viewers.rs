//! Recordings in the real viewers, looked at as a person would (issue #13).
//!
//! - Foxglove Studio 1.48 (`@foxglove/studio-base`, its web build) in headless Chromium opens
//!   the shipped scenes' recordings with the layout skyfleet wrote beside them
//!   (`tests/viewers/foxglove/check.mjs`): the data source starts in 2026, Foxglove lists no
//!   problem, and every panel of the layout shows data.
//! - Rerun 0.41 renders the recording with the blueprint skyfleet wrote beside it.
//!
//! Screenshots stay in `target/viewers/` as test artifacts. Needs Chromium, Node.js, Mesa's
//! Vulkan drivers and PyPI (`bash .ci/run` installs them); without them these tests fail and
//! say what is missing.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::common;

/// Where the screenshots and recordings of these tests stay.
fn artifacts() -> PathBuf {
    let dir = PathBuf::from("target/viewers");
    std::fs::create_dir_all(&dir).expect("target/viewers");
    dir
}

/// Flies a shipped scene with its recording into `target/viewers/NAME.mcap`.
fn record_scene(name: &str) -> PathBuf {
    let out = artifacts().join(format!("{name}.mcap"));
    let output = Command::new(env!("CARGO_BIN_EXE_skyfleet"))
        .args(["run", &format!("scenes/{name}.toml"), "--quiet", "--force", "--out"])
        .arg(&out)
        .output()
        .expect("skyfleet runs");
    assert!(output.status.success(), "{name}: {}", String::from_utf8_lossy(&output.stderr));
    out
}

/// The JSON verdict of `check.mjs` on one recording and its written layout.
fn foxglove_verdict(recording: &Path, layout: &Path, screenshot: &Path) -> serde_json::Value {
    common::viewer_npm_packages();
    let output = Command::new("node")
        .arg("tests/viewers/foxglove/check.mjs")
        .arg("--mcap")
        .arg(recording)
        .arg("--layout")
        .arg(layout)
        .arg("--screenshot")
        .arg(screenshot)
        .args(["--timeout-s", "120", "--expect-year", "2026"])
        .output()
        .expect("node runs (Node.js is needed: `bash .ci/run` installs it)");
    let stdout = String::from_utf8_lossy(&output.stdout);
    serde_json::from_str(stdout.trim()).unwrap_or_else(|_| {
        panic!("check.mjs printed no verdict (Chromium is needed: `bash .ci/run` installs it):\n{stdout}{}", String::from_utf8_lossy(&output.stderr))
    })
}

#[test]
fn foxglove_studio_shows_every_panel_of_the_written_layout() {
    // The README's quickstart (a watched formation, no events) and the glide (one aircraft,
    // a ground contact, so the layout also has the events panel).
    for name in ["quickstart", "glide"] {
        let recording = record_scene(name);
        let layout = skyfleet::record::layout_path(&recording);
        let screenshot = artifacts().join(format!("foxglove-{name}.png"));
        let verdict = foxglove_verdict(&recording, &layout, &screenshot);
        assert_eq!(verdict["ok"], true, "{name}: Foxglove Studio does not show the recording as laid out:\n{verdict:#}");
        let start = verdict["start_time"].as_str().unwrap_or_default();
        assert!(start.starts_with("2026-"), "{name}: data source starts at {start}");
        assert_eq!(verdict["problems"].as_array().map(Vec::len), Some(0), "{name}: {verdict:#}");
        let panels = verdict["panels"].as_array().expect("panels");
        let written: serde_json::Value = serde_json::from_slice(&std::fs::read(&layout).unwrap()).unwrap();
        assert_eq!(panels.len(), written["configById"].as_object().unwrap().len(), "{name}: every panel checked");
        for panel in panels {
            assert_eq!(panel["has_data"], true, "{name}: {panel:#}");
        }
        let shows_events = panels.iter().any(|panel| panel["id"] == "RawMessages!events");
        assert_eq!(shows_events, name == "glide", "{name}: the events panel only when the run had events");
        assert!(std::fs::metadata(&screenshot).map(|m| m.len() > 50_000).unwrap_or(false), "{name}: screenshot kept");
    }
}

#[test]
fn rerun_shows_the_views_of_the_written_blueprint() {
    // Its own folder: the Foxglove test records the same scene at the same time.
    let dir = artifacts().join("rerun");
    std::fs::create_dir_all(&dir).unwrap();
    let recording = dir.join("quickstart.mcap");
    let output = Command::new(env!("CARGO_BIN_EXE_skyfleet"))
        .args(["run", "scenes/quickstart.toml", "--quiet", "--force", "--out"])
        .arg(&recording)
        .output()
        .expect("skyfleet runs");
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let blueprint = skyfleet::record::blueprint::blueprint_path_for(&recording);
    assert!(String::from_utf8_lossy(&output.stdout).contains(&blueprint.display().to_string()), "the summary names the blueprint");
    let screenshot = artifacts().join("rerun-quickstart.png");
    let default_screenshot = artifacts().join("rerun-quickstart-without-blueprint.png");
    // check.sh: the file's structure, `rerun rrd verify`, then the viewer (headless, Mesa
    // lavapipe) opened with the blueprint must show its views, not the default map, in a
    // screenshot that is not blank.
    let output = Command::new("bash")
        .arg("tests/viewers/rerun/check.sh")
        .args([&recording, &blueprint, &screenshot])
        .arg("--default-png")
        .arg(&default_screenshot)
        .output()
        .expect("bash runs");
    let printed = format!("{}{}", String::from_utf8_lossy(&output.stdout), String::from_utf8_lossy(&output.stderr));
    assert!(output.status.success(), "Rerun does not show the blueprint (Mesa's Vulkan drivers and PyPI are needed: `bash .ci/run`):\n{printed}");
    for expected in ["rerun rrd verify", "the viewer shows the blueprint's views", "is not blank"] {
        assert!(printed.contains(expected), "check.sh did not report {expected:?}:\n{printed}");
    }
    assert!(!printed.contains("FAIL"), "{printed}");
    assert!(std::fs::metadata(&screenshot).map(|m| m.len() > 50_000).unwrap_or(false), "screenshot kept");
}
