//! The job scripts `skyfleet slurm submit` writes: plain `sbatch` scripts a Slurm user can
//! read, edit and submit by hand. Paths are absolute (the tasks run on other nodes) and
//! quoted for the shell; `#SBATCH` lines carry only paths checked to need no quoting.

use super::layout::{Layout, StudyRecord};
use super::scheduler::array_list;

/// The array job flying `shards` of the study, each task one shard. The first submission
/// (shards 0..K) lets each task find its shard from Slurm's array variables; a resubmission
/// of some shards names each task's shard, since its array does not start at shard 0 or has
/// gaps.
pub fn array_job(record: &StudyRecord, layout: &Layout, shards: &[u64]) -> String {
    let every = shards.len() as u64 == record.shards && shards.iter().enumerate().all(|(k, &s)| s == k as u64);
    let mut text = header(record, "one array task per shard");
    text += &format!("#SBATCH --job-name={}\n", job_name(record, ""));
    text += &format!("#SBATCH --array={}\n", array_list(shards));
    text += &format!("#SBATCH --output={}/shard-%a.job-%A.log\n", layout.logs().display());
    if let Some(threads) = record.threads {
        text += &format!("#SBATCH --cpus-per-task={threads}\n");
    }
    text += &options(record);
    let shard_option = if every {
        text += "#\n# Each task flies shard SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN of SLURM_ARRAY_TASK_COUNT\n";
        String::new()
    } else {
        text += &format!("#\n# Each task flies shard SLURM_ARRAY_TASK_ID of {} (this array is not the whole 0-{}).\n", record.shards, record.shards - 1);
        format!(" --shard \"$SLURM_ARRAY_TASK_ID/{}\"", record.shards)
    };
    text += "# (on SLURM_CPUS_PER_TASK threads when set) into a hidden folder beside its shard folder,\n";
    text += "# renamed to shards/shard-$SLURM_ARRAY_TASK_ID only once complete.\n";
    text += &variables(record, layout);
    text += &format!(
        "exec \"$skyfleet\" montecarlo {} --samples {} --seed {}{shard_option} --no-plots --out \"$out/shards/shard-$SLURM_ARRAY_TASK_ID\"\n",
        quote(&record.scene.display().to_string()),
        record.samples,
        record.seed
    );
    text
}

/// The merge job, submitted with `--dependency=afterok:` on the array: the shards combined
/// into the study's folder, the files one `skyfleet montecarlo` run writes.
pub fn merge_job(record: &StudyRecord, layout: &Layout) -> String {
    let mut text = header(record, "the merge, after the array (sbatch --dependency=afterok:ARRAY_JOB)");
    text += &format!("#SBATCH --job-name={}\n", job_name(record, "-merge"));
    text += &format!("#SBATCH --output={}/merge.job-%j.log\n", layout.logs().display());
    text += &options(record);
    text += "#\n# Writes outcomes.csv, summary.json, fan.json, plots/ and watch.mcap beside shards/, as\n";
    text += "# one `skyfleet montecarlo` of the whole study would; refuses missing or foreign shards.\n";
    text += &variables(record, layout);
    text += "exec \"$skyfleet\" merge \"$out\"/shards/shard-* --out \"$out\"\n";
    text
}

fn header(record: &StudyRecord, what: &str) -> String {
    format!(
        "#!/bin/bash\n# A skyfleet Monte Carlo study on Slurm, written by `skyfleet slurm submit`: {what}.\n# {}, {} samples, seed {}, {} shards (study {}).\n",
        record.scene.display(),
        record.samples,
        record.seed,
        record.shards,
        record.study
    )
}

fn options(record: &StudyRecord) -> String {
    record.sbatch_options.iter().map(|option| format!("#SBATCH {option}\n")).collect()
}

fn variables(record: &StudyRecord, layout: &Layout) -> String {
    format!("skyfleet={}\nout={}\n", quote(&record.skyfleet.display().to_string()), quote(&layout.out.display().to_string()))
}

/// `skyfleet-SCENE_STEM` + `suffix`, in characters any scheduler and shell take.
fn job_name(record: &StudyRecord, suffix: &str) -> String {
    let stem = record.scene.file_stem().map_or_else(|| "study".into(), |s| s.to_string_lossy().into_owned());
    let stem: String = stem.chars().map(|c| if c.is_ascii_alphanumeric() || "-_.".contains(c) { c } else { '_' }).collect();
    format!("skyfleet-{stem}{suffix}")
}

/// `text` in single quotes for the shell (a `'` inside as `'\''`).
pub fn quote(text: &str) -> String {
    format!("'{}'", text.replace('\'', r"'\''"))
}

/// The commands that submit the scripts (what `--dry-run` tells a user to run).
pub fn submit_commands(array: &std::path::Path, merge: &std::path::Path) -> String {
    format!(
        "array=$(sbatch --parsable {})\nsbatch --parsable --dependency=afterok:${{array%%;*}} {}\n",
        quote(&array.display().to_string()),
        quote(&merge.display().to_string())
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    fn record() -> StudyRecord {
        StudyRecord {
            study: "0123456789abcdef".into(),
            scene: PathBuf::from("/home/a/it's/turn_mc.toml"),
            samples: 24,
            seed: 7,
            shards: 4,
            threads: Some(2),
            skyfleet: PathBuf::from("/opt/skyfleet/bin/skyfleet"),
            sbatch_options: vec!["--partition=short".into(), "--time=00:30:00".into()],
            submissions: Vec::new(),
        }
    }

    #[test]
    fn the_first_array_finds_shards_from_slurm_and_a_resubmission_names_them() {
        let layout = Layout { out: PathBuf::from("/scratch/a/turn") };
        let first = array_job(&record(), &layout, &[0, 1, 2, 3]);
        let expected = "\
#!/bin/bash
# A skyfleet Monte Carlo study on Slurm, written by `skyfleet slurm submit`: one array task per shard.
# /home/a/it's/turn_mc.toml, 24 samples, seed 7, 4 shards (study 0123456789abcdef).
#SBATCH --job-name=skyfleet-turn_mc
#SBATCH --array=0-3
#SBATCH --output=/scratch/a/turn/slurm/logs/shard-%a.job-%A.log
#SBATCH --cpus-per-task=2
#SBATCH --partition=short
#SBATCH --time=00:30:00
#
# Each task flies shard SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN of SLURM_ARRAY_TASK_COUNT
# (on SLURM_CPUS_PER_TASK threads when set) into a hidden folder beside its shard folder,
# renamed to shards/shard-$SLURM_ARRAY_TASK_ID only once complete.
skyfleet='/opt/skyfleet/bin/skyfleet'
out='/scratch/a/turn'
exec \"$skyfleet\" montecarlo '/home/a/it'\\''s/turn_mc.toml' --samples 24 --seed 7 --no-plots --out \"$out/shards/shard-$SLURM_ARRAY_TASK_ID\"
";
        assert_eq!(first, expected);
        let again = array_job(&record(), &layout, &[1, 3]);
        assert!(again.contains("#SBATCH --array=1,3\n"), "{again}");
        assert!(again.contains(" --shard \"$SLURM_ARRAY_TASK_ID/4\" --no-plots "), "{again}");
        // Shards 0 and 1 of 4 are contiguous from 0, but not the whole array: named too.
        assert!(array_job(&record(), &layout, &[0, 1]).contains("--shard \"$SLURM_ARRAY_TASK_ID/4\""));
    }

    #[test]
    fn the_merge_job_merges_every_shard_folder_into_the_study_folder() {
        let layout = Layout { out: PathBuf::from("/scratch/a/turn") };
        let merge = merge_job(&record(), &layout);
        assert!(merge.starts_with("#!/bin/bash\n"));
        assert!(merge.contains("#SBATCH --job-name=skyfleet-turn_mc-merge\n#SBATCH --output=/scratch/a/turn/slurm/logs/merge.job-%j.log\n#SBATCH --partition=short\n"), "{merge}");
        assert!(!merge.contains("cpus-per-task"), "{merge}");
        assert!(merge.ends_with("exec \"$skyfleet\" merge \"$out\"/shards/shard-* --out \"$out\"\n"), "{merge}");
    }
}
