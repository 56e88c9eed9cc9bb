//! Monte Carlo on Slurm. Against a live single-node cluster started on this machine
//! (`tests/slurm/start.sh`, root and Debian's slurmctld, slurmd, slurm-client and munge,
//! which `.ci/run` installs): a shipped study submitted as 4 array tasks and merged by the
//! merge job equals one process's run byte for byte; an array task killed while it flies
//! leaves no complete-looking shard, `status` names it and `resubmit` completes the study.
//! Without a cluster: the dry run's scripts, the one-line errors (exit 2) for bad input,
//! and array tasks finding their shard from Slurm's, Kubernetes' and AWS Batch's variables.

use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

const SKYFLEET: &str = env!("CARGO_BIN_EXE_skyfleet");

/// Longest wait for a submitted study's jobs (they take seconds on an idle node).
const JOB_TIMEOUT: Duration = Duration::from_secs(240);

fn scene(name: &str) -> String {
    format!("{}/scenes/studies/{name}.toml", env!("CARGO_MANIFEST_DIR"))
}

/// A fresh, absent folder for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = crate::common::test_temp(&format!("slurm-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// Runs `command`, failing the test with its stderr unless it succeeds; returns stdout.
fn succeed(mut command: impl std::borrow::BorrowMut<Command>) -> String {
    let command = command.borrow_mut();
    let output = command.output().expect("the command runs");
    assert!(output.status.success(), "{command:?}: {}{}", text(&output.stderr), text(&output.stdout));
    text(&output.stdout)
}

/// Asserts exit code 2 and exactly `message` as the one line on stderr.
fn assert_input_error(output: &Output, message: &str) {
    let stderr = text(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr, format!("error: {message}\n"));
}

/// The single-node cluster: started by `tests/slurm/start.sh`, stopped (every job cancelled,
/// every daemon it started, by pid) and removed when dropped, whatever the test did.
struct Cluster {
    dir: PathBuf,
}

impl Cluster {
    fn start() -> Cluster {
        let cluster = Cluster { dir: scratch("cluster") };
        let ports: Vec<String> = (0..2).map(|_| TcpListener::bind("127.0.0.1:0").unwrap()).collect::<Vec<_>>().iter().map(|l| l.local_addr().unwrap().port().to_string()).collect();
        let (started, said) = match Command::new("bash").arg("tests/slurm/start.sh").arg(&cluster.dir).args(&ports).output() {
            Ok(output) => (output.status.success(), text(&output.stdout) + &text(&output.stderr)),
            Err(error) => (false, format!("cannot run bash: {error}")),
        };
        assert!(started, "\n\n*** NO SLURM: this test needs a live single-node Slurm (root, and Debian's slurmctld slurmd slurm-client munge: `bash .ci/run` installs them) ***\n{said}\n");
        cluster
    }

    fn conf(&self) -> PathBuf {
        self.dir.join("slurm.conf")
    }

    /// A command that talks to this cluster.
    fn command(&self, program: &str) -> Command {
        let mut command = Command::new(program);
        command.env("SLURM_CONF", self.conf());
        command
    }

    fn skyfleet(&self, args: &[&str]) -> Command {
        let mut command = self.command(SKYFLEET);
        command.args(args);
        command
    }

    /// What squeue says of a job or array task, e.g. `RUNNING`; `None` once it is unknown.
    fn state(&self, job: &str) -> Option<String> {
        let output = self.command("squeue").args(["--noheader", "--array", "--states=all", "--format=%i|%T", &format!("--jobs={}", job.split('_').next().unwrap())]).output().ok()?;
        text(&output.stdout).lines().find_map(|line| line.split_once('|').filter(|(id, _)| *id == job).map(|(_, state)| state.to_string()))
    }

    /// Waits for `job` to end; its state.
    fn wait_for(&self, job: &str, log: &Path) -> String {
        let deadline = Instant::now() + JOB_TIMEOUT;
        loop {
            let state = self.state(job);
            if let Some(state) = state.as_deref().filter(|s| !matches!(*s, "PENDING" | "RUNNING" | "CONFIGURING" | "COMPLETING")) {
                return state.to_string();
            }
            assert!(Instant::now() < deadline, "job {job} still {state:?} after {JOB_TIMEOUT:?}; {}", self.diagnosis(log));
            std::thread::sleep(Duration::from_millis(100));
        }
    }

    /// The queue and the logs, for a failure's message.
    fn diagnosis(&self, logs: &Path) -> String {
        let queue = self.command("squeue").args(["--states=all", "--array"]).output().map(|o| text(&o.stdout)).unwrap_or_default();
        let tail = |path: &Path| std::fs::read_to_string(path).unwrap_or_default().lines().rev().take(8).collect::<Vec<_>>().join("\n");
        let mut logs: Vec<String> = std::fs::read_dir(logs).into_iter().flatten().flatten().map(|e| format!("{}:\n{}", e.path().display(), tail(&e.path()))).collect();
        logs.push(format!("slurmctld.log:\n{}", tail(&self.dir.join("logs/slurmctld.log"))));
        format!("squeue:\n{queue}\n{}", logs.join("\n"))
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        let _ = self.command("scancel").arg("--user=root").output();
        let deadline = Instant::now() + Duration::from_secs(15);
        while Instant::now() < deadline && self.command("squeue").arg("--noheader").output().is_ok_and(|o| o.status.success() && !o.stdout.is_empty()) {
            std::thread::sleep(Duration::from_millis(200));
        }
        let stopped = Command::new("bash").arg("tests/slurm/stop.sh").arg(&self.dir).status();
        if !stopped.is_ok_and(|s| s.success()) {
            eprintln!("tests/slurm/stop.sh {} failed: daemons may be left running", self.dir.display());
        }
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

/// The job ids `skyfleet slurm submit|resubmit` printed: (array job, merge job).
fn job_ids(stdout: &str) -> (String, String) {
    let id = |prefix: &str| {
        let line = stdout.lines().find(|l| l.starts_with(prefix)).unwrap_or_else(|| panic!("no '{prefix}' in {stdout}"));
        line[prefix.len()..].split([':', ' ']).next().unwrap().to_string()
    };
    (id("submitted array job "), id("submitted merge job "))
}

/// Every file below `folder`, relative to it, sorted.
fn files(folder: &Path) -> Vec<PathBuf> {
    let mut found = Vec::new();
    let mut pending = vec![folder.to_path_buf()];
    while let Some(dir) = pending.pop() {
        for entry in std::fs::read_dir(&dir).unwrap().flatten() {
            match entry.path().is_dir() {
                true => pending.push(entry.path()),
                false => found.push(entry.path().strip_prefix(folder).unwrap().to_path_buf()),
            }
        }
    }
    found.sort();
    found
}

/// The study folder holds every file the one-process run wrote, byte for byte, the watch
/// recording too (merged from the shards' recordings; its messages are compared first, for a
/// readable failure).
fn assert_same_study(single: &Path, merged: &Path) {
    let written = files(single);
    assert!(written.len() > 20, "{written:?}");
    for file in &written {
        let (one, other) = (std::fs::read(single.join(file)).unwrap(), std::fs::read(merged.join(file)).unwrap_or_default());
        if file == Path::new("watch.mcap") {
            assert_same_messages(&one, &other);
        }
        assert!(one == other, "{} of the Slurm study differs from the single run's", file.display());
    }
}

fn assert_same_messages(one: &[u8], other: &[u8]) {
    let messages = |bytes: &[u8]| -> Vec<(String, u32, u64, u64, Vec<u8>)> {
        mcap::read::MessageStream::new(bytes).expect("an MCAP file").map(|m| m.expect("reads")).map(|m| (m.channel.topic.clone(), m.sequence, m.log_time, m.publish_time, m.data.into_owned())).collect()
    };
    let (one, other) = (messages(one), messages(other));
    assert!(one.len() > 1000, "{} messages", one.len());
    assert!(one == other, "the watch recordings hold different messages ({} and {})", one.len(), other.len());
}

#[test]
fn a_study_on_a_live_slurm_cluster_equals_one_run_and_survives_a_killed_task() {
    let cluster = Cluster::start();
    let started = Instant::now();

    // A shipped study in 4 array tasks: the merge job's folder is the single run's.
    let single = scratch("turn-single");
    succeed(Command::new(SKYFLEET).args(["montecarlo", &scene("turn_timing_mc"), "--samples", "24", "--threads", "2", "--quiet", "--out"]).arg(&single));
    let study = scratch("turn-slurm");
    let stdout = succeed(cluster.skyfleet(&["slurm", "submit", &scene("turn_timing_mc"), "--shards", "4", "--samples", "24", "--threads", "1", "--out", study.to_str().unwrap()]));
    let (array, merge) = job_ids(&stdout);
    assert!(stdout.contains(&format!("submitted array job {array}: shards 0-3 of 4 (")), "{stdout}");
    assert!(stdout.contains(&format!("submitted merge job {merge} after array job {array} (afterok)")), "{stdout}");
    let logs = study.join("slurm/logs");
    assert_eq!(cluster.wait_for(&merge, &logs), "COMPLETED", "{}", cluster.diagnosis(&logs));
    assert_same_study(&single, &study);
    for shard in 0..4 {
        let log = std::fs::read_to_string(logs.join(format!("shard-{shard}.job-{array}.log"))).unwrap();
        assert!(log.contains(&format!("6 samples of 24 (shard {shard}/4 of the Slurm array) (6 flown), 12000 steps")), "{log}");
        assert!(log.contains("1 threads)"), "the task flies on SLURM_CPUS_PER_TASK threads: {log}");
    }
    let status = succeed(cluster.skyfleet(&["slurm", "status", study.to_str().unwrap()]));
    assert!(status.contains("shard 2     done     samples 12..18: 6 samples\n"), "{status}");
    assert!(status.contains(&format!("merge       done     job {merge} COMPLETED\n4 done, 0 running, 0 failed, 0 missing of 4 shards; merged\n")), "{status}");
    let again = succeed(cluster.skyfleet(&["slurm", "resubmit", study.to_str().unwrap()]));
    assert_eq!(again, format!("nothing to resubmit: every shard is done and {} is merged\n", study.display()));
    eprintln!("4 shards submitted, flown and merged in {:.1} s", started.elapsed().as_secs_f64());

    // A task killed while it flies: no shard folder, the others complete, the merge waits.
    let started = Instant::now();
    let single = scratch("climb-single");
    succeed(Command::new(SKYFLEET).args(["montecarlo", &scene("climb_10km_mc"), "--samples", "400", "--threads", "2", "--quiet", "--out"]).arg(&single));
    let study = scratch("climb-slurm");
    let logs = study.join("slurm/logs");
    let stdout = succeed(cluster.skyfleet(&["slurm", "submit", &scene("climb_10km_mc"), "--shards", "4", "--samples", "400", "--threads", "1", "--out", study.to_str().unwrap()]));
    let (array, merge) = job_ids(&stdout);
    let flying = |shard: u64| std::fs::read_dir(study.join("shards")).unwrap().flatten().map(|e| e.path()).find(|p| p.file_name().unwrap().to_string_lossy().starts_with(&format!(".shard-{shard}.part-")));
    let deadline = Instant::now() + JOB_TIMEOUT;
    while flying(1).is_none() {
        assert!(Instant::now() < deadline && !study.join("shards/shard-1").exists(), "shard 1 was not seen flying; {}", cluster.diagnosis(&logs));
        std::thread::sleep(Duration::from_millis(10));
    }
    succeed(cluster.command("scancel").arg(format!("{array}_1")));
    for shard in [0, 2, 3] {
        assert_eq!(cluster.wait_for(&format!("{array}_{shard}"), &logs), "COMPLETED", "{}", cluster.diagnosis(&logs));
    }
    assert_eq!(cluster.wait_for(&format!("{array}_1"), &logs), "CANCELLED");
    let unfinished = flying(1).expect("the killed task's folder stays hidden");
    assert!(!study.join("shards/shard-1").exists() && !unfinished.join("shard.json").exists() && !unfinished.join("outcomes.csv").exists(), "a killed task left a complete-looking shard");
    assert_eq!(cluster.state(&merge).as_deref(), Some("PENDING"), "the merge waits on a failed array");
    assert!(!study.join("summary.json").exists());
    let status = succeed(cluster.skyfleet(&["slurm", "status", study.to_str().unwrap()]));
    let line = status.lines().find(|l| l.starts_with("shard 1 ")).unwrap();
    let failed = format!("shard 1     failed   samples 100..200: job {array}_1 CANCELLED, no complete shard; {}: \"error: interrupted at t = ", logs.join(format!("shard-1.job-{array}.log")).display());
    assert!(line.starts_with(&failed) && line.ends_with(" s of 300.00 s; no outcomes written\""), "{status}");
    assert!(status.contains("shard 3     done     samples 300..400: 100 samples\n"), "{status}");
    assert!(status.contains(&format!("merge       not yet  job {merge} PENDING\n3 done, 0 running, 1 failed, 0 missing of 4 shards\n")), "{status}");
    let report: serde_json::Value = serde_json::from_str(&succeed(cluster.skyfleet(&["slurm", "status", study.to_str().unwrap(), "--json"]))).unwrap();
    assert_eq!(report["shards"][1]["state"], "failed");
    assert_eq!(report["shards"][1]["scheduler_state"], "CANCELLED");
    assert_eq!(report["merged"], false);
    // merge by hand refuses the incomplete set and names what is missing.
    let shard_folders: Vec<PathBuf> = [0, 2, 3].iter().map(|s| study.join(format!("shards/shard-{s}"))).collect();
    let output = Command::new(SKYFLEET).arg("merge").args(&shard_folders).arg("--out").arg(scratch("climb-partial")).output().unwrap();
    assert_input_error(&output, "merge: shard 1/4 (samples 100..200) is missing: give every shard of the study");

    // resubmit flies shard 1 alone, drops the stranded merge and merges after it.
    let stdout = succeed(cluster.skyfleet(&["slurm", "resubmit", study.to_str().unwrap()]));
    assert!(stdout.starts_with(&format!("cancelled merge job {merge}: it waited on shards that failed\n")), "{stdout}");
    let (array_again, merge_again) = job_ids(&stdout);
    assert!(stdout.contains(&format!("submitted array job {array_again}: shards 1 of 4 (")), "{stdout}");
    assert_eq!(cluster.wait_for(&merge_again, &logs), "COMPLETED", "{}", cluster.diagnosis(&logs));
    assert_eq!(cluster.state(&merge).as_deref(), Some("CANCELLED"));
    assert_same_study(&single, &study);
    let status = succeed(cluster.skyfleet(&["slurm", "status", study.to_str().unwrap()]));
    assert!(status.contains(&format!("shard 1     done     samples 100..200: 100 samples\n")), "{status}");
    assert!(status.ends_with("4 done, 0 running, 0 failed, 0 missing of 4 shards; merged\n"), "{status}");
    eprintln!("a killed task's study resubmitted and merged in {:.1} s", started.elapsed().as_secs_f64());
}

#[test]
fn a_dry_run_writes_scripts_a_slurm_user_recognises_and_submits_nothing() {
    let study = scratch("dry-run");
    // No Slurm needed: PATH without sbatch.
    let stdout = succeed(Command::new(SKYFLEET).env("PATH", "/nonexistent").args(["slurm", "submit", &scene("glide_drag_mc"), "--shards", "3", "--samples", "30", "--seed", "5", "--out", study.to_str().unwrap(), "--sbatch-option", "--partition=short", "--sbatch-option=--time=00:10:00", "--dry-run"]));
    let array = std::fs::read_to_string(study.join("slurm/shards.sbatch")).unwrap();
    let merge = std::fs::read_to_string(study.join("slurm/merge.sbatch")).unwrap();
    assert!(stdout.starts_with(&format!("# {}\n{array}\n# {}\n{merge}\n# submit with:\n", study.join("slurm/shards.sbatch").display(), study.join("slurm/merge.sbatch").display())), "{stdout}");
    assert!(stdout.ends_with(&format!("sbatch --parsable --dependency=afterok:${{array%%;*}} '{}'\n", study.join("slurm/merge.sbatch").display())), "{stdout}");
    for line in ["#SBATCH --array=0-2\n", &format!("#SBATCH --output={}/slurm/logs/shard-%a.job-%A.log\n", study.display()), "#SBATCH --partition=short\n#SBATCH --time=00:10:00\n"] {
        assert!(array.contains(line), "{line} in {array}");
    }
    assert!(array.starts_with("#!/bin/bash\n") && !array.contains("--cpus-per-task"), "{array}");
    assert!(array.contains(&format!("skyfleet='{}'\n", std::fs::canonicalize(SKYFLEET).unwrap().display())), "the scripts run this binary by absolute path: {array}");
    assert!(array.ends_with(&format!("exec \"$skyfleet\" montecarlo '{}' --samples 30 --seed 5 --no-plots --out \"$out/shards/shard-$SLURM_ARRAY_TASK_ID\"\n", scene("glide_drag_mc"))), "{array}");
    assert!(merge.ends_with("exec \"$skyfleet\" merge \"$out\"/shards/shard-* --out \"$out\"\n"), "{merge}");
    let record: serde_json::Value = serde_json::from_slice(&std::fs::read(study.join("slurm/study.json")).unwrap()).unwrap();
    assert_eq!((record["samples"].as_u64(), record["seed"].as_u64(), record["shards"].as_u64()), (Some(30), Some(5), Some(3)));
    assert_eq!(record["submissions"], serde_json::json!([]));
    // Submitting after a dry run takes the same folder (here: still no sbatch).
    let output = Command::new(SKYFLEET).env("PATH", "/nonexistent").args(["slurm", "submit", &scene("glide_drag_mc"), "--shards", "3", "--samples", "30", "--seed", "5", "--out", study.to_str().unwrap()]).output().unwrap();
    assert_input_error(&output, "no sbatch on PATH: run this on a Slurm login node, or give --dry-run to write the job scripts only");
    // `status` of a dry run: every shard missing, not submitted.
    let status = succeed(Command::new(SKYFLEET).env("PATH", "/nonexistent").args(["slurm", "status", study.to_str().unwrap()]));
    assert!(status.contains("shard 0     missing  samples 0..10: not submitted\n"), "{status}");
    assert!(status.contains("merge       not yet  not submitted\n0 done, 0 running, 0 failed, 3 missing of 3 shards\n"), "{status}");
    // --skyfleet names the binary on the cluster.
    let elsewhere = scratch("dry-run-elsewhere");
    succeed(Command::new(SKYFLEET).args(["slurm", "submit", &scene("glide_drag_mc"), "--shards", "2", "--samples", "4", "--threads", "8", "--skyfleet", "/opt/sky/bin/skyfleet", "--out", elsewhere.to_str().unwrap(), "--dry-run"]));
    let array = std::fs::read_to_string(elsewhere.join("slurm/shards.sbatch")).unwrap();
    assert!(array.contains("#SBATCH --cpus-per-task=8\n") && array.contains("skyfleet='/opt/sky/bin/skyfleet'\n"), "{array}");
}

#[test]
fn bad_input_is_a_one_line_error_with_exit_code_2_and_nothing_is_lost() {
    let submit = |out: &Path, extra: &[&str]| {
        Command::new(SKYFLEET).env("PATH", "/nonexistent").args(["slurm", "submit", &scene("turn_timing_mc"), "--samples", "24", "--out", out.to_str().unwrap()]).args(extra).output().unwrap()
    };
    let out = scratch("bad");
    assert_input_error(&submit(&out, &["--shards", "0", "--dry-run"]), "--shards 0 is outside [1, 24] (at most one shard per sample of the study's 24)");
    assert_input_error(&submit(&out, &["--shards", "25", "--dry-run"]), "--shards 25 is outside [1, 24] (at most one shard per sample of the study's 24)");
    assert_input_error(&submit(&out, &["--shards", "4"]), "no sbatch on PATH: run this on a Slurm login node, or give --dry-run to write the job scripts only");
    assert!(!out.exists(), "a refused submission writes nothing");
    assert_input_error(&submit(&out, &["--shards", "4", "--sbatch-option", "partition=x", "--dry-run"]), "--sbatch-option \"partition=x\" is not an sbatch option (give it as --sbatch-option=--partition=NAME)");
    assert_input_error(&submit(&out, &["--shards", "4", "--sbatch-option=--array=0-9", "--dry-run"]), "--sbatch-option --array=0-9: the job scripts set --array themselves");
    assert_input_error(&submit(&out, &["--shards", "4", "--threads", "2", "--sbatch-option=--cpus-per-task=4", "--dry-run"]), "--sbatch-option --cpus-per-task=4 and --threads both set the tasks' CPUs: give one of them");
    assert_input_error(&submit(&out, &["--shards", "4", "--skyfleet", "bin/skyfleet", "--dry-run"]), "--skyfleet bin/skyfleet is not an absolute path: the jobs run on other nodes, from other folders");
    assert!(!out.exists());
    let spaced = scratch("with space");
    assert_input_error(&submit(&spaced, &["--shards", "4", "--dry-run"]), &format!("--out {} holds ' ', which #SBATCH lines cannot carry: choose a plain path", spaced.display()));

    // A folder of another study (another seed), a one-process run's folder, anything else.
    succeed(Command::new(SKYFLEET).args(["slurm", "submit", &scene("turn_timing_mc"), "--samples", "24", "--seed", "1", "--shards", "2", "--out", out.to_str().unwrap(), "--dry-run"]));
    let record = std::fs::read(out.join("slurm/study.json")).unwrap();
    let message = text(&submit(&out, &["--shards", "4", "--dry-run"]).stderr);
    assert!(message.starts_with(&format!("error: --out {} holds another study ({}, 24 samples, seed 1, 2 shards (study ", out.display(), scene("turn_timing_mc"))) && message.ends_with("): choose another folder\n"), "{message}");
    assert_eq!(std::fs::read(out.join("slurm/study.json")).unwrap(), record, "the other study's record is kept");
    let single = scratch("bad-single");
    succeed(Command::new(SKYFLEET).args(["montecarlo", &scene("turn_timing_mc"), "--samples", "6", "--no-plots", "--no-record", "--quiet", "--out"]).arg(&single));
    let summary = std::fs::read(single.join("summary.json")).unwrap();
    assert_input_error(&submit(&single, &["--shards", "4", "--dry-run"]), &format!("--out {} holds a study's outputs (summary.json): choose a new or empty folder", single.display()));
    assert_eq!(std::fs::read(single.join("summary.json")).unwrap(), summary);
    let notes = scratch("bad-notes");
    std::fs::create_dir_all(&notes).unwrap();
    std::fs::write(notes.join("notes.txt"), "mine").unwrap();
    assert_input_error(&submit(&notes, &["--shards", "4", "--dry-run"]), &format!("--out {} is not empty (it holds notes.txt, …): choose a new or empty folder", notes.display()));

    // status and resubmit of a folder that is no submission.
    let output = Command::new(SKYFLEET).args(["slurm", "status"]).arg(&notes).output().unwrap();
    assert_input_error(&output, &format!("{} has no slurm/study.json: not a folder of `skyfleet slurm submit`", notes.display()));
    let output = Command::new(SKYFLEET).args(["slurm", "resubmit"]).arg(&notes).output().unwrap();
    assert_input_error(&output, &format!("{} has no slurm/study.json: not a folder of `skyfleet slurm submit`", notes.display()));
    assert_eq!(std::fs::read_to_string(notes.join("notes.txt")).unwrap(), "mine");
}

/// `skyfleet montecarlo` of the turn study's 24 samples with `env` set, into a fresh folder.
fn fly_shard(name: &str, env: &[(&str, &str)], extra: &[&str]) -> (PathBuf, Output) {
    let out = scratch(name);
    let output = fly_shard_into(&out, env, extra);
    (out, output)
}

/// The same into `out` as it is.
fn fly_shard_into(out: &Path, env: &[(&str, &str)], extra: &[&str]) -> Output {
    let mut command = Command::new(SKYFLEET);
    command.args(["montecarlo", &scene("turn_timing_mc"), "--samples", "24", "--no-plots", "--no-record", "--out", out.to_str().unwrap()]).args(extra);
    for name in ["SLURM_ARRAY_TASK_ID", "SLURM_ARRAY_TASK_MIN", "SLURM_ARRAY_TASK_MAX", "SLURM_ARRAY_TASK_COUNT", "SLURM_ARRAY_TASK_STEP", "SLURM_CPUS_PER_TASK", "JOB_COMPLETION_INDEX", "AWS_BATCH_JOB_ARRAY_INDEX", "AWS_BATCH_JOB_ARRAY_SIZE"] {
        command.env_remove(name);
    }
    command.envs(env.iter().copied());
    command.output().unwrap()
}

#[test]
fn array_tasks_find_their_shard_from_the_schedulers_variables() {
    let (explicit, output) = fly_shard("shard-flag", &[], &["--shard", "1/4"]);
    assert!(output.status.success(), "{}", text(&output.stderr));
    let same_files = |folder: &Path| ["outcomes.csv", "summary.json", "fan.json"].iter().all(|f| std::fs::read(folder.join(f)).unwrap() == std::fs::read(explicit.join(f)).unwrap());
    let slurm = [("SLURM_ARRAY_TASK_ID", "1"), ("SLURM_ARRAY_TASK_MIN", "0"), ("SLURM_ARRAY_TASK_MAX", "3"), ("SLURM_ARRAY_TASK_COUNT", "4"), ("SLURM_ARRAY_TASK_STEP", "1"), ("SLURM_CPUS_PER_TASK", "1")];
    let tasks: [(&str, &[(&str, &str)], &[&str], &str); 3] = [
        ("slurm", &slurm, &[], "the Slurm array"),
        ("kubernetes", &[("JOB_COMPLETION_INDEX", "1")], &["--shards", "4"], "the Kubernetes Indexed Job"),
        ("aws", &[("AWS_BATCH_JOB_ARRAY_INDEX", "1"), ("AWS_BATCH_JOB_ARRAY_SIZE", "4")], &[], "the AWS Batch array"),
    ];
    for (name, env, extra, source) in tasks {
        let (folder, output) = fly_shard(name, env, extra);
        let stdout = text(&output.stdout);
        assert!(output.status.success(), "{name}: {}", text(&output.stderr));
        assert!(stdout.contains(&format!("6 samples of 24 (shard 1/4 of {source}) (6 flown)")), "{stdout}");
        assert!(same_files(&folder), "{name}'s shard differs from --shard 1/4's");
        let manifest: serde_json::Value = serde_json::from_slice(&std::fs::read(folder.join("shard.json")).unwrap()).unwrap();
        assert_eq!((manifest["shard"].as_u64(), manifest["shards"].as_u64(), manifest["first_sample"].as_u64(), manifest["end_sample"].as_u64()), (Some(1), Some(4), Some(6), Some(12)));
    }
    let (_, output) = fly_shard("slurm-threads", &slurm, &[]);
    assert!(text(&output.stdout).contains(" 1 threads)"), "SLURM_CPUS_PER_TASK gives the threads");
    // An explicit --shard wins over the environment.
    let (folder, output) = fly_shard("slurm-flag", &slurm, &["--shard", "2/4"]);
    assert!(output.status.success() && text(&output.stdout).contains("6 samples of 24 (shard 2/4) (6 flown)"));
    assert!(std::fs::read_to_string(folder.join("outcomes.csv")).unwrap().lines().nth(1).unwrap().starts_with("12,"));
    // Inconsistent variables: one line, exit 2, nothing flown.
    let (folder, output) = fly_shard("slurm-gaps", &[("SLURM_ARRAY_TASK_ID", "3"), ("SLURM_ARRAY_TASK_MIN", "1"), ("SLURM_ARRAY_TASK_MAX", "3"), ("SLURM_ARRAY_TASK_COUNT", "2")], &[]);
    assert_input_error(&output, "the Slurm array is not contiguous (SLURM_ARRAY_TASK_MIN=1, SLURM_ARRAY_TASK_MAX=3, SLURM_ARRAY_TASK_COUNT=2, SLURM_ARRAY_TASK_STEP=1): submit --array=0-1 or give --shard I/K");
    assert!(!folder.exists());
    let (_, output) = fly_shard("kubernetes-no-count", &[("JOB_COMPLETION_INDEX", "1")], &[]);
    assert_input_error(&output, "JOB_COMPLETION_INDEX=1 is set (a Kubernetes Indexed Job): give --shards K, the Job's completions");
    let (_, output) = fly_shard("too-many", &[("JOB_COMPLETION_INDEX", "1")], &["--shards", "30"]);
    assert_input_error(&output, "shard 1/30 of the Kubernetes Indexed Job: 30 shards of 24 samples would leave shards empty (at most 24)");
    // A shard already complete is never flown over.
    let output = fly_shard_into(&explicit, &[], &["--shard", "1/4"]);
    let stderr = text(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    assert!(stderr.starts_with(&format!("error: --out {} already holds shard 1/4 of ", explicit.display())) && stderr.ends_with(", complete: nothing to fly (remove the folder to fly it again)\n"), "{stderr}");
}

#[test]
fn merge_never_writes_over_a_shard_and_names_the_shard_given_twice() {
    // Before: `merge A B --out A` exited 0 and replaced A's outcomes.csv by the merged table,
    // leaving a shard set that no longer merged ("sample 4 is twice").
    let (first, output) = fly_shard("merge-a", &[], &["--shard", "0/2"]);
    assert!(output.status.success(), "{}", text(&output.stderr));
    let (second, output) = fly_shard("merge-b", &[], &["--shard", "1/2"]);
    assert!(output.status.success(), "{}", text(&output.stderr));
    let table = std::fs::read(first.join("outcomes.csv")).unwrap();
    let merge = |folders: &[&Path], out: &Path| Command::new(SKYFLEET).arg("merge").args(folders).arg("--out").arg(out).arg("--quiet").output().unwrap();
    let output = merge(&[&first, &second], &first);
    let canonical = std::fs::canonicalize(first.join("outcomes.csv")).unwrap();
    assert_input_error(&output, &format!("--out {}/outcomes.csv would replace an input of this run ({}): choose another path", first.display(), canonical.display()));
    assert_eq!(std::fs::read(first.join("outcomes.csv")).unwrap(), table, "the shard is intact");
    let output = merge(&[&first, &second, &second], &scratch("merge-out"));
    assert_input_error(&output, &format!("merge: {} and {} both hold shard 1/2: give each shard once", second.display(), second.display()));
    let merged = scratch("merge-out");
    assert!(merge(&[&second, &first], &merged).status.success());
    assert_eq!(std::fs::read_to_string(merged.join("outcomes.csv")).unwrap().lines().count(), 25, "24 samples and the header");
}

/// A folder of fake Slurm commands, bash scripts that answer as the real ones would: `sbatch`
/// gives job ids 1001, 1002, …; `sacct` prints `sacct.out` (and records its arguments) or, with
/// `sacct.fail`, prints that to stderr and exits 1 as a cluster without accounting does; there
/// is no `squeue` unless `squeue.out` is given (the test writes it).
fn fake_slurm(name: &str) -> PathBuf {
    let bin = scratch(name);
    std::fs::create_dir_all(&bin).unwrap();
    let scripts = [
        ("sbatch", "[ \"$1\" = --version ] && { echo 'slurm 24.11.5'; exit 0; }\nn=$(( $(<\"$dir/sbatch.count\") + 1 )) 2>/dev/null || n=1001\necho \"$n\" > \"$dir/sbatch.count\"\necho \"$n\"\n"),
        ("sacct", "echo \"$*\" >> \"$dir/sacct.args\"\nif [ -e \"$dir/sacct.fail\" ]; then echo \"$(<\"$dir/sacct.fail\")\" >&2; exit 1; fi\necho -n \"$(<\"$dir/sacct.out\")\"\n"),
        ("squeue", "[ -e \"$dir/squeue.out\" ] || { echo 'squeue: error: Unable to contact slurm controller (connect failure)' >&2; exit 1; }\necho -n \"$(<\"$dir/squeue.out\")\"\n"),
    ];
    for (tool, body) in scripts {
        let path = bin.join(tool);
        std::fs::write(&path, format!("#!/bin/bash\ndir='{}'\n{body}", bin.display())).unwrap();
        std::fs::set_permissions(&path, std::os::unix::fs::PermissionsExt::from_mode(0o755)).unwrap();
    }
    std::fs::write(bin.join("sbatch.count"), "1000").unwrap();
    bin
}

#[test]
fn status_reads_sacct_for_failed_running_and_completed_tasks_and_survives_its_failure() {
    // No live cluster keeps accounting (tests/slurm/start.sh has no slurmdbd), so sacct's
    // output is faked: the same lines `sacct --noheader --parsable2 --allocations` prints.
    let bin = fake_slurm("fake-bin");
    let study = scratch("sacct-study");
    let skyfleet = |args: &[&str]| {
        let mut command = Command::new(SKYFLEET);
        command.env("PATH", &bin).args(args);
        command
    };
    let stdout = succeed(skyfleet(&["slurm", "submit", &scene("glide_drag_mc"), "--shards", "4", "--samples", "8", "--seed", "5", "--out", study.to_str().unwrap()]));
    assert!(stdout.contains("submitted array job 1001: shards 0-3 of 4 (") && stdout.contains("submitted merge job 1002 after array job 1001 (afterok)"), "{stdout}");
    // Shard 2's task completed and left its shard; shard 3's completed and left none.
    succeed(Command::new(SKYFLEET).args(["montecarlo", &scene("glide_drag_mc"), "--samples", "8", "--seed", "5", "--shard", "2/4", "--no-plots", "--quiet", "--out"]).arg(study.join("shards/shard-2")));
    std::fs::write(study.join("slurm/logs/shard-0.job-1001.log"), "flying\nerror: recording: cannot create /scratch/x: No space left on device\n").unwrap();
    std::fs::write(bin.join("sacct.out"), "1001_0|FAILED\n1001_0.batch|FAILED\n1001_1|RUNNING\n1001_2|COMPLETED\n1001_3|CANCELLED by 0\n1002|PENDING\n").unwrap();
    let status = succeed(skyfleet(&["slurm", "status", study.to_str().unwrap()]));
    let log0 = study.join("slurm/logs/shard-0.job-1001.log");
    let expected = [
        format!("shard 0     failed   samples 0..2: job 1001_0 FAILED, no complete shard; {}: \"error: recording: cannot create /scratch/x: No space left on device\"\n", log0.display()),
        "shard 1     running  samples 2..4: job 1001_1 RUNNING\n".to_string(),
        "shard 2     done     samples 4..6: 2 samples\n".to_string(),
        "shard 3     failed   samples 6..8: job 1001_3 CANCELLED, no complete shard\n".to_string(),
        "merge       not yet  job 1002 PENDING\n1 done, 1 running, 2 failed, 0 missing of 4 shards\n".to_string(),
    ];
    for line in &expected {
        assert!(status.contains(line.as_str()), "{line} in\n{status}");
    }
    assert!(!status.contains("neither squeue nor sacct"), "{status}");
    assert_eq!(std::fs::read_to_string(bin.join("sacct.args")).unwrap(), "--noheader --parsable2 --allocations --format=JobID,State --jobs=1001,1002\n");
    let report: serde_json::Value = serde_json::from_str(&succeed(skyfleet(&["slurm", "status", study.to_str().unwrap(), "--json"]))).unwrap();
    let states: Vec<(&str, &str)> = report["shards"].as_array().unwrap().iter().map(|s| (s["state"].as_str().unwrap(), s["scheduler_state"].as_str().unwrap())).collect();
    assert_eq!(states, [("failed", "FAILED"), ("running", "RUNNING"), ("done", "COMPLETED"), ("failed", "CANCELLED")]);
    assert_eq!((report["merge_state"].as_str(), report["scheduler"].as_bool()), (Some("PENDING"), Some(true)));

    // squeue's answer (the controller's, newer) wins over sacct's.
    std::fs::write(bin.join("squeue.out"), "1001_1|COMPLETING\n").unwrap();
    let status = succeed(skyfleet(&["slurm", "status", study.to_str().unwrap()]));
    assert!(status.contains("shard 1     running  samples 2..4: job 1001_1 COMPLETING\n") && status.contains("shard 0     failed   samples 0..2: job 1001_0 FAILED"), "{status}");
    std::fs::remove_file(bin.join("squeue.out")).unwrap();

    // sacct exits non-zero (no accounting) and squeue cannot answer: the folders and logs
    // alone, said so; a task that left a log without a shard is failed, the others missing.
    std::fs::write(bin.join("sacct.fail"), "sacct: error: Slurm accounting storage is disabled").unwrap();
    let output = skyfleet(&["slurm", "status", study.to_str().unwrap()]).output().unwrap();
    let status = text(&output.stdout);
    assert_eq!((output.status.code(), text(&output.stderr)), (Some(0), String::new()), "{status}");
    let expected = [
        format!("shard 0     failed   samples 0..2: no complete shard, and no squeue or sacct to tell whether job 1001_0 still runs; {}: \"error: recording: cannot create /scratch/x: No space left on device\"\n", log0.display()),
        "shard 1     missing  samples 2..4: job 1001_1 has not started (no squeue or sacct to ask)\n".to_string(),
        "shard 2     done     samples 4..6: 2 samples\n".to_string(),
        "merge       not yet  job 1002\n1 done, 0 running, 1 failed, 2 missing of 4 shards\n(neither squeue nor sacct answered: states from the shard folders and logs alone)\n".to_string(),
    ];
    for line in &expected {
        assert!(status.contains(line.as_str()), "{line} in\n{status}");
    }
    // sacct fails but squeue answers: squeue's states, no warning.
    std::fs::write(bin.join("squeue.out"), "1001_0|FAILED\n1001_1|RUNNING\n1001_3|PENDING\n1002|PENDING\n").unwrap();
    let status = succeed(skyfleet(&["slurm", "status", study.to_str().unwrap()]));
    assert!(status.contains("shard 3     running  samples 6..8: job 1001_3 PENDING\n") && !status.contains("neither squeue nor sacct"), "{status}");
}
