//! A shard's folder: written atomically and labelled with the study it belongs to, so that
//! a killed task never leaves a folder that looks complete and `merge` can tell missing,
//! duplicate and foreign shards apart.
//!
//! A shard run writes everything into a hidden temporary folder beside its `--out`
//! (`.NAME.part-PID-TIME`), writes `shard.json` ([`Manifest`]: the study's hash, the shard
//! index and count, the samples) last, syncs the files and renames the temporary folder to
//! `--out`. Only a complete shard has its final name and a manifest.

use std::collections::BTreeMap;
use std::hash::Hasher as _;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::sampling::SamplingPlan;
use super::{MonteCarloError, Shard, Study};
use crate::model::input_file::{MAX_STUDY_FILE_BYTES, read_text};

/// The manifest's file in a shard folder.
pub const MANIFEST_FILE: &str = "shard.json";

/// What identifies a study: a 64-bit FNV-1a hash, as 16 hex digits, of the scene's text, the
/// aircraft definitions it flies (files and overrides resolved), the number of samples, the
/// seed and, unless random, the sampling plan (`--sampling`). Two runs with the same id fly
/// the same samples with the same values.
pub fn study_id(study: &Study) -> String {
    let mut hasher = fnv::FnvHasher::default();
    let aircraft: BTreeMap<&String, String> = study.scene.aircraft.iter().map(|(name, definition)| (name, serde_json::to_string(definition).unwrap_or_default())).collect();
    let mut parts = vec![study.scene.text.clone(), serde_json::to_string(&aircraft).unwrap_or_default(), study.section.samples.to_string(), study.section.seed.to_string()];
    if study.section.sampling != SamplingPlan::Random {
        parts.push(study.section.sampling.name().to_string());
    }
    for part in parts {
        hasher.write(&(part.len() as u64).to_le_bytes());
        hasher.write(part.as_bytes());
    }
    format!("{:016x}", hasher.finish())
}

/// `shard.json`: which study and which part of it a complete shard folder holds.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Manifest {
    /// [`study_id`].
    pub study: String,
    /// The scene file as the run was given it.
    pub scene: String,
    pub samples: u64,
    pub seed: u64,
    /// This shard's index, of `shards`.
    pub shard: u64,
    pub shards: u64,
    /// The samples it holds: [first_sample, end_sample).
    pub first_sample: u64,
    pub end_sample: u64,
}

impl Manifest {
    /// The manifest of `shard` of `study`.
    pub fn new(study: &Study, shard: Shard) -> Self {
        let range = shard.range(study.section.samples);
        Manifest {
            study: study_id(study),
            scene: study.scene.path.display().to_string(),
            samples: study.section.samples,
            seed: study.section.seed,
            shard: shard.index,
            shards: shard.count,
            first_sample: range.start,
            end_sample: range.end,
        }
    }

    /// `folder`'s manifest; `None` when it has none (not a complete shard folder).
    pub fn read(folder: &Path) -> Result<Option<Manifest>, MonteCarloError> {
        let path = folder.join(MANIFEST_FILE);
        match read_text(&path, MAX_STUDY_FILE_BYTES) {
            Ok(text) => serde_json::from_str(&text).map(Some).map_err(|e| file_error(&path, e.to_string())),
            Err(error) if error.kind() == std::io::ErrorKind::NotFound => Ok(None),
            Err(error) => Err(file_error(&path, error.to_string())),
        }
    }

    /// `I/K`.
    pub fn shard(&self) -> Shard {
        Shard { index: self.shard, count: self.shards }
    }

    /// True when `other` is a shard of the same study cut into the same number of shards.
    pub fn same_study(&self, other: &Manifest) -> bool {
        (&self.study, self.samples, self.seed, self.shards) == (&other.study, other.samples, other.seed, other.shards)
    }

    /// "shard I/K of SCENE (N samples, seed S, study ID)", or "the study SCENE (…)" when whole.
    pub fn describe(&self) -> String {
        let what = if self.shards == 1 { "the study".to_string() } else { format!("shard {} of", self.shard()) };
        format!("{what} {} ({} samples, seed {}, study {})", self.scene, self.samples, self.seed, self.study)
    }
}

/// A shard being written: files go into [`ShardWriter::folder`], a temporary folder that
/// [`ShardWriter::commit`] renames to the shard's folder once its manifest is written.
#[derive(Debug)]
pub struct ShardWriter {
    target: PathBuf,
    temporary: PathBuf,
    manifest: Manifest,
    /// A whole study's writer: its commit replaces an earlier result of the folder.
    replaces: bool,
}

impl ShardWriter {
    /// Checks that `target` may receive this shard (absent, an empty folder, never another
    /// study's shard or a folder of other files: `MonteCarloError::Input`) and creates the
    /// temporary folder beside it.
    pub fn begin(target: &Path, manifest: Manifest) -> Result<Self, MonteCarloError> {
        check_target(target, &manifest)?;
        Self::create(target, manifest, false)
    }

    /// A whole study's writer: `target` may be absent, empty or hold this study's earlier
    /// result; another study's result (or results with no manifest) only with `force`, and
    /// files no study writes never (`MonteCarloError::Input`). Its commit replaces the folder.
    pub fn begin_study(target: &Path, manifest: Manifest, force: bool) -> Result<Self, MonteCarloError> {
        check_study_target(target, &manifest, force)?;
        Self::create(target, manifest, true)
    }

    fn create(target: &Path, manifest: Manifest, replaces: bool) -> Result<Self, MonteCarloError> {
        let absolute = std::path::absolute(target).map_err(|e| file_error(target, e.to_string()))?;
        let (Some(parent), Some(name)) = (absolute.parent(), absolute.file_name()) else {
            return Err(MonteCarloError::Input(format!("--out {} names no folder to write a shard into", target.display())));
        };
        std::fs::create_dir_all(parent).map_err(|e| file_error(parent, e.to_string()))?;
        let nanos = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos());
        let temporary = parent.join(format!(".{}.part-{}-{nanos:x}", name.to_string_lossy(), std::process::id()));
        std::fs::create_dir(&temporary).map_err(|e| file_error(&temporary, e.to_string()))?;
        Ok(ShardWriter { target: target.to_path_buf(), temporary, manifest, replaces })
    }

    /// Where the shard's files are written until [`ShardWriter::commit`].
    pub fn folder(&self) -> &Path {
        &self.temporary
    }

    /// Writes the manifest, syncs every file to disk and renames the temporary folder to the
    /// shard's folder; returns that folder. Should another run have completed the same
    /// folder meanwhile, this run's copy stays where it was written and the error says so.
    pub fn commit(self) -> Result<PathBuf, MonteCarloError> {
        let manifest = self.temporary.join(MANIFEST_FILE);
        let text = serde_json::to_string_pretty(&self.manifest).map_err(|e| file_error(&manifest, e.to_string()))? + "\n";
        std::fs::write(&manifest, text).map_err(|e| file_error(&manifest, e.to_string()))?;
        sync_tree(&self.temporary).map_err(|e| file_error(&self.temporary, e.to_string()))?;
        let earlier = self.move_earlier_aside()?;
        std::fs::rename(&self.temporary, &self.target).map_err(|e| {
            file_error(&self.target, format!("cannot rename the finished shard {} to it ({e}): the shard stays there", self.temporary.display()))
        })?;
        if let Some(parent) = self.target.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::File::open(parent).and_then(|f| f.sync_all()).map_err(|e| file_error(parent, e.to_string()))?;
        }
        if let Some(earlier) = earlier {
            std::fs::remove_dir_all(&earlier).map_err(|e| file_error(&earlier, format!("the earlier result moved here could not be removed ({e})")))?;
        }
        Ok(self.target)
    }

    /// After an interrupted whole study (a shard is never committed unfinished): the folder (its recording, no outcomes) gets the target's
    /// name when the target holds nothing; else it stays where it was written, so an earlier
    /// complete result is never replaced by an unfinished one. Returns where the files are.
    pub fn commit_interrupted(self) -> Result<PathBuf, MonteCarloError> {
        match self.replaces && is_empty_or_absent(&self.target) {
            true => self.commit(),
            false => Ok(self.temporary),
        }
    }

    /// Removes the temporary folder of a study that wrote nothing worth keeping.
    pub fn abandon(self) {
        let _ = std::fs::remove_dir_all(&self.temporary);
    }

    /// A whole study's earlier result, renamed beside it (`.NAME.old-…`) until the new one
    /// has its name; `None` when there is none to replace.
    fn move_earlier_aside(&self) -> Result<Option<PathBuf>, MonteCarloError> {
        if !self.replaces || is_empty_or_absent(&self.target) {
            return Ok(None);
        }
        let name = self.temporary.file_name().map_or_else(String::new, |n| n.to_string_lossy().replacen(".part-", ".old-", 1));
        let aside = self.temporary.with_file_name(name);
        std::fs::rename(&self.target, &aside).map_err(|e| file_error(&self.target, format!("cannot move the earlier result aside to {} ({e}); the new one stays in {}", aside.display(), self.temporary.display())))?;
        Ok(Some(aside))
    }
}

fn is_empty_or_absent(folder: &Path) -> bool {
    std::fs::read_dir(folder).map_or(!folder.exists(), |mut entries| entries.next().is_none())
}

/// The names a study writes into its folder (plots/ holds only plots).
fn is_study_file(name: &str) -> bool {
    let watch = Path::new(WATCH_FILE);
    let siblings = crate::record::sibling_files(watch);
    ["outcomes.csv", "summary.json", super::fan::FAN_FILE, "plots", WATCH_FILE, MANIFEST_FILE].contains(&name)
        || crate::record::part_path(watch).as_os_str() == name
        || siblings.iter().any(|s| s.as_os_str() == name)
}

/// Refuses a whole study's target that holds another study's result (unless `force`), a
/// result no manifest identifies (unless `force`), or any file a study does not write.
fn check_study_target(target: &Path, manifest: &Manifest, force: bool) -> Result<(), MonteCarloError> {
    if !target.exists() {
        return Ok(());
    }
    if !target.is_dir() {
        return Err(MonteCarloError::Input(format!("--out {} is a file: name a folder for the study", target.display())));
    }
    let names: Vec<String> = std::fs::read_dir(target).map_err(|e| file_error(target, e.to_string()))?.flatten().map(|e| e.file_name().to_string_lossy().into_owned()).collect();
    if let Some(foreign) = names.iter().find(|name| !is_study_file(name)) {
        return Err(MonteCarloError::Input(format!("--out {} holds files no study writes ({foreign}, …): choose a new or empty folder", target.display())));
    }
    let held = Manifest::read(target)?;
    let refused = match &held {
        _ if names.is_empty() || force => return Ok(()),
        Some(held) if held.study == manifest.study && held.shards == manifest.shards => return Ok(()),
        Some(held) => format!("holds the results of {}, not of {}", held.describe(), manifest.describe()),
        None => format!("holds a study's results ({}, …) with no {MANIFEST_FILE} to say which study", names[0]),
    };
    Err(MonteCarloError::Input(format!("--out {} {refused}: choose another folder, or --force to replace them", target.display())))
}

/// Refuses a target that holds anything but nothing: a complete shard (of this or another
/// study) or other files are never replaced.
fn check_target(target: &Path, manifest: &Manifest) -> Result<(), MonteCarloError> {
    if !target.exists() {
        return Ok(());
    }
    if !target.is_dir() {
        return Err(MonteCarloError::Input(format!("--out {} is a file: name a folder for the shard", target.display())));
    }
    if let Some(held) = Manifest::read(target)? {
        let message = if held == *manifest {
            format!("--out {} already holds {}, complete: nothing to fly (remove the folder to fly it again)", target.display(), held.describe())
        } else {
            format!("--out {} holds {}, not {}: choose another folder", target.display(), held.describe(), manifest.describe())
        };
        return Err(MonteCarloError::Input(message));
    }
    let mut entries = std::fs::read_dir(target).map_err(|e| file_error(target, e.to_string()))?;
    if let Some(entry) = entries.next() {
        let name = entry.map_or_else(|_| "?".into(), |e| e.file_name().to_string_lossy().into_owned());
        return Err(MonteCarloError::Input(format!("--out {} already holds files ({name}, …) and no {MANIFEST_FILE}: choose a new or empty folder for the shard", target.display())));
    }
    Ok(())
}

/// `fsync` every file and folder below `folder`, so a renamed shard is on disk whole.
fn sync_tree(folder: &Path) -> std::io::Result<()> {
    for entry in std::fs::read_dir(folder)? {
        let path = entry?.path();
        if path.is_dir() {
            sync_tree(&path)?;
        } else {
            std::fs::File::open(&path)?.sync_all()?;
        }
    }
    std::fs::File::open(folder)?.sync_all()
}

/// The checks `merge` makes on shard folders with manifests: every folder has one, all are
/// of one study (the one most of them hold), no shard twice, none missing. Folders without
/// any manifest (written before manifests existed) are left to the table's own checks.
pub fn check_set(folders: &[PathBuf]) -> Result<(), MonteCarloError> {
    let manifests = folders.iter().map(|f| Manifest::read(f)).collect::<Result<Vec<_>, _>>()?;
    if manifests.iter().all(Option::is_none) {
        return Ok(());
    }
    let merge = |message: String| Err(MonteCarloError::Merge(message));
    if let Some(k) = manifests.iter().position(Option::is_none) {
        return merge(format!("{} has no {MANIFEST_FILE}: not a complete shard folder (an unfinished or killed task?)", folders[k].display()));
    }
    let manifests: Vec<Manifest> = manifests.into_iter().flatten().collect();
    let reference = most_common(&manifests);
    if let Some(k) = manifests.iter().position(|m| !m.same_study(reference)) {
        return merge(format!("{} holds {}, a shard of another study than the others' ({} shards of study {}): give one study's shards", folders[k].display(), manifests[k].describe(), reference.shards, reference.study));
    }
    let mut holder: Vec<Option<usize>> = vec![None; reference.shards as usize];
    for (k, manifest) in manifests.iter().enumerate() {
        let slot = holder.get_mut(manifest.shard as usize).ok_or_else(|| MonteCarloError::Merge(format!("{}: shard {} is outside its count", folders[k].display(), manifest.shard())))?;
        if let Some(first) = slot.replace(k) {
            return merge(format!("{} and {} both hold shard {}: give each shard once", folders[first].display(), folders[k].display(), manifest.shard()));
        }
    }
    let missing: Vec<String> = holder.iter().enumerate().filter(|(_, h)| h.is_none()).map(|(index, _)| {
        let shard = Shard { index: index as u64, count: reference.shards };
        let range = shard.range(reference.samples);
        format!("{shard} (samples {}..{})", range.start, range.end)
    }).collect();
    match missing.len() {
        0 => Ok(()),
        1 => merge(format!("shard {} is missing: give every shard of the study", missing[0])),
        n => merge(format!("{n} shards are missing: {}{}: give every shard of the study", missing[..n.min(5)].join(", "), if n > 5 { ", …" } else { "" })),
    }
}

/// Writes into `out` the manifest of the whole study whose shards `folders` hold (as a single
/// run of it writes), when they have manifests; the merged folder then names its study.
pub fn write_whole_manifest(folders: &[PathBuf], out: &Path) -> Result<(), MonteCarloError> {
    let Some(Some(first)) = folders.first().map(|f| Manifest::read(f)).transpose()? else { return Ok(()) };
    let whole = Manifest { shard: 0, shards: 1, first_sample: 0, end_sample: first.samples, ..first };
    let path = out.join(MANIFEST_FILE);
    let text = serde_json::to_string_pretty(&whole).map_err(|e| file_error(&path, e.to_string()))? + "\n";
    crate::whole_file::write_whole(&path, text.as_bytes()).map_err(|e| file_error(&path, e.source.to_string()))
}

/// The folders of `folders` that hold a watch recording (`watch.mcap`).
pub fn watch_recordings(folders: &[PathBuf]) -> Vec<&PathBuf> {
    folders.iter().filter(|folder| folder.join(WATCH_FILE).is_file()).collect()
}

/// The watch list's recording in a study folder.
pub const WATCH_FILE: &str = "watch.mcap";

/// The manifest most folders agree on (the first of those on a tie).
fn most_common(manifests: &[Manifest]) -> &Manifest {
    let count = |m: &Manifest| manifests.iter().filter(|other| other.same_study(m)).count();
    manifests.iter().rev().max_by_key(|m| count(m)).expect("at least one manifest")
}

fn file_error(path: &Path, message: String) -> MonteCarloError {
    MonteCarloError::File { path: path.display().to_string(), message }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn manifest(study: &str, shard: u64, shards: u64) -> Manifest {
        let range = Shard { index: shard, count: shards }.range(24);
        Manifest { study: study.into(), scene: "s.toml".into(), samples: 24, seed: 7, shard, shards, first_sample: range.start, end_sample: range.end }
    }

    /// A fresh folder under the system's temporary folder.
    fn scratch(name: &str) -> PathBuf {
        let folder = std::env::temp_dir().join(format!("skyfleet-test-{}-shard-dir-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&folder);
        std::fs::create_dir_all(&folder).unwrap();
        folder
    }

    /// Shard folders holding the given manifests, named `f0`, `f1`, ….
    fn folders(name: &str, manifests: &[Manifest]) -> Vec<PathBuf> {
        let root = scratch(name);
        manifests.iter().enumerate().map(|(k, m)| {
            let folder = root.join(format!("f{k}"));
            let writer = ShardWriter::begin(&folder, m.clone()).unwrap();
            std::fs::write(writer.folder().join("outcomes.csv"), "sample,status\n").unwrap();
            writer.commit().unwrap()
        }).collect()
    }

    fn merge_error(folders: &[PathBuf]) -> String {
        check_set(folders).unwrap_err().to_string()
    }

    #[test]
    fn a_shard_gets_its_name_only_when_complete() {
        let root = scratch("atomic");
        let target = root.join("shard-1");
        let writer = ShardWriter::begin(&target, manifest("a", 1, 4)).unwrap();
        std::fs::write(writer.folder().join("outcomes.csv"), "x").unwrap();
        // Until the commit (as when a task is killed here) the shard has no name of its own.
        assert!(!target.exists());
        let temporary = writer.folder().to_path_buf();
        assert!(temporary.file_name().unwrap().to_string_lossy().starts_with(".shard-1.part-"), "{}", temporary.display());
        assert_eq!(writer.commit().unwrap(), target);
        assert!(!temporary.exists());
        assert_eq!(std::fs::read_to_string(target.join("outcomes.csv")).unwrap(), "x");
        assert_eq!(Manifest::read(&target).unwrap(), Some(manifest("a", 1, 4)));
        assert_eq!(Manifest::read(&root).unwrap(), None);
    }

    #[test]
    fn a_shard_never_replaces_what_a_folder_holds() {
        let root = scratch("targets");
        let done = folders("targets-done", &[manifest("a", 1, 4)]).remove(0);
        let again = ShardWriter::begin(&done, manifest("a", 1, 4)).unwrap_err().to_string();
        assert_eq!(again, format!("--out {} already holds shard 1/4 of s.toml (24 samples, seed 7, study a), complete: nothing to fly (remove the folder to fly it again)", done.display()));
        let other = ShardWriter::begin(&done, manifest("b", 1, 4)).unwrap_err().to_string();
        assert_eq!(other, format!("--out {} holds shard 1/4 of s.toml (24 samples, seed 7, study a), not shard 1/4 of s.toml (24 samples, seed 7, study b): choose another folder", done.display()));
        let files = root.join("files");
        std::fs::create_dir_all(&files).unwrap();
        std::fs::write(files.join("notes.txt"), "mine").unwrap();
        let refused = ShardWriter::begin(&files, manifest("a", 0, 4)).unwrap_err().to_string();
        assert_eq!(refused, format!("--out {} already holds files (notes.txt, …) and no shard.json: choose a new or empty folder for the shard", files.display()));
        assert_eq!(std::fs::read_to_string(files.join("notes.txt")).unwrap(), "mine");
        // An empty folder is taken.
        let empty = root.join("empty");
        std::fs::create_dir_all(&empty).unwrap();
        assert_eq!(ShardWriter::begin(&empty, manifest("a", 0, 4)).unwrap().commit().unwrap(), empty);
    }

    #[test]
    fn merge_names_missing_duplicate_and_foreign_shards() {
        let complete = folders("complete", &[manifest("a", 2, 3), manifest("a", 0, 3), manifest("a", 1, 3)]);
        assert!(check_set(&complete).is_ok());
        let missing = folders("missing", &[manifest("a", 0, 4), manifest("a", 3, 4)]);
        assert_eq!(merge_error(&missing), "merge: 2 shards are missing: 1/4 (samples 6..12), 2/4 (samples 12..18): give every shard of the study");
        assert_eq!(merge_error(&missing[..1]), "merge: 3 shards are missing: 1/4 (samples 6..12), 2/4 (samples 12..18), 3/4 (samples 18..24): give every shard of the study");
        let one = folders("one-missing", &[manifest("a", 0, 2)]);
        assert_eq!(merge_error(&one), "merge: shard 1/2 (samples 12..24) is missing: give every shard of the study");
        let twice = folders("twice", &[manifest("a", 0, 2), manifest("a", 1, 2), manifest("a", 1, 2)]);
        assert_eq!(merge_error(&twice), format!("merge: {} and {} both hold shard 1/2: give each shard once", twice[1].display(), twice[2].display()));
        // The foreign one is the one the others disagree with, wherever it stands.
        let foreign = folders("foreign", &[manifest("b", 1, 3), manifest("a", 0, 3), manifest("a", 1, 3), manifest("a", 2, 3)]);
        assert_eq!(
            merge_error(&foreign),
            format!("merge: {} holds shard 1/3 of s.toml (24 samples, seed 7, study b), a shard of another study than the others' (3 shards of study a): give one study's shards", foreign[0].display())
        );
        let cut_otherwise = folders("cut", &[manifest("a", 0, 2), manifest("a", 1, 2), manifest("a", 1, 3)]);
        assert!(merge_error(&cut_otherwise).starts_with(&format!("merge: {} holds shard 1/3 of s.toml", cut_otherwise[2].display())));
        let unfinished = scratch("unfinished");
        assert_eq!(
            merge_error(&[complete[0].clone(), unfinished.clone()]),
            format!("merge: {} has no shard.json: not a complete shard folder (an unfinished or killed task?)", unfinished.display())
        );
        assert!(check_set(&[unfinished]).is_ok(), "folders of an older skyfleet, without manifests, are left to the table's checks");
    }
}
