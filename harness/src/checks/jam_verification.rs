//! The one-dimensional jam as verification claims: runs of [`super::jam::scene`] compared with
//! the model's exact jam ([`super::jam::ModelJam`]) for several parameter sets, on up to three
//! grids with the GCI (Roache's three-grid procedure, [`crate::check::gci`]).
//!
//! Claims per parameter set, on the finest grid of the level:
//! - `jam.<set>.wall_force`: the mean wall force over the window (10-50 s: the front is running,
//!   before it meets the strip's upstream end in every set) within 2 % of the model's jam. 2 %
//!   is the accuracy a design force needs and well above what the exact solution leaves out
//!   (module docs of [`super::jam`]: the drag on the masked half cell is 0.3 % of F at 10 m).
//! - `jam.<set>.jam_concentration`: the mean concentration of the arrested ice within 0.01 of
//!   the model's (its arrested area over its length: the ice compacted early, at the higher A1
//!   of the faster incoming ice, and consolidated under the drag, so above the current A1 by
//!   0.005 for the paper's values). 0.01 is twice the cell-to-cell pattern that the front leaves
//!   in the arrested ice as it crosses a cell in a few steps (+-0.005 on 5 m cells at V = 1 m/s).
//! - `jam.<set>.front_speed`: the front's speed (least-squares over the window) against the
//!   model's. The area balance U_s = A0 w / (A1 - A0) makes the speed as sensitive to the
//!   arrested concentration as 1 / (A1 - A0) (13 for the paper's values), so the concentration's
//!   tolerance, 0.01, admits a relative error of 0.01 / (A1 - A0) in the speed (13 % for the
//!   paper's values, 7 % for the loose ice): that is the bound, per set.
//! - `jam.<set>.wall_force_gci` (three grids only): the discretisation uncertainty of the mean
//!   wall force <= 5 %, the bound the project asks of the base case: GCI_fine if the three
//!   converge monotonically, 1.25 x their range if they oscillate, never divergent
//!   ([`crate::check::gci`], the rule the grid study uses too).
//!
//! And for the paper's set, `jam.paper.steady_force`: after the front has met the upstream end
//! (t* = 72 s) the ice comes to rest and the wall force tends to the drag on all the ice at rest
//! in its relaxed state (0.1175 MN); the mean over the last 40 s of a 600 s run, in a channel
//! with 400 m of open water upstream of the strip, within 3 % of it, the force constant over
//! that window (the ice at rest). The relaxed state is the least-expanded jam at rest, a lower
//! bound on the force, which a run's relaxation may exceed by expanding the tail further; the
//! open water upstream keeps the spreading tail off the boundary (the measured approach to the
//! steady force: the book's page on the exact one-dimensional jam).
//!
//! The runs use the adaptive step (`time.adaptive = true`, dt = 1 s at most): on 5 m cells a
//! fixed 1 s step stops where the momentum solve diverges in the arrested ice, and the
//! adaptive step runs through. Means over the window are weighted by each step's length.
//!
//! Sizes (20 particles per cell, dt = 1 s): test, the paper's set on 20 m cells; quick, the
//! three sets on 20 m; standard, the three sets on 20, 10 and 5 m (with the GCI) and the steady
//! run on 20 m; full, as standard plus three more sets (thin, slow, dense).

use crate::check::gci::{gci, Convergence};
use crate::check::runner::Level;
use crate::check::{Cell, CheckResult, Expected, Table};
use crate::checks::jam::{compare, JamComparison, JamError, JamParameters, JamResolution};

const CHECK: &str = "jam";

/// The window of the running front (s).
const WINDOW: (f64, f64) = (10.0, 50.0);
/// Length of a window run (s).
const DURATION: f64 = 50.0;
/// The steady-state run: its length and the window at its end (s). The paper's jam comes to
/// rest by about 420 s on 20 m cells (its force then constant to four digits up to 1200 s);
/// at 300 s the ice was still spreading upstream.
const STEADY_DURATION: f64 = 600.0;
const STEADY_WINDOW: (f64, f64) = (560.0, 600.0);
/// Open water upstream of the strip in the steady-state run (m). The exact relaxed state holds
/// in an unbounded channel; in a channel that ends at the strip's upstream end the spreading
/// tail reaches the boundary (it did, at 360 m from the wall, against a relaxed length of
/// 347 m) and the ice is not at rest at 300 s.
const STEADY_OPEN_WATER: f64 = 400.0;
/// The largest relative change of the wall force over the steady window for the ice to count
/// as at rest.
const AT_REST: f64 = 1e-3;

const FORCE_TOLERANCE: f64 = 0.02;
const CONCENTRATION_TOLERANCE: f64 = 0.01;
const GCI_BOUND: f64 = 0.05;
const STEADY_TOLERANCE: f64 = 0.03;

/// A named parameter set: the paper's values with one changed.
pub struct ParameterSet {
    pub name: &'static str,
    pub words: &'static str,
    pub parameters: JamParameters,
}

/// The parameter sets of a level: the paper's, thick (h = 2 m), fast (V = 1 m/s) and loose
/// (A0 = 0.7); at the full level also thin (h = 0.5 m), slow (V = 0.25 m/s) and dense
/// (A0 = 0.85).
pub fn parameter_sets(level: Level) -> Vec<ParameterSet> {
    let paper = JamParameters::paper();
    let set = |name, words, parameters| ParameterSet { name, words, parameters };
    let mut sets = vec![set("paper", "the paper's ice (h 1 m, V 0.5 m/s, A0 0.8)", paper)];
    if level == Level::Test {
        return sets;
    }
    sets.push(set("thick", "thick ice (h 2 m)", JamParameters { thickness: 2.0, ..paper }));
    sets.push(set("fast", "a fast current (V 1 m/s)", JamParameters { speed: 1.0, ..paper }));
    sets.push(set("loose", "loose ice (A0 0.7)", JamParameters { concentration: 0.7, ..paper }));
    if level == Level::Full {
        sets.push(set("thin", "thin ice (h 0.5 m)", JamParameters { thickness: 0.5, ..paper }));
        sets.push(set("slow", "a slow current (V 0.25 m/s)", JamParameters { speed: 0.25, ..paper }));
        sets.push(set("dense", "dense ice (A0 0.85)", JamParameters { concentration: 0.85, ..paper }));
    }
    sets
}

/// The cell sizes of a level, finest last (m).
pub fn cell_sizes(level: Level) -> &'static [f64] {
    match level {
        Level::Test | Level::Quick => &[20.0],
        Level::Standard | Level::Full => &[20.0, 10.0, 5.0],
    }
}

fn resolution(cell_size: f64, duration: f64) -> JamResolution {
    JamResolution { cell_size, particles_per_cell: 20.0, dt: 1.0, duration }
}

fn run(p: &JamParameters, cell_size: f64, duration: f64, window: (f64, f64)) -> Result<JamComparison, JamError> {
    compare(p, &resolution(cell_size, duration), &["time.adaptive=true"], window)
}

pub fn check(level: Level) -> Vec<CheckResult> {
    let mut out = Vec::new();
    for set in parameter_sets(level) {
        out.extend(check_set(&set, cell_sizes(level)));
    }
    if matches!(level, Level::Standard | Level::Full) {
        out.push(steady_claim());
    }
    out
}

/// The runs of one parameter set, one per cell size (finest last), and their evidence table.
struct Measured<'a> {
    set: &'a ParameterSet,
    cells: &'a [f64],
    runs: Vec<(f64, Result<JamComparison, JamError>)>,
    table: Table,
}

fn check_set(set: &ParameterSet, cells: &[f64]) -> Vec<CheckResult> {
    let m = measure(set, cells);
    let mut out = vec![wall_force(&m), jam_concentration(&m), front_speed(&m)];
    if m.runs.len() == 3 {
        out.push(wall_force_gci(&m));
    }
    out
}

fn measure<'a>(set: &'a ParameterSet, cells: &'a [f64]) -> Measured<'a> {
    let runs: Vec<(f64, Result<JamComparison, JamError>)> =
        cells.iter().map(|&dx| (dx, run(&set.parameters, dx, DURATION, WINDOW))).collect();
    let mut table = Table::new(&[
        "cell_m",
        "mean_fx_mn",
        "model_mn",
        "force_error",
        "jam_a",
        "model_a1",
        "front_m_s",
        "model_front_m_s",
        "ringing",
        "stopped",
    ]);
    for (dx, r) in &runs {
        match r {
            Ok(c) => table.push(vec![
                (*dx).into(),
                (c.mean_force / 1e6).into(),
                (c.mean_model_force / 1e6).into(),
                c.force_error().into(),
                c.jam_concentration.into(),
                c.model_jam_concentration.into(),
                c.front_speed.into(),
                c.model_front_speed.into(),
                c.ringing.into(),
                c.error.clone().unwrap_or_default().into(),
            ]),
            Err(e) => {
                let mut row: Vec<Cell> = vec![(*dx).into()];
                row.extend(std::iter::repeat_with(|| f64::NAN.into()).take(8));
                row.push(e.to_string().into());
                table.push(row);
            }
        }
    }
    Measured { set, cells, runs, table }
}

/// The claim's id for this parameter set.
fn id(m: &Measured, claim: &str) -> String {
    format!("{CHECK}.{}.{claim}", m.set.name)
}

/// The finest run's cell size, whether it ran through (and why not), and its comparison.
fn finest<'m>(m: &'m Measured) -> (f64, bool, String, Option<&'m JamComparison>) {
    let (dx, finest) = m.runs.last().expect("a level has a cell size");
    match finest {
        Ok(c) => (
            *dx,
            c.error.is_none(),
            format!("the {dx} m run stopped: {}", c.error.clone().unwrap_or_default()),
            Some(c),
        ),
        Err(e) => (*dx, false, format!("no exact jam: {e}"), None),
    }
}

/// The finest run's value of `f`, NaN without a comparison.
fn value(c: Option<&JamComparison>, f: impl Fn(&JamComparison) -> f64) -> f64 {
    c.map_or(f64::NAN, f)
}

/// How the finest run was made, for the claims' quantities.
fn on(dx: f64) -> String {
    format!("{dx} m cells, 20 particles per cell, dt 1 s, mean over {}-{} s", WINDOW.0, WINDOW.1)
}

fn wall_force(m: &Measured) -> CheckResult {
    let (dx, ok, why, c) = finest(m);
    CheckResult::new(
        CHECK,
        &id(m, "wall_force"),
        &format!("For {}, the wall force of the jam matches the model's exact jam.", m.set.words),
        &format!("|mean Fx / exact - 1| ({})", on(dx)),
        value(c, |c| c.force_error().abs()),
        Expected::AtMost { bound: FORCE_TOLERANCE },
        "2 %: well above what the exact solution leaves out (consolidation, masked half cell)",
    )
    .with_evidence(m.table.clone())
    .metric("mean_fx_n", value(c, |c| c.mean_force))
    .metric("model_fx_n", value(c, |c| c.mean_model_force))
    .metric("ringing", value(c, |c| c.ringing))
    .require(ok, why)
}

fn jam_concentration(m: &Measured) -> CheckResult {
    let (dx, ok, why, c) = finest(m);
    CheckResult::new(
        CHECK,
        &id(m, "jam_concentration"),
        &format!("For {}, the ice arrested behind the front has the model's jam concentration A1.", m.set.words),
        &format!("|A arrested - A1| ({})", on(dx)),
        value(c, |c| (c.jam_concentration - c.model_jam_concentration).abs()),
        Expected::AtMost { bound: CONCENTRATION_TOLERANCE },
        "0.01: the consolidation behind the front (left out of the exact solution) adds up to ln(1 + tau L / sigma_1) / K",
    )
    .with_evidence(m.table.clone())
    .require(ok, why)
}

fn front_speed(m: &Measured) -> CheckResult {
    let (dx, ok, why, c) = finest(m);
    let front_tolerance =
        value(c, |c| CONCENTRATION_TOLERANCE / (c.model_jam_concentration - m.set.parameters.concentration));
    CheckResult::new(
        CHECK,
        &id(m, "front_speed"),
        &format!("For {}, the compaction front runs up the strip at the model's speed U_s.", m.set.words),
        &format!("|U front / U_s - 1| ({})", on(dx)),
        value(c, |c| (c.front_speed / c.model_front_speed - 1.0).abs()),
        Expected::AtMost { bound: front_tolerance },
        "0.01 / (A1 - A0): the concentration's tolerance carried through the area balance U_s = A0 w / (A1 - A0)",
    )
    .with_evidence(m.table.clone())
    .require(ok, why)
}

/// The GCI of the wall force over the three cell sizes.
fn wall_force_gci(m: &Measured) -> CheckResult {
    let (runs, cells) = (&m.runs, m.cells);
    let forces: Vec<f64> = runs
        .iter()
        .map(|(_, r)| r.as_ref().ok().filter(|c| c.error.is_none()).map_or(f64::NAN, |c| c.mean_force))
        .collect();
    let all = forces.iter().all(|f| f.is_finite());
    // Finest first, as gci() takes them.
    let g = gci([cells[2], cells[1], cells[0]], [forces[2], forces[1], forces[0]]);
    CheckResult::new(
        CHECK,
        &id(m, "wall_force_gci"),
        &format!("For {}, the jam's wall force is grid-converged.", m.set.words),
        &format!("{} of the mean Fx over {}-{} s on {:?} m cells", g.uncertainty_rule(), WINDOW.0, WINDOW.1, cells),
        g.uncertainty(),
        Expected::AtMost { bound: GCI_BOUND },
        "5 %, the bound asked of the base case",
    )
    .with_evidence(m.table.clone())
    .metric("observed_order", g.order)
    .metric("extrapolated_fx_n", g.extrapolated)
    .metric("gci_fine", g.gci_fine)
    .note(format!("convergence: {}", g.convergence.name()))
    .require(all, "a run of the three stopped")
    .require(g.convergence != Convergence::Divergent, "divergent: the differences do not shrink")
}

fn steady_claim() -> CheckResult {
    let p = JamParameters::paper();
    let dx = 20.0;
    let length = format!("domain.length={}", p.width + p.strip_length + STEADY_OPEN_WATER);
    let r = compare(&p, &resolution(dx, STEADY_DURATION), &["time.adaptive=true", &length], STEADY_WINDOW);
    let mut table = Table::new(&["t_s", "fx_mn", "model_mn"]);
    let (measured, ok, why, drift) = match &r {
        Ok(c) => {
            for q in c.samples.iter().filter(|q| q.t.fract() == 0.0 && (q.t as usize) % 40 == 0) {
                table.push(vec![q.t.into(), (q.fx / 1e6).into(), (c.model.wall_force(q.t) / 1e6).into()]);
            }
            let window: Vec<f64> =
                c.samples.iter().filter(|q| q.t >= STEADY_WINDOW.0 && q.t <= STEADY_WINDOW.1).map(|q| q.fx).collect();
            let (lo, hi) = window.iter().fold((f64::MAX, f64::MIN), |(a, b), &f| (a.min(f), b.max(f)));
            let drift = (hi - lo) / c.mean_force.abs();
            (
                c.force_error().abs(),
                c.error.is_none(),
                format!("the run stopped: {}", c.error.clone().unwrap_or_default()),
                drift,
            )
        }
        Err(e) => (f64::NAN, false, format!("no exact jam: {e}"), f64::NAN),
    };
    CheckResult::new(
        CHECK,
        "jam.paper.steady_force",
        "Once the whole strip is arrested and at rest, the wall force is the drag on all the ice in its relaxed steady state.",
        &format!(
            "|mean Fx / exact - 1| over {}-{} s ({dx} m cells, {} s run, {} m of open water upstream)",
            STEADY_WINDOW.0, STEADY_WINDOW.1, STEADY_DURATION, STEADY_OPEN_WATER
        ),
        measured,
        Expected::AtMost { bound: STEADY_TOLERANCE },
        "3 %: the relaxed state is the least-expanded jam at rest (ice at rest has A <= A_y(s), jam.rs), so its drag is a lower bound that the run's relaxation may exceed by expanding its tail further (+1.9 and +2.8 % on 10 and 5 m cells), and 20 m cells resolve the tail to -1.8 %",
    )
    .with_evidence(table)
    .metric("window_force_range", drift)
    .require(ok, why)
    .require(drift <= AT_REST, format!("not at rest: the force moves by {:.2e} of its mean over the window", drift))
}
