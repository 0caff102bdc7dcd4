//! All verification checks in one list, for `icepic verify` and the snapshot test. The Kulluk
//! is validation against field data, not verification: `icepic validate kulluk` runs it.

use crate::check::runner::Level;
use crate::check::CheckResult;
use crate::checks::{
    force_methods, free_drift, grid_convergence, jam_verification, mass_conservation, mirror_symmetry, momentum_budget,
    nodal_forces, ridging_cap, shear_layer, solver_convergence, stress_ratio, tension_cutoff, threshold_rate,
    wall_reflection, wind_angle, wind_drift,
};

/// A check: its name and the function that runs it at a level.
pub struct Check {
    pub name: &'static str,
    pub run: fn(Level) -> Vec<CheckResult>,
}

/// The analytic checks, cheapest first.
pub const CHECKS: &[Check] = &[
    Check { name: "mass_conservation", run: mass_conservation::check },
    Check { name: "ridging", run: ridging_cap::check },
    Check { name: "nodal_forces", run: nodal_forces::check },
    Check { name: "wall_reflection", run: wall_reflection::check },
    Check { name: "free_drift", run: free_drift_with_wind },
    Check { name: "stress_ratio", run: stress_ratio::check },
    Check { name: "tension_cutoff", run: tension_cutoff::check },
    Check { name: "mirror_symmetry", run: mirror_symmetry::check },
    Check { name: "momentum_budget", run: momentum_budget::check },
    Check { name: "force_methods", run: force_methods::check },
    Check { name: "solver_convergence", run: solver_convergence::check },
    Check { name: "threshold_rate", run: threshold_rate::check },
    Check { name: "jam", run: jam_verification::check },
    Check { name: "shear_layer", run: shear_layer::check },
    Check { name: "grid_convergence", run: grid_convergence::check },
];

/// Free drift without wind ([`free_drift`]), with it along the channel ([`wind_drift`]) and
/// at an angle to it ([`wind_angle`]).
fn free_drift_with_wind(level: Level) -> Vec<CheckResult> {
    let mut out = free_drift::check(level);
    out.extend(wind_drift::check(level));
    out.extend(wind_angle::check(level));
    out
}

/// Run every check at `level`, calling `progress(name)` before each. A failing claim that is a
/// known failure ([`crate::check::known_failures`]) is marked with its reason and band.
pub fn run_all(level: Level, progress: impl FnMut(&str)) -> Vec<CheckResult> {
    run_selected(level, &[], progress)
}

/// As [`run_all`], for the checks named in `only` (all of them when it is empty).
pub fn run_selected(level: Level, only: &[String], mut progress: impl FnMut(&str)) -> Vec<CheckResult> {
    let mut out = Vec::new();
    for c in CHECKS.iter().filter(|c| only.is_empty() || only.iter().any(|o| o == c.name)) {
        progress(c.name);
        out.extend((c.run)(level));
    }
    crate::check::known_failures::mark(&mut out, level);
    out
}
