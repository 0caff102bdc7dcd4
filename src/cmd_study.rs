//! `icepic study`: the paper's parametric study (section 4). Runs the scenes of a design in
//! parallel (one scene per thread), one result file per scene in --out (resumable), optionally
//! one shard of them; `icepic study merge` collects shard folders; `--emit-slurm`/`--submit`
//! prepare and submit a Slurm job array.

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

use icepic_harness::study::merge::{self, ShardRecord, SHARD_KIND};
use icepic_harness::study::plan::{self, Axis, Design, Resolution, Shard, StudySpec};
use icepic_harness::study::run::{self, Event, Outcome, PlanEntry, SceneResult};
use icepic_harness::study::{report, slurm, StudyReport};
use icepic_solver::scene::Shape;

#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct StudyArgs {
    #[command(subcommand)]
    pub command: Option<StudyCommand>,
    #[command(flatten)]
    pub run: RunStudyArgs,
}

#[derive(clap::Subcommand)]
pub enum StudyCommand {
    /// Collect the result files of shard folders (and sub-folders), print the report, and with
    /// --out write the merged results and report.json there. Exit 1 if any scene is missing.
    Merge {
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print the report as JSON.
        #[arg(long)]
        json: bool,
    },
}

#[derive(clap::Args)]
pub struct RunStudyArgs {
    /// one-at-a-time (default: the base case and one parameter changed at a time, per shape) or
    /// full (the Cartesian product).
    #[arg(long, default_value = "one-at-a-time", value_parser = Design::parse)]
    pub design: Design,
    /// Only these shapes (repeatable): square, octagon, circle, diamond, rotated_square.
    #[arg(long = "shape", value_parser = parse_shape)]
    pub shapes: Vec<Shape>,
    /// Only these axes (repeatable): h, phi, v. The base case is always included.
    #[arg(long = "vary", value_parser = Axis::parse)]
    pub axes: Vec<Axis>,
    /// study (default: 20 m cells, 8 particles per cell, dt = 2 s, 300 s), paper (10 m, 30, 1 s)
    /// or tiny (20 m, 4, 2 s, 40 s; for tests).
    #[arg(long, default_value = "study", value_parser = Resolution::parse)]
    pub resolution: Resolution,
    /// Time step of each scene from the drift's Courant number C, dt = min(C dx / V, --max-dt),
    /// in place of the resolution's dt (0.1 keeps the peaks within 1 % of dt = 1 s; see the
    /// book's Validation: the parametric study).
    #[arg(long, value_name = "C", allow_hyphen_values = true)]
    pub courant: Option<f64>,
    /// With --courant: the largest step (s).
    #[arg(long, value_name = "S", default_value_t = 5.0, requires = "courant", allow_hyphen_values = true)]
    pub max_dt: f64,
    /// Override a key in every scene (repeatable), e.g. --set time.duration=200.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Folder of the result files (one JSON per scene); finished scenes there are skipped.
    #[arg(long, default_value = "study-results")]
    pub out: PathBuf,
    /// Scenes run at once (default: one per core).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Run only shard K of N (0-based): the scenes at plan positions i with i mod N = K.
    #[arg(long, value_parser = Shard::parse)]
    pub shard: Option<Shard>,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
    /// Print the plan (one line per scene, with its key and shard) and exit.
    #[arg(long)]
    pub list: bool,
    /// Write a Slurm job array (study.sbatch, merge.sbatch, submit.sh) into this folder and exit.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["shard", "list"])]
    pub emit_slurm: Option<PathBuf>,
    /// With --emit-slurm: submit the array and the merge job with sbatch and print the job ids.
    #[arg(long, requires = "emit_slurm")]
    pub submit: bool,
    /// With --emit-slurm: number of array tasks (shards).
    #[arg(long, default_value_t = 4, requires = "emit_slurm")]
    pub shards: usize,
    /// With --emit-slurm: cores per array task.
    #[arg(long, default_value_t = 1, requires = "emit_slurm")]
    pub cpus_per_task: usize,
    /// With --emit-slurm: an extra #SBATCH option for both scripts (repeatable), e.g. --partition=debug.
    #[arg(long = "sbatch-option", requires = "emit_slurm", allow_hyphen_values = true)]
    pub sbatch_options: Vec<String>,
}

/// A `--shape` that is not one of the structure shapes.
#[derive(Debug, thiserror::Error)]
#[error("unknown shape '{0}': expected square, octagon, circle, diamond or rotated_square")]
pub struct UnknownShape(String);

fn parse_shape(s: &str) -> Result<Shape, UnknownShape> {
    Shape::ALL.iter().copied().find(|x| x.name() == s).ok_or_else(|| UnknownShape(s.to_string()))
}

/// Why the study's scenes could not be planned (exit code 2).
#[derive(Debug, thiserror::Error)]
enum SpecError {
    #[error(transparent)]
    Option(#[from] plan::PlanError),
    #[error(transparent)]
    Scene(#[from] icepic_solver::SceneError),
}

impl RunStudyArgs {
    fn spec(&self) -> Result<StudySpec, plan::PlanError> {
        let d = StudySpec::default();
        let resolution = match self.courant {
            Some(c) => self.resolution.with_courant(c, self.max_dt)?,
            None => self.resolution,
        };
        Ok(StudySpec {
            design: self.design,
            shapes: if self.shapes.is_empty() { d.shapes } else { self.shapes.clone() },
            axes: if self.axes.is_empty() { d.axes } else { self.axes.clone() },
            resolution,
            overrides: self.set.clone(),
        })
    }

    /// The arguments that select the study (for the Slurm scripts).
    fn study_args(&self) -> Vec<String> {
        let mut a =
            vec!["--design".into(), self.design.name().into(), "--resolution".into(), self.resolution.name.into()];
        if let Some(c) = self.courant {
            a.extend(["--courant".into(), c.to_string(), "--max-dt".into(), self.max_dt.to_string()]);
        }
        for s in &self.shapes {
            a.extend(["--shape".into(), s.name().into()]);
        }
        for x in &self.axes {
            a.extend(["--vary".into(), x.name().into()]);
        }
        for s in &self.set {
            a.extend(["--set".into(), s.clone()]);
        }
        a
    }
}

pub fn main(args: StudyArgs) -> i32 {
    match args.command {
        Some(StudyCommand::Merge { dirs, out, json }) => merge_main(&dirs, out.as_deref(), json),
        None => run_main(&args.run),
    }
}

fn run_main(a: &RunStudyArgs) -> i32 {
    let planned = a.spec().map_err(SpecError::from).and_then(|spec| Ok((plan::plan(&spec)?, spec)));
    let (plan, spec) = match planned {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: {e}");
            return 2;
        }
    };
    if let Some(dir) = &a.emit_slurm {
        return emit_slurm(a, &plan, dir);
    }
    let shard = a.shard.unwrap_or(Shard::ALL);
    if a.list {
        for (i, p) in plan.iter().enumerate() {
            println!("{i:>4}  shard {:>3}  {}  {}", i % shard.count, p.key, p.point);
        }
        return 0;
    }
    let design = spec.design.name();
    let res = spec.resolution.describe();
    let plan_file = run::plan_file(&plan, design, &res, &spec.overrides);
    if let Err(e) = std::fs::create_dir_all(&a.out).and_then(|_| run::write_json(&a.out.join("plan.json"), &plan_file))
    {
        eprintln!("error: {}: {e}", a.out.display());
        return 1;
    }
    let threads = if a.threads == 0 { std::thread::available_parallelism().map_or(1, |n| n.get()) } else { a.threads };
    let mine = shard.select(&plan).len();
    eprintln!(
        "study: {} design, {} scenes ({} in shard {shard}), resolution {res}, {threads} threads, results in {}",
        design,
        plan.len(),
        mine,
        a.out.display()
    );
    let bar = Mutex::new(None::<indicatif::ProgressBar>);
    let terminal = std::io::IsTerminal::is_terminal(&std::io::stderr());
    let finished = Mutex::new(0usize);
    let clock = Instant::now();
    let outcome = run::run_plan(&plan, shard, &a.out, threads, |ev| match ev {
        Event::Start { total, done } => {
            if done > 0 {
                eprintln!("study: {done} of {total} scenes already done in {}, skipped", a.out.display());
            }
            if terminal {
                let b = indicatif::ProgressBar::new((total - done) as u64);
                b.set_style(
                    indicatif::ProgressStyle::with_template(
                        "{elapsed_precise} [{bar:40}] scene {pos}/{len} eta {eta}  {msg}",
                    )
                    .expect("valid template"),
                );
                b.enable_steady_tick(std::time::Duration::from_secs(1));
                *bar.lock().unwrap() = Some(b);
            }
        }
        Event::Finished { scene, result } => {
            let mut n = finished.lock().unwrap();
            *n += 1;
            let line = format!(
                "study: [{}] {}: peak {:.3} MN in {:.1} s{}",
                *n,
                scene.point,
                result.peak_fx_newtons / 1e6,
                result.wall_seconds,
                result.error.as_ref().map_or(String::new(), |e| format!(" (failed: {e})"))
            );
            match bar.lock().unwrap().as_ref() {
                Some(b) => {
                    b.set_message(scene.point.to_string());
                    b.inc(1);
                    b.println(line);
                }
                None => eprintln!("{line}"),
            }
        }
    });
    if let Some(b) = bar.lock().unwrap().take() {
        b.finish_and_clear();
    }
    let wall = clock.elapsed().as_secs_f64();
    let results = match outcome {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return 1;
        }
    };
    let ran = results.iter().filter(|(_, o)| *o == Outcome::Ran).count();
    let scene_seconds: f64 = results.iter().filter(|(_, o)| *o == Outcome::Ran).map(|(r, _)| r.wall_seconds).sum();
    let record = ShardRecord {
        kind: SHARD_KIND.into(),
        shard,
        scenes: results.len(),
        ran,
        skipped: results.len() - ran,
        wall_seconds: wall,
        scene_seconds,
        threads,
        host: hostname(),
    };
    if let Err(e) = run::write_json(&a.out.join(merge::shard_file_name(shard)), &record) {
        eprintln!("error: {e}");
        return 1;
    }
    let timing = format!(
        "study: shard {shard}: {} scenes ({ran} run, {} skipped) in {:.1} s wall, {:.1} s of scene runs, {threads} threads",
        results.len(),
        results.len() - ran,
        wall,
        scene_seconds
    );
    eprintln!("{timing}");
    let results: Vec<SceneResult> = results.into_iter().map(|(r, _)| r).collect();
    if shard != Shard::ALL {
        // A shard's fits would be partial: list its results; `icepic study merge` reports.
        let entries: Vec<PlanEntry> = shard.select(&plan_file.scenes);
        let rep = report(&results, &entries, design, &res);
        if a.json {
            println!("{}", serde_json::to_string_pretty(&rep).expect("report serializes"));
        } else {
            println!("shard {shard} of the study (merge the shard folders for the fits):");
            print!("{}", rep.render().lines().take(4 + results.len()).collect::<Vec<_>>().join("\n"));
            println!();
        }
        return 0;
    }
    let rep = report(&results, &plan_file.scenes, design, &res);
    finish(&rep, Some(&a.out), a.json, Some(&timing))
}

/// Print the report, write report.json; exit 1 if scenes are missing.
fn finish(rep: &StudyReport, out: Option<&Path>, json: bool, timing: Option<&str>) -> i32 {
    if let Some(dir) = out {
        // report.json is the study's own record; study.json is what `icepic report --study` reads.
        let written = run::write_json(&dir.join("report.json"), rep).and_then(|()| {
            run::write_json(&dir.join("study.json"), &icepic_harness::study::study_file::StudyFile::of(rep))
        });
        if let Err(e) = written {
            eprintln!("error: {e}");
            return 1;
        }
    }
    if json {
        println!("{}", serde_json::to_string_pretty(rep).expect("report serializes"));
    } else {
        print!("{}", rep.render());
        if let Some(t) = timing {
            println!("\n{}", t.trim_start_matches("study: "));
        }
    }
    i32::from(!rep.missing.is_empty())
}

fn merge_main(dirs: &[PathBuf], out: Option<&Path>, json: bool) -> i32 {
    let c = match merge::collect(dirs) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("error: {e}");
            return 2;
        }
    };
    let Some(plan) = c.plan.clone() else {
        eprintln!("error: no plan.json under {}: not a study folder", display(dirs));
        return 2;
    };
    let results: Vec<SceneResult> = c.results.values().cloned().collect();
    eprintln!(
        "merge: {} result files ({} distinct scenes of {} planned) from {}",
        c.files,
        results.len(),
        plan.scenes.len(),
        display(dirs)
    );
    for s in &c.shards {
        eprintln!(
            "merge: shard {} on {}: {} scenes ({} run, {} skipped) in {:.1} s wall, {:.1} s of scene runs",
            s.shard, s.host, s.scenes, s.ran, s.skipped, s.wall_seconds, s.scene_seconds
        );
    }
    if let Some(dir) = out {
        let copy = || -> std::io::Result<()> {
            std::fs::create_dir_all(dir)?;
            run::write_json(&dir.join("plan.json"), &plan)?;
            for r in &results {
                run::write_json(&dir.join(plan::result_file_name(&r.key)), r)?;
            }
            Ok(())
        };
        if let Err(e) = copy() {
            eprintln!("error: {}: {e}", dir.display());
            return 1;
        }
    }
    let rep = report(&results, &plan.scenes, &plan.design, &plan.resolution);
    finish(&rep, out, json, None)
}

fn display(dirs: &[PathBuf]) -> String {
    dirs.iter().map(|d| d.display().to_string()).collect::<Vec<_>>().join(", ")
}

fn hostname() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname").map(|s| s.trim().to_string()).unwrap_or_default()
}

fn emit_slurm(a: &RunStudyArgs, plan: &[plan::PlannedScene], dir: &Path) -> i32 {
    if a.shards == 0 {
        eprintln!("error: --shards must be at least 1");
        return 2;
    }
    let dir = match std::fs::create_dir_all(dir).and_then(|_| std::fs::canonicalize(dir)) {
        Ok(d) => d,
        Err(e) => {
            eprintln!("error: {}: {e}", dir.display());
            return 1;
        }
    };
    let icepic = match std::env::current_exe() {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: cannot locate the icepic binary: {e}");
            return 1;
        }
    };
    let estimate = slurm::estimate(plan, a.shards, a.cpus_per_task);
    let args = a.study_args();
    let job = slurm::SlurmJob {
        icepic: &icepic,
        study_args: &args,
        shards: a.shards,
        cpus_per_task: a.cpus_per_task,
        dir: &dir,
        estimate,
        sbatch_options: &a.sbatch_options,
    };
    if let Err(e) = slurm::write_scripts(&job) {
        eprintln!("error: {}: {e}", dir.display());
        return 1;
    }
    println!(
        "wrote {0}/study.sbatch (array 0-{1}, {2} scenes, time {3} min, mem {4} MB per task), {0}/merge.sbatch, {0}/submit.sh",
        dir.display(),
        a.shards - 1,
        plan.len(),
        estimate.time_limit_minutes,
        estimate.memory_mb
    );
    if !a.submit {
        println!("submit with: {}/submit.sh", dir.display());
        return 0;
    }
    let jobs = match slurm::submit(&dir) {
        Ok(j) => j,
        Err(e) => {
            eprintln!("error: {e}");
            return 1;
        }
    };
    println!("array job {} (tasks 0-{}), merge job {}", jobs.array, a.shards - 1, jobs.merge);
    println!(
        "results: {}/results/shard-K, merged: {}/merged, logs: {}/logs",
        dir.display(),
        dir.display(),
        dir.display()
    );
    0
}
