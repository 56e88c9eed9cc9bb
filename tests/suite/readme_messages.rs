//! `scenes/README.md` lists every error and warning a user can meet (issue #16, "Done
//! when"): each malformed scene's error has its form in "Every message, by pattern", and
//! every event kind (statuses and warnings) is named. `tests/suite/mutated_inputs.rs` checks the
//! errors of a thousand mutated inputs against the same list.

use crate::common;

use common::{matches_pattern, readme_message_patterns, readme_pattern_of};
use skyfleet::systems::EventKind;

#[test]
fn every_malformed_scene_error_has_its_form_listed_in_the_scenes_readme() {
    let patterns = readme_message_patterns();
    assert!(patterns.len() >= 30, "{} patterns", patterns.len());
    let mut files: Vec<_> = std::fs::read_dir("tests/malformed_scenes").unwrap().flatten().map(|e| e.path()).filter(|p| p.is_file()).collect();
    files.sort();
    let unlisted: Vec<String> = files
        .iter()
        .map(|file| std::fs::read_to_string(file).unwrap())
        .filter_map(|text| text.lines().next().and_then(|l| l.strip_prefix("# expect: ")).map(str::to_string))
        .filter(|expected| readme_pattern_of(expected, &patterns).is_none())
        .collect();
    assert!(unlisted.is_empty(), "not in scenes/README.md:\n{}", unlisted.join("\n"));
}

#[test]
fn every_event_kind_is_named_in_the_scenes_readme() {
    let readme = std::fs::read_to_string("scenes/README.md").unwrap();
    let missing: Vec<&str> = EventKind::ALL.iter().map(|kind| kind.name()).filter(|name| !readme.contains(&format!("`{name}`"))).collect();
    assert!(missing.is_empty(), "event kinds missing from scenes/README.md: {missing:?}");
}

#[test]
fn a_pattern_matches_only_its_form() {
    assert!(matches_pattern("fleet[0].count = 0 is outside the allowed range [1, 10000000]", "… = … is outside the allowed range …"));
    assert!(!matches_pattern("fleet[0].count: 0 is outside", "… = … is outside the allowed range …"));
    assert!(matches_pattern("missing field `dt_s`", "missing field `…`"));
    assert!(!matches_pattern("missing field `dt_s` and more", "missing field `…`"));
    assert!(matches_pattern("the scene has no [[fleet]] groups: nothing to fly", "the scene has no [[fleet]] groups: nothing to fly"));
}
