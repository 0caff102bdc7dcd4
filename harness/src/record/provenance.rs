//! Where a run came from: solver version, git commit of the source tree, build profile and
//! date ([`Provenance`]), and the hash of the resolved scene ([`settings_hash`]), all stored in
//! a run file's `icepic.run` metadata.

use std::path::Path;

/// Where a run came from, recorded in the `icepic.run` metadata.
#[derive(Debug, Clone, PartialEq)]
pub struct Provenance {
    pub solver_version: String,
    /// `git rev-parse HEAD` of the source tree, with `+dirty` when tracked files are modified.
    pub git_commit: Option<String>,
    /// `release` or `debug-assertions` (dev and test profiles).
    pub build_profile: String,
    /// UTC, RFC 3339, to the second.
    pub created_utc: String,
}

impl Provenance {
    /// The provenance of this process: solver version, build profile, date, and the git commit
    /// of the source tree this binary was built from when that tree is still there.
    pub fn current() -> Provenance {
        Provenance {
            solver_version: icepic_solver::VERSION.to_string(),
            git_commit: SOURCE_COMMIT.get_or_init(|| git_commit(Path::new(env!("CARGO_MANIFEST_DIR")))).clone(),
            build_profile: if cfg!(debug_assertions) { "debug-assertions" } else { "release" }.to_string(),
            created_utc: utc_now(),
        }
    }
}

/// Asked once per process, so that the golden files a refresh writes do not make the runs
/// after them look "dirty".
static SOURCE_COMMIT: std::sync::OnceLock<Option<String>> = std::sync::OnceLock::new();

/// `git rev-parse HEAD` in `dir`, or `None` without git or outside a repository; `+dirty` when
/// tracked files other than `golden/*.mcap` differ from it.
pub fn git_commit(dir: &Path) -> Option<String> {
    let run = |args: &[&str]| {
        let out = std::process::Command::new("git").arg("-C").arg(dir).args(args).output().ok()?;
        out.status.success().then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
    };
    let head = run(&["rev-parse", "HEAD"])?;
    let dirty = run(&["status", "--porcelain", "--untracked-files=no", "--", ":(top)", ":(top,exclude)golden/*.mcap"])
        .is_some_and(|s| !s.is_empty());
    Some(if dirty { format!("{head}+dirty") } else { head })
}

/// The current UTC time as `YYYY-MM-DDTHH:MM:SSZ` (civil-from-days, H. Hinnant's algorithm).
pub fn utc_now() -> String {
    let secs = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_secs()) as i64;
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!("{year:04}-{month:02}-{day:02}T{:02}:{:02}:{:02}Z", rem / 3600, rem / 60 % 60, rem % 60)
}

/// FNV-1a, 64 bit, of the resolved scene TOML, as `fnv1a64:<16 hex digits>`. Not a
/// cryptographic hash: it answers "were these two runs set up alike?" at a glance, and the full
/// TOML is stored beside it for anything stronger. Written out here (six lines) rather than
/// taken from a crate, so that its value can never change under a dependency upgrade.
pub fn settings_hash(scene_toml: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in scene_toml.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("fnv1a64:{h:016x}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settings_hash_is_fnv1a_64() {
        // Published FNV-1a 64 test vectors.
        assert_eq!(settings_hash(""), "fnv1a64:cbf29ce484222325");
        assert_eq!(settings_hash("a"), "fnv1a64:af63dc4c8601ec8c");
    }

    #[test]
    fn utc_now_has_rfc3339_shape() {
        let s = utc_now();
        assert_eq!(s.len(), 20, "{s}");
        assert!(s.starts_with("20") && s.ends_with('Z'), "{s}");
    }
}
