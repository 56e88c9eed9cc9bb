//! The malformed-scene corpus (`tests/malformed_scenes/`): each file states on its first line
//! the exact one-line error `skyfleet check` must print, with exit code 2. And a fuzz
//! property: arbitrary bytes and mutated valid scenes never panic the loader.

use std::path::Path;
use std::process::Command;

use proptest::prelude::*;

fn check(path: &str) -> (Option<i32>, String) {
    let output = Command::new(env!("CARGO_BIN_EXE_skyfleet")).args(["check", path]).output().expect("runs");
    (output.status.code(), String::from_utf8_lossy(&output.stderr).into_owned())
}

#[test]
fn every_malformed_scene_gives_its_exact_error_and_exit_code_2() {
    // Scenes only: tests/malformed_scenes/aircraft/ holds the malformed aircraft files they use.
    let mut files: Vec<_> = std::fs::read_dir("tests/malformed_scenes").unwrap().flatten().map(|e| e.path()).filter(|p| p.is_file()).collect();
    files.sort();
    assert!(files.len() >= 25, "the corpus has {} scenes", files.len());
    for file in files {
        let path = file.to_string_lossy().into_owned();
        let text = std::fs::read_to_string(&file).unwrap();
        let expected = text.lines().next().and_then(|l| l.strip_prefix("# expect: ")).expect("first line states the error");
        let (code, stderr) = check(&path);
        assert_eq!(code, Some(2), "{path}: exit code");
        assert_eq!(stderr.lines().count(), 1, "{path}: one line, got {stderr}");
        assert_eq!(stderr.trim_end(), format!("error: {expected}"), "{path}");
    }
}

#[test]
fn an_unreadable_scene_is_an_input_error() {
    let (code, stderr) = check("tests/malformed_scenes/does-not-exist.toml");
    assert_eq!(code, Some(2));
    assert_eq!(stderr.trim_end(), "error: tests/malformed_scenes/does-not-exist.toml: cannot read the scene: No such file or directory (os error 2)");
}

fn load(text: &str) {
    // Parsing, validation and building the groups (with trims) must return, never panic.
    if let Ok(scene) = skyfleet::scene::load::from_text(text, Path::new("scenes/fuzz.toml")) {
        let _ = scene.groups();
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_bytes_never_panic_the_loader(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        load(&String::from_utf8_lossy(&bytes));
    }

    #[test]
    fn mutated_valid_scenes_never_panic_the_loader(
        cut in 0usize..2000,
        insert in "[ -~\n]{0,12}",
        number in prop_oneof![Just("1e308".to_string()), Just("-0.0".to_string()), Just("nan".to_string()), Just("inf".to_string()), (-1e6f64..1e6).prop_map(|v| v.to_string())],
        which in 0usize..8,
    ) {
        let names = ["quickstart", "doublet", "phugoid", "level_turn", "climb_10km", "glide", "aileron_roll", "fleet_100k"];
        let original = std::fs::read_to_string(format!("scenes/{}.toml", names[which])).unwrap();
        let original = original.replace("count = 100000", "count = 3");
        let at = cut.min(original.len());
        let at = (0..=at).rev().find(|i| original.is_char_boundary(*i)).unwrap_or(0);
        // Splice text in, and replace the first number after the cut with an extreme one.
        let mut text = format!("{}{}{}", &original[..at], insert, &original[at..]);
        if let Some(start) = text[at..].find(|c: char| c.is_ascii_digit()).map(|i| i + at) {
            let end = text[start..].find(|c: char| !(c.is_ascii_digit() || c == '.')).map_or(text.len(), |i| i + start);
            text.replace_range(start..end, &number);
        }
        load(&text);
    }
}
