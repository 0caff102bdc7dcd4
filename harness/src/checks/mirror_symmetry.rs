//! Mirror symmetry: a scene mirrored about the channel's centre line (y -> W - y) gives the same
//! Fx and the opposite Fy at every step.
//!
//! The base case is symmetric itself (its Fy is round-off), so we move the structure off the
//! centre line: the reduced base case with the circle at y = 200 m, mirrored at y = 300 m. The ice
//! spans the channel and its lattice is symmetric about the centre line, the walls are the same,
//! so the mirrored discrete problem is the original one with its rows relabelled; only the order
//! of floating-point operations differs.
//!
//! Tolerance: 1e-6 of the peak |Fx|. Round-off (1e-16) in the momentum systems is amplified by
//! their condition, which the viscosity floor bounds at about eta_max dt / (M dx^2) with
//! eta_max = P* h sin(phi) / max(e0, delta_min); we report that estimate (~1e8 for the default
//! delta_min = 1e-10 at 20 m cells), so round-off differences of ~1e-8 are expected and 1e-6
//! leaves a factor 100. A larger difference means the mirrored problem is not solved as the same
//! problem (or that the nonlinear iteration, stopped short, amplifies round-off).

use icepic_solver::scene::Structures;
use icepic_solver::Scene;

use crate::check::runner::{self, Level};
use crate::check::{CheckResult, Expected, Rounding, Table};

const CHECK: &str = "mirror_symmetry";
pub const RELATIVE: f64 = 1e-6;

/// The reduced base case with its structure(s) at `y`.
pub fn scene(level: Level, y: f64) -> Scene {
    let mut s = runner::base_case(level);
    let mut v = s.structures().to_vec();
    for st in &mut v {
        st.center[1] = y;
    }
    s.structure = if v.len() == 1 { Structures::One(v.remove(0)) } else { Structures::Many(v) };
    s.validate().expect("off-centre structure fits the channel");
    s
}

/// The mirror image of a scene about y = W/2.
pub fn mirrored(s: &Scene) -> Scene {
    let w = s.domain.width;
    let mut m = s.clone();
    let mut v = m.structures().to_vec();
    for st in &mut v {
        st.center[1] = w - st.center[1];
    }
    m.structure = match &s.structure {
        Structures::One(_) => Structures::One(v.remove(0)),
        Structures::Many(_) => Structures::Many(v),
    };
    if s.ice.y_min.is_some() || s.ice.y_max.is_some() {
        let (y0, y1) = s.ice_y_range();
        m.ice.y_min = Some(w - y1);
        m.ice.y_max = Some(w - y0);
    }
    m
}

/// Condition estimate eta_max dt / (M dx^2) of the momentum systems.
pub fn condition_estimate(s: &Scene) -> f64 {
    let floor = s.rheology.e0.max(s.solver.delta_min);
    let eta_max = s.rheology.p_star * s.ice.thickness * s.rheology.sin_phi() / floor;
    let m = s.ice.density * s.ice.thickness * s.ice.concentration;
    eta_max * s.time.dt / (m * s.domain.cell_size.powi(2))
}

pub fn check(level: Level) -> Vec<CheckResult> {
    let a = scene(level, 200.0);
    let b = mirrored(&a);
    compare(&a, &b)
}

/// The claim on a run of `a` and one of `b`, which must be `a`'s mirror image (a planted-defect
/// test gives a `b` that is not, and must see the claim fail).
pub fn compare(a: &Scene, b: &Scene) -> Vec<CheckResult> {
    let (ra, rb) = (runner::run(a), runner::run(b));
    let peak = ra.forces.iter().map(|f| f.fx.abs()).fold(0.0, f64::max);
    let mut dfx: f64 = 0.0;
    let mut dfy: f64 = 0.0;
    let mut first = f64::NAN;
    let mut t = Table::new(&["t_s", "fx_N", "fx_mirror_N", "fy_N", "fy_mirror_N", "fx_diff_rel", "fy_sum_rel"]);
    let n = ra.forces.len().min(rb.forces.len());
    let every = (n / 10).max(1);
    for k in 0..n {
        let (fa, fb) = (&ra.forces[k], &rb.forces[k]);
        dfx = dfx.max((fa.fx - fb.fx).abs());
        dfy = dfy.max((fa.fy + fb.fy).abs());
        if k == 0 {
            first = (fa.fx - fb.fx).abs().max((fa.fy + fb.fy).abs()) / peak;
        }
        if k % every == every - 1 {
            t.push(vec![
                fa.t.into(),
                fa.fx.into(),
                fb.fx.into(),
                fa.fy.into(),
                fb.fy.into(),
                ((fa.fx - fb.fx).abs() / peak).into(),
                ((fa.fy + fb.fy).abs() / peak).into(),
            ]);
        }
    }
    let max_fy = ra.forces.iter().map(|f| f.fy.abs()).fold(0.0, f64::max);
    let measured = dfx.max(dfy) / peak;
    let completed = ra.completed() && rb.completed() && ra.forces.len() == rb.forces.len();
    let unconverged = ra.summary.unconverged_solves + rb.summary.unconverged_solves;
    vec![CheckResult::new(
        CHECK,
        "mirror_symmetry.forces",
        "A scene mirrored about the centre line gives the same Fx and the opposite Fy at every step.",
        "max over steps of max(|Fx - Fx'|, |Fy + Fy'|) / peak |Fx|",
        measured,
        Expected::AtMost { bound: RELATIVE },
        "round-off amplified by the momentum systems' condition (estimate in metrics), with a factor 100 to spare",
    )
    .with_evidence(t)
    .with_rounding(Rounding::RoundOff)
    .metric("first_step_difference_rel", first)
    .metric("fx_difference_rel", dfx / peak)
    .metric("fy_sum_rel", dfy / peak)
    .metric("max_abs_fy_over_peak_fx", max_fy / peak)
    .metric("condition_estimate", condition_estimate(a))
    .metric("unconverged_steps", unconverged as f64)
    .note(format!(
        "relative difference {first:.1e} after the first step; {unconverged} unconverged steps over both runs"
    ))
    .require(completed, format!("a run stopped: {} / {}", ra.status(), rb.status()))
    .require(max_fy > 1e-3 * peak, "Fy is negligible: the scene does not test the sign of Fy")]
}
