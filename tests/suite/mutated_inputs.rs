//! Mutation tests of every shipped input (issue #16, "Done when"): the scenes
//! (`scenes/*.toml`), studies (`scenes/studies/*.toml`) and aircraft files
//! (`scenes/aircraft/*.toml`) are mutated with a fixed seed (a line deleted or duplicated,
//! values swapped between keys, a number replaced by an extreme, a string or an array, the
//! file truncated, random or invalid UTF-8 bytes inserted, a key renamed, a table header
//! dropped) and each mutant is validated as `skyfleet check` validates it
//! ([`skyfleet::cli::check_scene`], in-process). Each must return within 10 s without a
//! panic, either Ok or one line naming the mutated file, with `line:column` when the error
//! is in the file's contents. A sample also goes through the real binary: exit 0, or exit 2
//! with the same single line on stderr.

use crate::common;

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::Duration;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Mutants per shipped file.
const MUTANTS_PER_FILE: usize = 80;
/// Longest a mutant's validation may take.
const TIME_LIMIT: Duration = Duration::from_secs(10);
/// Mutants also checked through the binary.
const BINARY_SAMPLE: usize = 20;

/// Replacements for a number: extremes, non-finite values, the smallest subnormal, and
/// values of the wrong type.
const REPLACEMENTS: [&str; 12] = ["-1", "0", "1e308", "-1e308", "nan", "inf", "-inf", "5e-324", "\"text\"", "[1, 2]", "{}", "true"];

/// What kind of shipped file a mutant comes from.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Kind {
    Scene,
    Study,
    Aircraft,
}

/// One mutated file ready to check: the scene to give `check`, and the file that was mutated
/// (the scene itself, or the aircraft file it flies).
struct Mutant {
    kind: Kind,
    scene: PathBuf,
    mutated: PathBuf,
    mutation: String,
}

/// What the validation said.
enum Verdict {
    Ok,
    Error(String),
    Panicked(String),
    TimedOut,
}

#[test]
fn mutated_scenes_studies_and_aircraft_files_never_panic_hang_or_give_more_than_one_line() {
    let mutants = write_mutants(&common::out_dir("mutants", "in-process"));
    assert!(mutants.len() >= 1000, "{} mutants", mutants.len());
    let patterns = common::readme_message_patterns();
    let mut failures = Vec::new();
    let (mut ok, mut errors) = (0, 0);
    for mutant in &mutants {
        match validate(&mutant.scene) {
            Verdict::Ok => ok += 1,
            Verdict::Error(message) => {
                errors += 1;
                if let Err(why) = check_message(mutant, &message, &patterns) {
                    failures.push(format!("{:?} {} ({}): {why}: {message:?}", mutant.kind, mutant.mutated.display(), mutant.mutation));
                }
            }
            Verdict::Panicked(why) => failures.push(format!("{} ({}): panicked: {why}", mutant.mutated.display(), mutant.mutation)),
            Verdict::TimedOut => failures.push(format!("{} ({}): no answer within {TIME_LIMIT:?}", mutant.mutated.display(), mutant.mutation)),
        }
    }
    println!("{} mutants: {ok} ok, {errors} rejected, {} bad answers", mutants.len(), failures.len());
    assert!(failures.is_empty(), "{} of {} mutants:\n{}", failures.len(), mutants.len(), failures.join("\n"));
    // The mutations must reach past the syntax: most mutants are rejected, some pass.
    assert!(ok > 0 && errors > mutants.len() / 4, "{ok} ok, {errors} rejected");
}

#[test]
fn a_sample_of_mutants_gives_the_same_single_line_through_the_binary() {
    let mutants = write_mutants(&common::out_dir("mutants", "binary"));
    let stride = mutants.len() / BINARY_SAMPLE;
    for mutant in mutants.iter().step_by(stride).take(BINARY_SAMPLE) {
        let expected = match validate(&mutant.scene) {
            Verdict::Ok => None,
            Verdict::Error(message) => Some(format!("error: {message}\n")),
            _ => panic!("{} ({}): see the in-process test", mutant.mutated.display(), mutant.mutation),
        };
        let output = common::skyfleet(&[Path::new("check"), &mutant.scene]);
        let stderr = String::from_utf8_lossy(&output.stderr);
        let shown = format!("{} ({})", mutant.mutated.display(), mutant.mutation);
        match expected {
            None => assert_eq!((output.status.code(), stderr.as_ref()), (Some(0), ""), "{shown}"),
            Some(line) => assert_eq!((output.status.code(), stderr.as_ref()), (Some(2), line.as_str()), "{shown}"),
        }
    }
}

/// Runs `check`'s validation on a thread of its own, catching panics, waiting at most
/// [`TIME_LIMIT`].
fn validate(scene: &Path) -> Verdict {
    let (send, receive) = mpsc::channel();
    let scene = scene.to_path_buf();
    std::thread::spawn(move || {
        let verdict = match catch_unwind(AssertUnwindSafe(|| skyfleet::cli::check_scene(&scene))) {
            Ok(Ok(_)) => Verdict::Ok,
            Ok(Err(error)) => Verdict::Error(error.message),
            Err(payload) => Verdict::Panicked(payload.downcast_ref::<String>().cloned().or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string())).unwrap_or_default()),
        };
        let _ = send.send(verdict);
    });
    receive.recv_timeout(TIME_LIMIT).unwrap_or(Verdict::TimedOut)
}

/// An error must be one line, start with the mutated file (or, for an aircraft mutant, the
/// scene naming it), give `line:column` unless the file as a whole is at fault, and have a
/// form `scenes/README.md` lists.
fn check_message(mutant: &Mutant, message: &str, patterns: &[String]) -> Result<(), &'static str> {
    if message.contains('\n') || message.contains('\r') {
        return Err("more than one line");
    }
    let files = [mutant.mutated.display().to_string(), mutant.scene.display().to_string()];
    let rest = files.iter().find_map(|file| message.strip_prefix(file.as_str()).and_then(|r| r.strip_prefix(':'))).ok_or("does not start with the file")?;
    let located = rest.split(':').take(2).all(|part| !part.is_empty() && part.bytes().all(|b| b.is_ascii_digit()));
    // Whole-file errors: unreadable (not UTF-8) or empty of what a scene needs.
    let whole_file = ["cannot read", "missing field"].iter().any(|cause| rest.contains(cause));
    if !(located || whole_file) {
        return Err("no line:column");
    }
    common::readme_pattern_of(message, patterns).map(|_| ()).ok_or("its form is not listed in scenes/README.md")
}

/// Writes [`MUTANTS_PER_FILE`] mutants of each shipped file into copies of the scene
/// folders under `root`, so relative aircraft paths still resolve.
fn write_mutants(root: &Path) -> Vec<Mutant> {
    let scenes = root.join("scenes");
    for folder in ["studies", "aircraft"] {
        std::fs::create_dir_all(scenes.join(folder)).unwrap();
    }
    for entry in shipped("scenes/aircraft") {
        std::fs::copy(&entry, scenes.join("aircraft").join(entry.file_name().unwrap())).unwrap();
    }
    let mut rng = ChaCha8Rng::seed_from_u64(16);
    let mut mutants = Vec::new();
    let sources = [(Kind::Scene, "scenes"), (Kind::Study, "scenes/studies"), (Kind::Aircraft, "scenes/aircraft")];
    for (kind, folder) in sources {
        for original in shipped(folder) {
            let text = std::fs::read(&original).unwrap();
            let stem = original.file_stem().unwrap().to_string_lossy().into_owned();
            for n in 0..MUTANTS_PER_FILE {
                let (bytes, mutation) = mutate(&text, &mut rng);
                mutants.push(place(kind, &scenes, &stem, n, &bytes, mutation));
            }
        }
    }
    mutants
}

/// Writes one mutant; an aircraft mutant gets a copy of quickstart flying it.
fn place(kind: Kind, scenes: &Path, stem: &str, n: usize, bytes: &[u8], mutation: String) -> Mutant {
    let name = format!("{stem}_mutant{n:02}.toml");
    let (scene, mutated) = match kind {
        Kind::Scene => (scenes.join(&name), scenes.join(&name)),
        Kind::Study => (scenes.join("studies").join(&name), scenes.join("studies").join(&name)),
        Kind::Aircraft => {
            let quickstart = std::fs::read_to_string("scenes/quickstart.toml").unwrap();
            let flying = quickstart.replace(&format!("aircraft/{stem}.toml"), &format!("aircraft/{name}"));
            let scene = scenes.join(format!("flies_{name}"));
            std::fs::write(&scene, flying).unwrap();
            (scene, scenes.join("aircraft").join(&name))
        }
    };
    std::fs::write(&mutated, bytes).unwrap();
    Mutant { kind, scene, mutated, mutation }
}

/// The shipped `*.toml` files of a folder, sorted.
fn shipped(folder: &str) -> Vec<PathBuf> {
    let mut files: Vec<_> = std::fs::read_dir(folder).unwrap().flatten().map(|e| e.path()).filter(|p| p.extension().is_some_and(|e| e == "toml")).collect();
    files.sort();
    files
}

/// One random mutation of a file's bytes, and what it was.
fn mutate(text: &[u8], rng: &mut ChaCha8Rng) -> (Vec<u8>, String) {
    let mut lines: Vec<Vec<u8>> = text.split(|&b| b == b'\n').map(<[u8]>::to_vec).collect();
    let assignments: Vec<usize> = (0..lines.len()).filter(|&i| value_start(&lines[i]).is_some()).collect();
    let pick = |rng: &mut ChaCha8Rng, among: &[usize]| among[rng.random_range(0..among.len())];
    let joined = |lines: &[Vec<u8>]| lines.join(&b'\n');
    match rng.random_range(0..9) {
        0 => {
            let i = pick(rng, &assignments);
            lines.remove(i);
            (joined(&lines), format!("line {} deleted", i + 1))
        }
        1 => {
            let i = rng.random_range(0..lines.len());
            let copy = lines[i].clone();
            lines.insert(i, copy);
            (joined(&lines), format!("line {} duplicated", i + 1))
        }
        2 => {
            let (i, j) = (pick(rng, &assignments), pick(rng, &assignments));
            let (a, b) = (value_start(&lines[i]).unwrap(), value_start(&lines[j]).unwrap());
            let (value_i, value_j) = (lines[i][a..].to_vec(), lines[j][b..].to_vec());
            lines[i].truncate(a);
            lines[i].extend(value_j);
            lines[j].truncate(b);
            lines[j].extend(value_i);
            (joined(&lines), format!("values of lines {} and {} swapped", i + 1, j + 1))
        }
        3 | 4 => replace_number(text, rng),
        5 => {
            let at = rng.random_range(0..text.len());
            (text[..at].to_vec(), format!("truncated at byte {at}"))
        }
        6 => {
            let at = rng.random_range(0..=text.len());
            let noise: Vec<u8> = (0..rng.random_range(1..12)).map(|_| rng.random()).collect();
            ([&text[..at], &noise, &text[at..]].concat(), format!("bytes {noise:02x?} inserted at byte {at}"))
        }
        7 => {
            let i = pick(rng, &assignments);
            let key_end = lines[i].iter().position(|&b| b == b'=').unwrap();
            let at = rng.random_range(0..key_end.max(1));
            lines[i].insert(at, b'x');
            (joined(&lines), format!("key of line {} renamed", i + 1))
        }
        _ => {
            let headers: Vec<usize> = (0..lines.len()).filter(|&i| lines[i].first() == Some(&b'[')).collect();
            let i = pick(rng, &headers);
            lines.remove(i);
            (joined(&lines), format!("table header at line {} deleted", i + 1))
        }
    }
}

/// Where the value of a `key = value` line starts (not comments).
fn value_start(line: &[u8]) -> Option<usize> {
    let first = line.iter().position(|b| !b.is_ascii_whitespace())?;
    if line[first] == b'#' || line[first] == b'[' {
        return None;
    }
    let equals = line.iter().position(|&b| b == b'=')?;
    Some(equals + 1 + line[equals + 1..].iter().take_while(|b| b.is_ascii_whitespace()).count())
}

/// A number (digits not part of a name) replaced by one of [`REPLACEMENTS`].
fn replace_number(text: &[u8], rng: &mut ChaCha8Rng) -> (Vec<u8>, String) {
    let numbers = number_spans(text);
    let (start, end) = numbers[rng.random_range(0..numbers.len())];
    let replacement = REPLACEMENTS[rng.random_range(0..REPLACEMENTS.len())];
    ([&text[..start], replacement.as_bytes(), &text[end..]].concat(), format!("number at byte {start} replaced by {replacement}"))
}

/// Byte ranges of the numbers in a text (a digit run with its sign, point and exponent).
fn number_spans(text: &[u8]) -> Vec<(usize, usize)> {
    let is_name = |b: u8| b.is_ascii_alphanumeric() || b == b'_';
    let mut spans = Vec::new();
    let mut i = 0;
    while i < text.len() {
        let starts = text[i].is_ascii_digit() && (i == 0 || !is_name(text[i - 1]));
        if !starts {
            i += 1;
            continue;
        }
        let start = if i > 0 && text[i - 1] == b'-' { i - 1 } else { i };
        let mut end = i;
        while end < text.len() && (text[end].is_ascii_digit() || b"._eE+-".contains(&text[end])) {
            end += 1;
        }
        spans.push((start, end));
        i = end;
    }
    spans
}
