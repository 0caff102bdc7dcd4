//! The gate of `icepic verify`, `icepic verify --hard` and `icepic validate`: the verdict
//! counts, the exit status (0 when nothing failed and nothing passed unexpectedly, 1
//! otherwise), and the JSON that `icepic verify --json` writes and `--results` reads back.

use serde::{Deserialize, Serialize};

use crate::check::runner::Level;
use crate::check::{CheckResult, Verdict};

/// Whether the gate fails (`icepic verify`, `--hard` and `validate` exit 1 then): some claim
/// failed, or a known failure passed unexpectedly.
pub fn gate_fails(results: &[CheckResult]) -> bool {
    results.iter().any(|r| r.verdict.fails_gate())
}

/// The exit status of a gate over `results`: 0 when nothing failed and nothing passed
/// unexpectedly, 1 otherwise.
pub fn gate_exit_code(results: &[CheckResult]) -> i32 {
    i32::from(gate_fails(results))
}

/// How many claims have each verdict, in [`Verdict`] order.
pub fn tally(results: &[CheckResult]) -> Tally {
    let n = |v: Verdict| results.iter().filter(|r| r.verdict == v).count();
    Tally {
        claims: results.len(),
        pass: n(Verdict::Pass),
        fail: n(Verdict::Fail),
        info: n(Verdict::Info),
        known: n(Verdict::Known),
        unexpected_pass: n(Verdict::UnexpectedPass),
    }
}

/// The verdict counts of a result set (for the JSON and the summary line).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Tally {
    pub claims: usize,
    pub pass: usize,
    pub fail: usize,
    pub info: usize,
    pub known: usize,
    pub unexpected_pass: usize,
}

impl std::fmt::Display for Tally {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(
            f,
            "{} claims: {} pass, {} info, {} known, {} failed, {} unexpected pass; gate {}",
            self.claims,
            self.pass,
            self.info,
            self.known,
            self.fail,
            self.unexpected_pass,
            if self.fail + self.unexpected_pass == 0 { "passes (exit 0)" } else { "fails (exit 1)" }
        )
    }
}

/// What `icepic verify --json` prints: the level, the tally and every claim with its verdict.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VerifyOutput {
    pub solver_version: String,
    pub level: Level,
    /// The number of claims that fail the gate (failures and unexpected passes).
    pub failed: usize,
    #[serde(default)]
    pub tally: Option<Tally>,
    pub results: Vec<CheckResult>,
}

impl VerifyOutput {
    pub fn new(level: Level, results: Vec<CheckResult>) -> VerifyOutput {
        let t = tally(&results);
        VerifyOutput {
            solver_version: icepic_solver::VERSION.to_string(),
            level,
            failed: t.fail + t.unexpected_pass,
            tally: Some(t),
            results,
        }
    }
}
