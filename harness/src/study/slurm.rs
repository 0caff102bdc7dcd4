//! Slurm job arrays for a study: one array task per shard, each writing its results into its
//! own folder, and a merge job that runs after every task succeeded (`--dependency=afterok`).
//! Time and memory requests are estimated from the scene sizes ([`estimate`]); [`write_scripts`]
//! writes the scripts and [`submit`] submits them (`icepic study --emit-slurm DIR --submit`).

use std::fmt::Write as _;
use std::path::Path;

use icepic_solver::Scene;

use super::plan::{PlannedScene, Shard};

/// Wall seconds per velocity node and time step on one core of this project's machine,
/// measured on the base case: 20 m cells, 8 particles per cell, dt = 2 s (1716 nodes x 150
/// steps in ~20 s) and 10 m cells, 10 particles per cell (6681 nodes x 150 steps in ~97 s).
pub const SECONDS_PER_NODE_STEP: f64 = 1.0e-4;

/// Estimated wall seconds of one scene on one core.
pub fn scene_seconds(scene: &Scene) -> f64 {
    let (nx, ny) = scene.cells();
    let nodes = ((nx + 1) * (ny + 1)) as f64;
    // Particles add to the cost beside the grid; 8-10 per cell is what the constant was measured
    // with, so scale above that.
    let particle_factor = (scene.ice.particles_per_cell / 10.0).max(1.0).sqrt();
    SECONDS_PER_NODE_STEP * nodes * scene.steps() as f64 * particle_factor
}

/// Estimated resident memory of one scene (bytes): particles (7 f64 each), the per-step force and
/// diagnostics history, the grid fields and the banded factorization of the 2-component system
/// (bandwidth about 2 (ny + 2)), plus the program itself.
pub fn scene_bytes(scene: &Scene) -> f64 {
    let (nx, ny) = scene.cells();
    let nodes = ((nx + 1) * (ny + 1)) as f64;
    let particles = scene.ice.particles_per_cell * (nx * ny) as f64;
    let band = 2.0 * (ny as f64 + 2.0);
    let history = scene.steps() as f64 * 1000.0;
    64e6 + particles * 7.0 * 8.0 + history + nodes * 40.0 * 8.0 + 2.0 * nodes * 2.0 * band * 8.0
}

/// The requests of one array task: the shard's scenes run `cpus` at a time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    pub seconds: f64,
    pub time_limit_minutes: u64,
    pub memory_mb: u64,
}

/// Time limit: three times the estimated wall time of the busiest shard (the scenes of a shard
/// share its `cpus` cores), plus 5 minutes for start-up; memory: `cpus` scenes at once, the
/// largest of them, plus a quarter.
pub fn estimate(plan: &[PlannedScene], shards: usize, cpus: usize) -> Estimate {
    let cpus = cpus.max(1);
    let mut worst: f64 = 0.0;
    for k in 0..shards {
        let mine = Shard { index: k, count: shards }.select(plan);
        let total: f64 = mine.iter().map(|p| scene_seconds(&p.scene)).sum();
        let longest = mine.iter().map(|p| scene_seconds(&p.scene)).fold(0.0, f64::max);
        worst = worst.max((total / cpus as f64).max(longest));
    }
    let biggest = plan.iter().map(|p| scene_bytes(&p.scene)).fold(0.0, f64::max);
    Estimate {
        seconds: worst,
        time_limit_minutes: ((3.0 * worst) / 60.0).ceil() as u64 + 5,
        memory_mb: ((1.25 * biggest * cpus as f64) / 1e6).ceil() as u64,
    }
}

fn hms(minutes: u64) -> String {
    format!("{:02}:{:02}:00", minutes / 60, minutes % 60)
}

/// Quote a word for a POSIX shell.
pub fn sh_quote(s: &str) -> String {
    if !s.is_empty() && s.chars().all(|c| c.is_ascii_alphanumeric() || "-_./=:,+@%".contains(c)) {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', "'\\''"))
    }
}

/// What goes into the scripts.
pub struct SlurmJob<'a> {
    /// The icepic binary (absolute path).
    pub icepic: &'a Path,
    /// The study's arguments (design, shapes, axes, resolution, overrides), without --shard/--out.
    pub study_args: &'a [String],
    pub shards: usize,
    pub cpus_per_task: usize,
    /// The job folder: `results/shard-K` per task, `merged/`, `logs/`.
    pub dir: &'a Path,
    pub estimate: Estimate,
    /// Extra `#SBATCH` lines (e.g. `--partition=debug`), without the prefix.
    pub sbatch_options: &'a [String],
}

/// `study.sbatch`: the array; task K runs shard K/N into results/shard-K.
pub fn array_script(j: &SlurmJob) -> String {
    let dir = j.dir.display().to_string();
    let mut s = String::new();
    let _ = writeln!(s, "#!/bin/bash");
    let _ = writeln!(s, "# icepic study as a Slurm job array: task K runs shard K/{} of the study.", j.shards);
    let _ = writeln!(s, "# Resubmit one failed task alone with: sbatch --array=K {}/study.sbatch", dir);
    let _ = writeln!(s, "#SBATCH --job-name=icepic-study");
    let _ = writeln!(s, "#SBATCH --array=0-{}", j.shards - 1);
    let _ = writeln!(s, "#SBATCH --ntasks=1");
    let _ = writeln!(s, "#SBATCH --cpus-per-task={}", j.cpus_per_task);
    let _ = writeln!(
        s,
        "#SBATCH --time={}  # 3 x the estimated {:.0} s of the busiest shard + 5 min",
        hms(j.estimate.time_limit_minutes),
        j.estimate.seconds
    );
    let _ = writeln!(s, "#SBATCH --mem={}M  # the largest scene x cpus, + 25 %", j.estimate.memory_mb);
    let _ = writeln!(s, "#SBATCH --output={dir}/logs/study-%A_%a.out");
    for o in j.sbatch_options {
        let _ = writeln!(s, "#SBATCH {o}");
    }
    let _ = writeln!(s, "set -euo pipefail");
    let _ = writeln!(s, "K=\"${{SLURM_ARRAY_TASK_ID:?this script runs as a Slurm array task}}\"");
    let args: Vec<String> = j.study_args.iter().map(|a| sh_quote(a)).collect();
    let _ = writeln!(
        s,
        "exec {} study {} --shard \"$K/{}\" --threads \"${{SLURM_CPUS_PER_TASK:-1}}\" --out {}/results/shard-\"$K\"",
        sh_quote(&j.icepic.display().to_string()),
        args.join(" "),
        j.shards,
        sh_quote(&dir)
    );
    s
}

/// `merge.sbatch`: collects every finished shard into merged/ and prints the report.
pub fn merge_script(j: &SlurmJob) -> String {
    let dir = j.dir.display().to_string();
    let mut s = String::new();
    let _ = writeln!(s, "#!/bin/bash");
    let _ = writeln!(s, "# Merge the shards of the icepic study array (submitted with --dependency=afterok).");
    let _ = writeln!(s, "#SBATCH --job-name=icepic-merge");
    let _ = writeln!(s, "#SBATCH --ntasks=1");
    let _ = writeln!(s, "#SBATCH --cpus-per-task=1");
    let _ = writeln!(s, "#SBATCH --time=00:10:00");
    let _ = writeln!(s, "#SBATCH --mem=512M");
    let _ = writeln!(s, "#SBATCH --output={dir}/logs/merge-%j.out");
    for o in j.sbatch_options {
        let _ = writeln!(s, "#SBATCH {o}");
    }
    let _ = writeln!(s, "set -euo pipefail");
    let _ = writeln!(
        s,
        "exec {} study merge {}/results --out {}/merged",
        sh_quote(&j.icepic.display().to_string()),
        sh_quote(&dir),
        sh_quote(&dir)
    );
    s
}

/// `submit.sh`: submits the array, then the merge after it; prints both job ids.
pub fn submit_script(j: &SlurmJob) -> String {
    let dir = sh_quote(&j.dir.display().to_string());
    format!(
        "#!/bin/bash\n# Submit the icepic study array and its merge job; prints the two job ids.\nset -euo pipefail\n\
         array=$(sbatch --parsable {dir}/study.sbatch)\narray=${{array%%;*}}\n\
         merge=$(sbatch --parsable --dependency=afterok:\"$array\" {dir}/merge.sbatch)\nmerge=${{merge%%;*}}\n\
         echo \"array job $array (shards 0-{last}), merge job $merge\"\n",
        last = j.shards - 1
    )
}

/// Write the three scripts and the folders into `j.dir`.
pub fn write_scripts(j: &SlurmJob) -> std::io::Result<()> {
    use std::os::unix::fs::PermissionsExt;
    std::fs::create_dir_all(j.dir.join("logs"))?;
    std::fs::create_dir_all(j.dir.join("results"))?;
    for (name, text) in
        [("study.sbatch", array_script(j)), ("merge.sbatch", merge_script(j)), ("submit.sh", submit_script(j))]
    {
        let p = j.dir.join(name);
        crate::files::write_atomic(&p, text.as_bytes()).map_err(|e| std::io::Error::other(e.to_string()))?;
        std::fs::set_permissions(&p, std::fs::Permissions::from_mode(0o755))?;
    }
    Ok(())
}

/// The job ids of a submitted study.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Submitted {
    pub array: String,
    pub merge: String,
}

/// Why a submission by `sbatch` failed.
#[derive(Debug, thiserror::Error)]
pub enum SubmitError {
    #[error("sbatch: {0}")]
    Spawn(#[source] std::io::Error),
    #[error("sbatch {script}: {stderr}")]
    Refused { script: &'static str, stderr: String },
    /// The merge job failed to submit after the array was queued.
    #[error("{source} (the array job {array} was submitted)")]
    Merge { source: Box<SubmitError>, array: String },
}

/// Submit the scripts [`write_scripts`] wrote into `dir`, as `submit.sh` does: the array
/// (`study.sbatch`), then the merge (`merge.sbatch`) with `--dependency=afterok:ARRAY`, each by
/// `sbatch --parsable`. The error says which submission failed and, for the merge, that the
/// array is already queued.
pub fn submit(dir: &Path) -> Result<Submitted, SubmitError> {
    let sbatch = |extra: &[String], script: &'static str| -> Result<String, SubmitError> {
        let out = std::process::Command::new("sbatch")
            .arg("--parsable")
            .args(extra)
            .arg(dir.join(script))
            .output()
            .map_err(SubmitError::Spawn)?;
        if !out.status.success() {
            return Err(SubmitError::Refused {
                script,
                stderr: String::from_utf8_lossy(&out.stderr).trim().to_string(),
            });
        }
        // --parsable prints "jobid" or "jobid;cluster".
        let id = String::from_utf8_lossy(&out.stdout).trim().to_string();
        Ok(id.split(';').next().unwrap_or("").to_string())
    };
    let array = sbatch(&[], "study.sbatch")?;
    let merge = sbatch(&[format!("--dependency=afterok:{array}")], "merge.sbatch")
        .map_err(|e| SubmitError::Merge { source: Box::new(e), array: array.clone() })?;
    Ok(Submitted { array, merge })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::plan::{plan, StudySpec};

    #[test]
    fn array_script_has_one_task_per_shard_and_reads_the_task_id() {
        let p = plan(&StudySpec::default()).unwrap();
        let est = estimate(&p, 4, 2);
        let j = SlurmJob {
            icepic: Path::new("/opt/icepic"),
            study_args: &["--resolution".into(), "study".into()],
            shards: 4,
            cpus_per_task: 2,
            dir: Path::new("/tmp/job"),
            estimate: est,
            sbatch_options: &[],
        };
        let a = array_script(&j);
        assert!(a.contains("#SBATCH --array=0-3\n"));
        assert!(a.contains("SLURM_ARRAY_TASK_ID"));
        assert!(a.contains("--shard \"$K/4\""));
        assert!(submit_script(&j).contains("--dependency=afterok:"));
        assert!(est.time_limit_minutes >= 5 && est.memory_mb >= 64);
    }
}
