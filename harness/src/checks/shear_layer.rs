//! The plane shear layer: the floe-length law against the reference of
//! [`super::shear_layer_reference`], and the paper's law beside it.
//!
//! Set-up: a layer H = 100 m wide (y), U = 0.5 m/s at y = 0 and 0 at y = H, v = 0, pressure
//! p = p0 (1 + y / 50 m) with p0 = 10 kN/m fixed in the cells, phi = 40 deg, no drag. The
//! solver's grid is two cells long in x, its end columns free; at the ends the pressure's push
//! on the end nodes (the ice would spread into the open water there) is balanced by an applied
//! nodal force of the same size (the advection term of the node's equation, which is a force
//! per unit area held over the step), so that the field without x variation solves the discrete
//! equations of every node (an end node has half the middle's stress force and half its area) and,
//! the step being a convex minimisation, is the solution. Backward-Euler steps (dt = 10 s, 1 m
//! of ice) run to the steady state, where the inertia vanishes. The measured quantities: the shear stress the layer transmits over the
//! local law's weakest-point value (T / p0, the same in every cell at the steady state) and the
//! band width W = U / max |u_y|.
//!
//! Claims, at l = 10 m on cells of 5, 2.5 and 1.25 m (l / dy = 2, 4, 8):
//! - `force`: the finest grid's T / p0 within 5e-4 of the reference (relative);
//! - `force_order`: the three grids converge monotonically at an observed order of at least 1.5
//!   (the scheme's formal order is 2: centred differences of a smooth solution);
//! - `band_width`: the finest grid's W within 3 % of the reference (W reads the peak rate,
//!   which sits at the wall, from the wall cell's mean rate: a first-order error);
//! - `local_limit`: the paper's law (l = 0) puts the whole shear into the weakest cell, a band
//!   one cell wide, and transmits that cell's p s: T / p0 = 1 + dy / (2 y_p) to 1e-6.
//!
//! The band's width set by l (the reference's W grows with l) is shown by the reference's own
//! tests; on the grid, l = 20 m takes the layer past the tension cut-off (the transmitted stress
//! would exceed p at the weakest point), where the law's stress is capped at p and the band
//! collapses into the weakest cell again, and l = 5 m stalls short of the tolerance in the rigid
//! part of the layer: neither is a claim here.
//!

use icepic_solver::grid::Grid;
use icepic_solver::momentum::{Forcing, Momentum, MomentumError, NodeData, Work};
use icepic_solver::momentum_advection::MomentumAdvection;
use icepic_solver::rheology::MohrCoulomb;
use icepic_solver::strain::Gradients;
use icepic_solver::SolverSettings;

use super::shear_layer_reference::{Layer, Solution};
use crate::check::gci::{gci, Convergence};
use crate::check::runner::Level;
use crate::check::{Cell, CheckResult, Expected, Table};

const CHECK: &str = "shear_layer";
const LAYER: Layer = Layer { width: 100.0, speed: 0.5, p0: 1e4, p_length: 50.0, length: 10.0 };
const CELLS: [f64; 3] = [5.0, 2.5, 1.25];
const DT: f64 = 10.0;
const ICE_MASS: f64 = 910.0;
/// Steps at most, and the steady state: no velocity changes by more than this (m/s) over a step.
const MAX_STEPS: usize = 400;
const STEADY: f64 = 1e-11;

/// The solver's answer on one grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Discrete {
    pub solution: Solution,
    /// Largest relative spread of the shear stress over the cells (0 at the steady state).
    pub stress_spread: f64,
    pub steps: usize,
    /// Steps whose momentum solve did not converge, and whether the steady state was reached.
    pub unconverged: usize,
    pub steady: bool,
}

/// Solve the layer with floe length `length` on cells of `dy` (see the module docs).
pub fn solve(layer: &Layer, length: f64, dy: f64) -> Result<Discrete, MomentumError> {
    let ny = (layer.width / dy).round() as usize;
    let grid = Grid::new(2, ny, dy);
    let sin_phi = 40f64.to_radians().sin();
    let rheology =
        MohrCoulomb { sin_phi, delta_floor: 1e-10, tension_cutoff: true, relaxation_time: 0.0, floe_length: length };
    let settings = SolverSettings { pseudo_tolerance: 1e-7, max_pseudo_iterations: 100, ..SolverSettings::default() };
    let pressure: Vec<f64> = (0..grid.cells())
        .map(|c| {
            let (_, j) = grid.cell_ij(c);
            layer.p0 * (1.0 + (j as f64 + 0.5) * dy / layer.p_length)
        })
        .collect();
    let mut nodes = NodeData::new(&grid, &vec![false; grid.nodes()]);
    let mut advection = MomentumAdvection::zeros(grid.nodes());
    for n in 0..grid.nodes() {
        let (i, j) = grid.node_ij(n);
        nodes.mass[n] = ICE_MASS;
        nodes.fixed_u[n] = j == 0 || j == ny;
        nodes.fixed_v[n] = true;
        if i != 1 {
            // The push -+ (dx/2) p of each adjacent cell (stress_divergence::nodal_forces).
            let sign = if i == 0 { -1.0 } else { 1.0 };
            let cell = if i == 0 { 0 } else { 1 };
            let push: f64 = [j.checked_sub(1), (j < ny).then_some(j)]
                .into_iter()
                .flatten()
                .map(|row| sign * 0.5 * dy * pressure[grid.cell(cell, row)])
                .sum();
            advection.adv_u[n] = push / nodes.area[n];
        }
    }
    let mut u: Vec<f64> =
        (0..grid.nodes()).map(|n| layer.speed * (1.0 - grid.node_ij(n).1 as f64 / ny as f64)).collect();
    let mut v = vec![0.0; grid.nodes()];
    let mut eta = vec![0.0; grid.cells()];
    let shock = vec![0.0; grid.cells()];
    let mut work = Work::new(&grid);
    let forcing = Forcing { water: [0.0, 0.0], water_drag: 0.0, air_stress: None };
    let (mut steps, mut unconverged, mut steady) = (0, 0, false);
    while steps < MAX_STEPS && !steady {
        let (u_old, v_old) = (u.clone(), v.clone());
        let m = Momentum {
            grid: &grid,
            rheology: &rheology,
            settings: &settings,
            dt: DT,
            pressure: &pressure,
            shock_viscosity: &shock,
            nodes: &nodes,
            advection: &advection,
            forcing,
            u_old: &u_old,
            v_old: &v_old,
        };
        let report = m.solve(&mut u, &mut v, &mut eta, &mut work)?.report;
        unconverged += usize::from(!report.converged);
        steps += 1;
        let change = u.iter().zip(&u_old).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        steady = change < STEADY;
    }
    let (mut peak_rate, mut stresses) = (0.0f64, Vec::with_capacity(ny));
    for j in 0..ny {
        let g = Gradients::of_cell(&grid, 0, j, &u, &v);
        peak_rate = peak_rate.max(g.uy.abs());
        stresses.push((eta[grid.cell(0, j)] * (g.uy + g.vx)).abs());
    }
    let mean = stresses.iter().sum::<f64>() / ny as f64;
    let spread = stresses.iter().map(|s| (s - mean).abs() / mean).fold(0.0, f64::max);
    Ok(Discrete {
        solution: Solution { force_ratio: mean / (layer.p0 * sin_phi), band_width: layer.speed / peak_rate },
        stress_spread: spread,
        steps,
        unconverged,
        steady,
    })
}

fn relative(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// The layers the check solved: with the floe length on each of [`CELLS`] (coarse to fine),
/// the paper's local law on the finest, the law's one-dimensional reference, and the evidence.
struct Measured {
    reference: Solution,
    runs: Vec<Option<Discrete>>,
    local: Option<Discrete>,
    /// The first run that failed, and why.
    failure: Option<String>,
    table: Table,
}

pub fn check(_level: Level) -> Vec<CheckResult> {
    let m = measure();
    vec![force(&m), force_order(&m), band_width(&m), local_limit(&m)]
}

fn measure() -> Measured {
    let reference = LAYER.solve();
    let mut table =
        Table::new(&["l_m", "dy_m", "force_ratio", "band_width_m", "stress_spread", "steps", "unconverged"]);
    let mut runs = Vec::new();
    let mut failure = None;
    let mut record = |l: f64, dy: f64, table: &mut Table| match solve(&LAYER, l, dy) {
        Ok(d) => {
            table.push(vec![
                l.into(),
                dy.into(),
                d.solution.force_ratio.into(),
                d.solution.band_width.into(),
                d.stress_spread.into(),
                d.steps.into(),
                d.unconverged.into(),
            ]);
            Some(d)
        }
        Err(e) => {
            failure = Some(format!("l = {l} m, dy = {dy} m: {e}"));
            None
        }
    };
    for dy in CELLS {
        runs.push(record(LAYER.length, dy, &mut table));
    }
    let local = record(0.0, finest(), &mut table);
    let blank = || Cell::from("reference");
    table.push(vec![
        LAYER.length.into(),
        blank(),
        reference.force_ratio.into(),
        reference.band_width.into(),
        blank(),
        blank(),
        blank(),
    ]);
    Measured { reference, runs, local, failure, table }
}

fn finest() -> f64 {
    *CELLS.last().expect("three grids")
}

/// A claim with what every claim carries: the evidence, the reference, and that every layer
/// was solved and reached its steady state.
fn claim(
    m: &Measured,
    name: &str,
    statement: &str,
    quantity: &str,
    value: f64,
    expected: Expected,
    why_bound: &str,
) -> CheckResult {
    let all: Vec<Discrete> = m.runs.iter().flatten().copied().chain(m.local).collect();
    let sound = m.failure.is_none() && all.len() == CELLS.len() + 1;
    let why = m.failure.clone().unwrap_or_else(|| "a run did not finish".into());
    // The paper's law stalls short of 1e-9 m/s in some steps of its rigid zone (its Newton
    // reaches round-off there); the steady state is what its claim reads.
    let settled = all.iter().all(|d| d.steady) && m.runs.iter().flatten().all(|d| d.unconverged == 0);
    let settled_why = "a layer did not reach its steady state, or a step of the floe-length law did not converge";
    CheckResult::new(CHECK, name, statement, quantity, value, expected, why_bound)
        .with_evidence(m.table.clone())
        .metric("reference_force_ratio", m.reference.force_ratio)
        .metric("reference_band_width_m", m.reference.band_width)
        .require(sound, why)
        .require(settled, settled_why)
}

/// The finest layer with the floe length.
fn fine(m: &Measured) -> Option<Discrete> {
    m.runs.last().copied().flatten()
}

fn force(m: &Measured) -> CheckResult {
    let force = fine(m).map_or(f64::NAN, |d| d.solution.force_ratio);
    claim(
        m,
        "shear_layer.force",
        "With a floe length (l = 10 m) the force a sheared layer transmits converges to the law's own one-dimensional solution.",
        "relative error of T / p0 on 1.25 m cells",
        relative(force, m.reference.force_ratio),
        Expected::AtMost { bound: 5e-4 },
        "a second-order error (the force_order claim) of 1.4e-4 on 2.5 m cells would be 3.6e-5 here; 5e-4 is that with more than a factor ten of room",
    )
}

fn force_order(m: &Measured) -> CheckResult {
    let forces: Vec<f64> = m.runs.iter().map(|d| d.map_or(f64::NAN, |d| d.solution.force_ratio)).collect();
    // Fine to coarse: CELLS runs coarse to fine.
    let study = gci([CELLS[2], CELLS[1], CELLS[0]], [forces[2], forces[1], forces[0]]);
    let monotone = study.convergence == Convergence::Monotone;
    claim(
        m,
        "shear_layer.force_order",
        "The layer's force converges monotonically at the scheme's second order under refinement (5, 2.5, 1.25 m cells).",
        "observed order of T / p0 (NaN unless monotone)",
        if monotone { study.order } else { f64::NAN },
        Expected::AtLeast { bound: 1.5 },
        "formal order 2 (centred differences of a smooth solution); 1.5 leaves room for the pre-asymptotic range",
    )
}

fn band_width(m: &Measured) -> CheckResult {
    let band = fine(m).map_or(f64::NAN, |d| d.solution.band_width);
    claim(
        m,
        "shear_layer.band_width",
        "The shear band has the width the law's one-dimensional solution gives, set by l and not by the cell.",
        "relative error of W = U / max|u_y| on 1.25 m cells",
        relative(band, m.reference.band_width),
        Expected::AtMost { bound: 0.03 },
        "the wall cell's mean rate under-reads the peak at the wall by a first-order error, about dy / (2 W) of W at most (3.5 % on 1.25 m cells)",
    )
}

fn local_limit(m: &Measured) -> CheckResult {
    let local_force = m.local.map_or(f64::NAN, |d| d.solution.force_ratio);
    let local_width = m.local.map_or(f64::NAN, |d| d.solution.band_width);
    let weakest = 1.0 + finest() / (2.0 * LAYER.p_length);
    claim(
        m,
        "shear_layer.local_limit",
        "The paper's law (l = 0) localises the whole shear into the weakest cell and transmits its p sin(phi).",
        "|T / p0 - (1 + dy / (2 y_p))| + |W / dy - 1| on 1.25 m cells",
        (local_force - weakest).abs() + (local_width / finest() - 1.0).abs(),
        Expected::AtMost { bound: 1e-6 },
        "exact for the discrete local law up to the solver tolerance (1e-9 m/s)",
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A uniform pressure deforms the layer uniformly whatever l, g = Delta everywhere: the
    /// zero-flux condition at the walls leaves a uniform g free of gradient cost. The stress is
    /// then p s (T / p0 = 1) and the band the whole layer (W = H), to the solver tolerance.
    #[test]
    fn a_uniform_layer_has_the_local_stress_whatever_the_length() {
        let layer = Layer { p_length: f64::INFINITY, ..LAYER };
        for length in [0.0, 10.0, 40.0] {
            let d = solve(&layer, length, 5.0).unwrap();
            assert!(d.steady && d.unconverged == 0, "l = {length}: {d:?}");
            assert!((d.solution.force_ratio - 1.0).abs() < 1e-8, "l = {length}: {d:?}");
            assert!((d.solution.band_width / layer.width - 1.0).abs() < 1e-8, "l = {length}: {d:?}");
        }
    }

    /// Every claim of the check holds (the check's own verdicts, at the level `cargo test` runs).
    #[test]
    fn the_shear_layer_claims_hold() {
        for r in check(Level::Test) {
            assert!(
                r.passed(),
                "{} failed: measured {:e}, notes {:?}\n{}",
                r.id,
                r.measured,
                r.notes,
                r.evidence.render()
            );
        }
    }
}
