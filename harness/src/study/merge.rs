//! Collecting a study's result files from one or more folders (a local run, or the per-shard
//! folders of a cluster job): every `scene-*.json`, the `plan.json` that says what the whole
//! study contains, and the `shard-*.json` timing records. A scene found twice must have the
//! same result (wall time aside).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::plan::Shard;
use super::run::{read_result, PlanFile, SceneResult, PLAN_KIND};

/// The record a shard writes when it has finished.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShardRecord {
    pub kind: String,
    pub shard: Shard,
    pub scenes: usize,
    pub ran: usize,
    pub skipped: usize,
    pub wall_seconds: f64,
    /// Sum of the scenes' own wall times (s).
    pub scene_seconds: f64,
    pub threads: usize,
    pub host: String,
}

pub const SHARD_KIND: &str = "icepic.study.shard";

pub fn shard_file_name(shard: Shard) -> String {
    format!("shard-{}-of-{}.json", shard.index, shard.count)
}

/// Everything found under some folders.
#[derive(Debug, Clone, Default)]
pub struct Collected {
    pub plan: Option<PlanFile>,
    /// By key.
    pub results: BTreeMap<String, SceneResult>,
    pub shards: Vec<ShardRecord>,
    pub files: usize,
}

/// Walk `dirs` (and their sub-folders, three levels deep) for study files.
pub fn collect(dirs: &[PathBuf]) -> Result<Collected, String> {
    let mut c = Collected::default();
    for d in dirs {
        if !d.is_dir() {
            return Err(format!("{}: not a folder", d.display()));
        }
        walk(d, 0, &mut c)?;
    }
    c.shards.sort_by_key(|s| (s.shard.count, s.shard.index));
    Ok(c)
}

fn walk(dir: &Path, depth: usize, c: &mut Collected) -> Result<(), String> {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| format!("{}: {e}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .collect();
    entries.sort();
    for p in entries {
        let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("").to_string();
        if p.is_dir() {
            if depth < 3 {
                walk(&p, depth + 1, c)?;
            }
        } else if name.starts_with("scene-") && name.ends_with(".json") {
            let r = read_result(&p).ok_or_else(|| format!("{}: not a study result", p.display()))?;
            c.files += 1;
            if let Some(old) = c.results.get(&r.key) {
                if !old.same_result(&r) {
                    return Err(format!("{}: a different result for scene {} was already found", p.display(), r.key));
                }
            } else {
                c.results.insert(r.key.clone(), r);
            }
        } else if name == "plan.json" {
            let text = std::fs::read_to_string(&p).map_err(|e| format!("{}: {e}", p.display()))?;
            let plan: PlanFile = serde_json::from_str(&text).map_err(|e| format!("{}: {e}", p.display()))?;
            if plan.kind != PLAN_KIND {
                return Err(format!("{}: not a study plan", p.display()));
            }
            match &c.plan {
                Some(old) if old.scenes != plan.scenes => {
                    return Err(format!("{}: a different study's plan (the folders mix two studies)", p.display()))
                }
                Some(_) => {}
                None => c.plan = Some(plan),
            }
        } else if name.starts_with("shard-") && name.ends_with(".json") {
            let text = std::fs::read_to_string(&p).map_err(|e| format!("{}: {e}", p.display()))?;
            if let Ok(s) = serde_json::from_str::<ShardRecord>(&text) {
                if s.kind == SHARD_KIND && !c.shards.iter().any(|o| o.shard == s.shard) {
                    c.shards.push(s);
                }
            }
        }
    }
    Ok(())
}
