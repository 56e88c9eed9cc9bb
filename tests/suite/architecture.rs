//! The dependency picture of docs/architecture.md, checked by reading every path in the
//! sources: within each crate no two sibling modules (folders or files under one parent)
//! reach each other, directly or round a longer loop. Between the crates Cargo already
//! forbids a cycle (skyfleet → skyfleet-systems → skyfleet-model).
//!
//! A folder's `mod.rs` and the files in it count as one module here: the parent declares
//! and re-exports its children, and the children read the parent's shared items.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// One crate's source: its root folder and the file of its root module.
struct CrateSource {
    name: &'static str,
    root: &'static str,
    lib: &'static str,
}

const CRATES: [CrateSource; 3] = [
    CrateSource { name: "skyfleet-model", root: "src/model", lib: "src/model/lib.rs" },
    CrateSource { name: "skyfleet-systems", root: "systems", lib: "systems/lib.rs" },
    CrateSource { name: "skyfleet", root: "src", lib: "src/lib.rs" },
];

/// A module path inside a crate, e.g. `["record", "recorder"]` (empty: the crate root).
type ModulePath = Vec<String>;

/// Every module of the crate and its file: `lib.rs` is the root, `a/mod.rs` and `a.rs` are
/// `a`. Folders holding another crate (a `Cargo.toml`) are not this crate's.
fn modules(krate: &CrateSource) -> BTreeMap<ModulePath, PathBuf> {
    let mut found = BTreeMap::new();
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join(krate.root);
    collect(&root, &root, &mut found);
    found.insert(Vec::new(), Path::new(env!("CARGO_MANIFEST_DIR")).join(krate.lib));
    found.retain(|path, _| path.first().is_none_or(|first| first != "lib" && first != "main"));
    found
}

fn collect(root: &Path, folder: &Path, found: &mut BTreeMap<ModulePath, PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(folder).expect("source folder").map(|e| e.expect("entry").path()).collect();
    entries.sort();
    for path in entries {
        if path.is_dir() {
            if !path.join("Cargo.toml").exists() && path.file_name().is_some_and(|n| n != "target") {
                collect(root, &path, found);
            }
            continue;
        }
        if path.extension().is_none_or(|ext| ext != "rs") {
            continue;
        }
        let relative = path.strip_prefix(root).expect("under root").with_extension("");
        let mut module: ModulePath = relative.iter().map(|part| part.to_string_lossy().into_owned()).collect();
        if module.last().is_some_and(|last| last == "mod") {
            module.pop();
        }
        found.insert(module, path);
    }
}

/// The code of a file without its comments (doc comments name paths they do not use).
fn code(path: &Path) -> String {
    let text = std::fs::read_to_string(path).expect("source file");
    text.lines().map(|line| line.split("//").next().unwrap_or_default()).collect::<Vec<_>>().join("\n")
}

/// Every module path a file names through `crate::` or `super::` (with `use` groups
/// expanded one level), resolved against the crate's modules: the longest known prefix.
fn references(module: &ModulePath, is_folder: bool, text: &str, known: &BTreeMap<ModulePath, PathBuf>) -> BTreeSet<ModulePath> {
    let mut found = BTreeSet::new();
    for (start, keyword) in text.match_indices("crate::").map(|(i, _)| (i, "crate::")).chain(text.match_indices("super::").map(|(i, _)| (i, "super::"))) {
        let preceded = text[..start].chars().next_back().is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':');
        if preceded {
            continue;
        }
        // `super::` from a file is its folder's module; from a folder's mod.rs, the folder's parent.
        let mut base: ModulePath = if keyword == "crate::" { Vec::new() } else { module.clone() };
        let mut rest = &text[start + keyword.len()..];
        if keyword == "super::" {
            base.pop();
            if is_folder {
                base.pop();
            }
            while let Some(more) = rest.strip_prefix("super::") {
                base.pop();
                rest = more;
            }
        }
        for tail in expand(rest) {
            let mut path = base.clone();
            let mut best = base.clone();
            for segment in tail {
                path.push(segment);
                if known.contains_key(&path) {
                    best = path.clone();
                }
            }
            found.insert(best);
        }
    }
    found
}

/// The paths after `crate::`: one (`a::b::C`) or a group's members (`{a::B, c}`).
fn expand(rest: &str) -> Vec<Vec<String>> {
    if let Some(group) = rest.strip_prefix('{') {
        let mut depth = 0;
        let end = group.find(|c| {
            match c {
                '{' => depth += 1,
                '}' if depth == 0 => return true,
                '}' => depth -= 1,
                _ => {}
            }
            false
        });
        let inner = &group[..end.unwrap_or(group.len())];
        let mut members = Vec::new();
        let (mut depth, mut from) = (0, 0);
        for (i, c) in inner.char_indices() {
            match c {
                '{' => depth += 1,
                '}' => depth -= 1,
                ',' if depth == 0 => {
                    members.push(segments(&inner[from..i]));
                    from = i + 1;
                }
                _ => {}
            }
        }
        members.push(segments(&inner[from..]));
        return members;
    }
    vec![segments(rest)]
}

fn segments(path: &str) -> Vec<String> {
    path.trim()
        .split("::")
        .map(|segment| segment.trim().chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect::<String>())
        .take_while(|segment| !segment.is_empty())
        .collect()
}

/// For every parent module, the edges between its children: child A → child B when a file
/// inside A names a module inside B.
fn sibling_edges(krate: &CrateSource) -> BTreeMap<ModulePath, BTreeSet<(String, String)>> {
    let known = modules(krate);
    let mut edges: BTreeMap<ModulePath, BTreeSet<(String, String)>> = BTreeMap::new();
    for (module, file) in &known {
        let is_folder = file.file_name().is_some_and(|name| name == "mod.rs" || name == "lib.rs");
        for target in references(module, is_folder, &code(file), &known) {
            let common = module.iter().zip(&target).take_while(|(a, b)| a == b).count();
            if common < module.len() && common < target.len() {
                edges.entry(module[..common].to_vec()).or_default().insert((module[common].clone(), target[common].clone()));
            }
        }
    }
    edges
}

/// A cycle among the nodes of `edges`, if there is one, as the loop of names.
fn find_cycle(edges: &BTreeSet<(String, String)>) -> Option<Vec<String>> {
    let nodes: BTreeSet<&String> = edges.iter().flat_map(|(a, b)| [a, b]).collect();
    for start in nodes {
        let mut stack = vec![(start.clone(), vec![start.clone()])];
        let mut seen = BTreeSet::new();
        while let Some((node, path)) = stack.pop() {
            for (_, next) in edges.iter().filter(|(from, _)| *from == node) {
                if next == start {
                    return Some([path.clone(), vec![start.clone()]].concat());
                }
                if seen.insert(next.clone()) {
                    stack.push((next.clone(), [path.clone(), vec![next.clone()]].concat()));
                }
            }
        }
    }
    None
}

#[test]
fn no_two_sibling_modules_reach_each_other() {
    let mut cycles = Vec::new();
    for krate in &CRATES {
        for (parent, edges) in sibling_edges(krate) {
            if let Some(cycle) = find_cycle(&edges) {
                cycles.push(format!("{} {}: {}", krate.name, if parent.is_empty() { "(root)".into() } else { parent.join("::") }, cycle.join(" → ")));
            }
        }
    }
    assert!(cycles.is_empty(), "import cycles:\n{}", cycles.join("\n"));
}

#[test]
fn the_checker_sees_a_cycle_and_the_known_edges() {
    let looped: BTreeSet<(String, String)> = [("a", "b"), ("b", "c"), ("c", "a")].iter().map(|(a, b)| (a.to_string(), b.to_string())).collect();
    assert_eq!(find_cycle(&looped), Some(vec!["a".into(), "b".into(), "c".into(), "a".into()]));
    let mut chain = looped.clone();
    chain.remove(&("c".to_string(), "a".to_string()));
    assert_eq!(find_cycle(&chain), None);
    // Edges it must find in the real sources (so the parser is not silently blind).
    let app = sibling_edges(&CRATES[2]);
    let root = &app[&Vec::new()];
    assert!(root.contains(&("cli".into(), "montecarlo".into())), "{root:?}");
    assert!(root.contains(&("montecarlo".into(), "record".into())), "{root:?}");
    let montecarlo = &app[&vec!["montecarlo".to_string()]];
    assert!(montecarlo.contains(&("study".into(), "tracker".into())), "{montecarlo:?}");
    let systems = &sibling_edges(&CRATES[1])[&Vec::new()];
    assert!(systems.contains(&("step_pass".into(), "pilots".into())), "{systems:?}");
    assert!(systems.contains(&("schedule".into(), "step_pass".into())), "{systems:?}");
    let model = &sibling_edges(&CRATES[0])[&Vec::new()];
    assert!(model.contains(&("scene".into(), "trim".into())), "{model:?}");
}

#[test]
fn the_model_crate_names_no_engine_and_the_engine_no_plugin() {
    let offenders = |krate: &CrateSource, words: &[&str]| -> Vec<String> {
        modules(krate)
            .values()
            .filter(|file| {
                let text = code(file);
                words.iter().any(|word| text.contains(word))
            })
            .map(|file| file.display().to_string())
            .collect()
    };
    let model = offenders(&CRATES[0], &["bevy_ecs", "skyfleet_systems", "skyfleet::"]);
    assert!(model.is_empty(), "the pure model names the engine: {model:?}");
    let engine = offenders(&CRATES[1], &["record::", "montecarlo::", "skyfleet::"]);
    assert!(engine.is_empty(), "the engine names a plugin: {engine:?}");
}
