//! Check 1: the principal-stress ratio of the Mohr-Coulomb rheology, evaluated on the stress the
//! solver's momentum equation integrates.
//!
//! Eq. 2.4-2.6 at a point: sigma = -p I + eta (2 e - tr(e) I) has principal stresses
//! -p -+ eta |e1 - e2|, and with eta = p sin(phi)/|e1 - e2| they stand in the passive ratio
//! Kp = (1 + sin phi)/(1 - sin phi) (3.00, 3.69, 4.60, 5.83 at 30, 35, 40, 45 deg).
//!
//! The discrete statement. The solver's nodal forces (`solver/src/stress_divergence.rs`) are the
//! Q1 integral over each cell of that stress with bilinear velocities and one eta per cell:
//! sigma(x) = -p I + eta (2 e(x) - tr e(x) I), where e(x) varies linearly over the cell. Its
//! Mohr circle is centred at -p everywhere, with radius r(x) = eta |e1 - e2|(x). The cell's eta
//! is p sin(phi)/Delta with Delta the root mean square of |e1 - e2| over the cell
//! (`solver/src/strain.rs`: the centre value plus the hourglass terms hu, hv), so r(x) equals
//! p sin(phi) only where the local |e1 - e2| equals the cell's Delta: pointwise, and at the
//! centre (the stress `MohrCoulomb::stress` returns), the ratio is Kp within 1 % in a minority
//! of the plastic cells wherever the velocity has a checkerboard part. What holds is the yield
//! condition of the cell-mean formulation: the root-mean-square radius over the cell,
//! R = sqrt(mean r(x)^2) = eta Delta, equals p sin(phi) in every plastic cell, so that the cell
//! dissipates p sin(phi) Delta per unit area, as Eq. 2.6 says a plastic point does (this is the
//! convex potential the momentum solve minimises). The claims therefore evaluate the principal
//! stresses of the cell's RMS Mohr circle, -p -+ R, and their ratio (p + R)/(p - R) against Kp.
//!
//! The shock viscosity (`solver/src/shock_viscosity.rs`, on by default) adds an isotropic
//! q = zeta max(-div u, 0) to the pressure of compressing cells: the full stress there is
//! -(p + q) I + eta (2 e - tr e I), whose Mohr circle has the same radius and a centre moved to
//! -(p + q), inside the Mohr-Coulomb cone (ratio (p + q + R)/(p + q - R) < Kp), as a bulk
//! viscosity is meant to be. The claims check the ratio of the rate-independent part (centre
//! -p, the full stress less q I) against Kp; the evidence lists how many plastic cells compress
//! and the ratio of the full stress there.
//!
//! Everything is evaluated by the harness itself, not by the solver's helpers: the velocity
//! gradient of the bilinear field at the 2 x 2 Gauss points of each cell (which integrate r^2,
//! quadratic over the cell, exactly), the stress there with the solver's eta and zeta of the
//! cell (`Simulation::eta`, the viscosity of the final velocity that the step's last residual
//! and the structure force used; `Simulation::shock_viscosity`), and Kp from the scene's
//! friction angle. A wrong sin(phi) in the
//! rheology, a wrong hourglass constant in Delta, or an eta not of the final velocity moves R
//! off p sin(phi) and fails the claim (see `harness/tests/principal_stress_ratio.rs`).
//!
//! Claims:
//! - `yield_surface`: every plastic cell of every step of converged base-case runs at
//!   phi = 30, 35, 40, 45 deg is on the yield surface to round-off; the evidence also lists the
//!   fraction of Gauss points and of cell centres whose own ratio is within 1 % of Kp;
//! - `balanced`: the same census with eta lagged one nonlinear iterate (from u^(m-1), the
//!   velocity u^(m), m the iterations taken under caps k = 1, 2, 4, ...): how far the iteration
//!   is from its fixed point;
//! - `uniaxial`: ice driven against a wall spanning a narrow channel, a one-dimensional problem
//!   (v = 0, e_xy = 0) in the passive state: sigma_xx / sigma_yy = Kp itself.

use std::ops::ControlFlow;

use icepic_solver::{RunError, Scene, Simulation, State};

use crate::check::runner::{self, quantile, Level};
use crate::check::{CheckResult, Expected, Rounding, Table};

const CHECK: &str = "stress_ratio";

/// A cell counts as plastic when its Delta exceeds the floor max(e0, delta_min) by this factor:
/// below it eta is (nearly) the floor's and the cell is in the viscous regime of Eq. 2.7.
pub const PLASTIC_MARGIN: f64 = 10.0;

/// The round-off bound of one cell's deviation, in units of the double-precision epsilon times
/// the relative uncertainty of Delta (see [`roundoff_bound`]). Delta is a root of a sum of squares
/// of velocity differences; each difference of O(|u|) velocities carries ~eps |u| of round-off,
/// the harness's and the solver's evaluation order differ, and the ratio amplifies a relative
/// error of R by 2 sin(phi)/(1 - sin^2 phi) <= 2.9 for phi <= 45 deg. 16 covers the few
/// roundings of each path with that amplification.
pub const ROUND_OFF_FACTOR: f64 = 16.0;

/// The accuracy asked of the ratio where it is not a property of the converged state (the
/// lagged census and the pointwise fractions): 1 %.
pub const RATIO_TOLERANCE: f64 = 0.01;

pub fn passive_ratio(phi_deg: f64) -> f64 {
    let s = phi_deg.to_radians().sin();
    (1.0 + s) / (1.0 - s)
}

/// The local coordinates of the 2 x 2 Gauss rule on [0, 1]: 1/2 -+ 1/(2 sqrt 3).
const GAUSS: [f64; 2] = [0.5 - 0.288_675_134_594_812_9, 0.5 + 0.288_675_134_594_812_9];

/// A stress tensor (N/m, tension positive).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Tensor {
    pub xx: f64,
    pub yy: f64,
    pub xy: f64,
}

impl Tensor {
    /// Centre and radius of the Mohr circle: the principal stresses are centre -+ radius.
    pub fn mohr(&self) -> (f64, f64) {
        (0.5 * (self.xx + self.yy), (0.5 * (self.xx - self.yy)).hypot(self.xy))
    }
}

/// The stress over one cell as the momentum equation integrates it, at the Gauss points:
/// sigma(x) = -(p + q) I + s(x), kept as its isotropic part and its deviator s(x) =
/// eta (2 e(x) - tr e(x) I) (whose Mohr radius is then free of the cancellation against a large
/// p + q).
#[derive(Debug, Clone, Copy)]
pub struct CellStress {
    /// The pressure of Eq. 2.5 (N/m).
    pub p: f64,
    /// The shock viscosity's compressive stress q = zeta max(-div u, 0) of the cell (N/m), an
    /// isotropic part added to the pressure in compressing cells.
    pub q: f64,
    /// The deviator at the four Gauss points.
    pub points: [Tensor; 4],
    /// The deviator at the cell centre (what a one-point rule would use).
    pub centre: Tensor,
    /// The cell's Delta: the RMS of |e1 - e2| over the cell (1/s), from the Gauss points.
    pub delta: f64,
    /// The RMS Mohr radius sqrt(mean r^2) over the cell (N/m).
    pub rms_radius: f64,
    /// Sum of |u| + |v| over the corners (m/s): the size of the velocities whose differences
    /// the strain rates are, for the round-off bound.
    pub speed: f64,
}

/// The velocity gradient (u_x, u_y, v_x, v_y) of the bilinear field of cell (i, j) at local
/// coordinates (a, b) in [0, 1]^2.
fn gradient_at(sim: &Simulation, i: usize, j: usize, u: &[f64], v: &[f64], a: f64, b: f64) -> [f64; 4] {
    let [n00, n10, n01, n11] = sim.grid().corners(i, j);
    let dx = sim.grid().dx;
    let along = |w: &[f64]| ((w[n10] - w[n00]) * (1.0 - b) + (w[n11] - w[n01]) * b) / dx;
    let across = |w: &[f64]| ((w[n01] - w[n00]) * (1.0 - a) + (w[n11] - w[n10]) * a) / dx;
    [along(u), across(u), along(v), across(v)]
}

/// The deviator eta (2 e - tr(e) I) of Eq. 2.4 (zeta = 0) from a velocity gradient.
fn deviator(eta: f64, [ux, uy, vx, vy]: [f64; 4]) -> Tensor {
    Tensor { xx: eta * (ux - vy), yy: eta * (vy - ux), xy: eta * (uy + vx) }
}

/// A nodal velocity field (u, v) (m/s).
#[derive(Debug, Clone, Copy)]
pub struct Velocity<'a> {
    pub u: &'a [f64],
    pub v: &'a [f64],
}

/// What sets a cell's stress besides the velocities: its pressure p (N/m), viscosity eta and
/// shock-viscosity coefficient zeta (N s/m).
#[derive(Debug, Clone, Copy)]
pub struct CellLoad {
    pub p: f64,
    pub eta: f64,
    pub zeta: f64,
}

/// The fields a census looks at: the velocities, the cell viscosities eta and the
/// shock-viscosity coefficients zeta.
#[derive(Debug, Clone, Copy)]
pub struct CensusFields<'a> {
    pub velocity: Velocity<'a>,
    pub eta: &'a [f64],
    pub zeta: &'a [f64],
}

impl CellStress {
    /// The full stress at Gauss point `k`.
    pub fn full(&self, k: usize) -> Tensor {
        let t = self.points[k];
        Tensor { xx: t.xx - self.p - self.q, yy: t.yy - self.p - self.q, xy: t.xy }
    }

    /// The stress of cell (i, j) under `load` at the nodal velocities `velocity`.
    pub fn of(sim: &Simulation, i: usize, j: usize, velocity: Velocity, load: CellLoad) -> CellStress {
        let (Velocity { u, v }, CellLoad { p, eta, zeta }) = (velocity, load);
        let centre = gradient_at(sim, i, j, u, v, 0.5, 0.5);
        // q from the divergence at the centre (the cell mean of the bilinear field's).
        let q = zeta * (-(centre[0] + centre[3])).max(0.0);
        let mut points = [Tensor::default(); 4];
        let (mut r2, mut d2) = (0.0, 0.0);
        for (k, (a, b)) in [(0, 0), (1, 0), (0, 1), (1, 1)].map(|(a, b)| (GAUSS[a], GAUSS[b])).into_iter().enumerate() {
            let g = gradient_at(sim, i, j, u, v, a, b);
            points[k] = deviator(eta, g);
            r2 += points[k].mohr().1.powi(2);
            d2 += (g[0] - g[3]).powi(2) + (g[1] + g[2]).powi(2);
        }
        let speed = sim.grid().corners(i, j).iter().map(|&n| u[n].abs() + v[n].abs()).sum();
        CellStress {
            p,
            q,
            points,
            centre: deviator(eta, centre),
            delta: (0.25 * d2).sqrt(),
            rms_radius: (0.25 * r2).sqrt(),
            speed,
        }
    }
}

/// |(p + r)/(p - r) / Kp - 1|: the deviation of the ratio of the principal stresses -p -+ r.
pub fn ratio_deviation(p: f64, radius: f64, kp: f64) -> f64 {
    ((p + radius) / (p - radius) / kp - 1.0).abs()
}

/// The round-off bound of a plastic cell's deviation: [`ROUND_OFF_FACTOR`] eps times the
/// relative uncertainty of its Delta, (|u| + |v| summed over the corners)/(dx Delta), plus one.
pub fn roundoff_bound(c: &CellStress, dx: f64) -> f64 {
    ROUND_OFF_FACTOR * f64::EPSILON * (1.0 + c.speed / (dx * c.delta))
}

/// What a census of plastic cells found.
#[derive(Debug, Clone, Default)]
pub struct Census {
    /// Cells with ice (p > 0) among those looked at.
    pub ice: usize,
    /// Of those, Delta <= margin x floor (viscous, the threshold regime of Eq. 2.7).
    pub viscous: usize,
    /// Plastic cells: |ratio of the RMS circle / Kp - 1|, the circle of the rate-independent
    /// stress (the stress less the shock viscosity's q).
    pub deviations: Vec<f64>,
    /// Plastic cells under compression (q > 0), and the deviation of the ratio of their full
    /// stress's RMS circle (q included: inside the cone, below Kp).
    pub compressing: usize,
    pub full_deviations: Vec<f64>,
    /// The same divided by the cell's round-off bound.
    pub in_bounds: Vec<f64>,
    /// Gauss points of plastic cells whose own ratio is within [`RATIO_TOLERANCE`] of Kp, and
    /// the number of such points.
    pub points_within: usize,
    pub points: usize,
    /// Plastic cells whose centre stress has its ratio within [`RATIO_TOLERANCE`] of Kp.
    pub centres_within: usize,
}

impl Census {
    pub fn plastic(&self) -> usize {
        self.deviations.len()
    }
    pub fn max(&self) -> f64 {
        self.deviations.iter().cloned().fold(f64::NAN, f64::max)
    }
    pub fn max_in_bounds(&self) -> f64 {
        self.in_bounds.iter().cloned().fold(f64::NAN, f64::max)
    }
    pub fn p99(&self) -> f64 {
        quantile(&self.deviations, 0.99)
    }
    pub fn within(&self, tol: f64) -> f64 {
        fraction(self.deviations.iter().filter(|&&d| d <= tol).count(), self.deviations.len())
    }
    pub fn points_fraction(&self) -> f64 {
        fraction(self.points_within, self.points)
    }
    pub fn centres_fraction(&self) -> f64 {
        fraction(self.centres_within, self.plastic())
    }
    pub fn full_median(&self) -> f64 {
        quantile(&self.full_deviations, 0.5)
    }
}

fn fraction(n: usize, of: usize) -> f64 {
    if of == 0 {
        f64::NAN
    } else {
        n as f64 / of as f64
    }
}

/// Census of the plastic cells of `sim`'s grid at the `fields` (velocities, viscosities) with
/// the friction `sin_phi` (the scene's, not the solver's: that is what is checked).
/// `keep(i, j)` selects the cells to look at.
pub fn census(
    sim: &Simulation,
    state: &State,
    sin_phi: f64,
    fields: CensusFields,
    keep: impl Fn(usize, usize) -> bool,
    into: &mut Census,
) {
    let CensusFields { velocity, eta, zeta } = fields;
    let kp = (1.0 + sin_phi) / (1.0 - sin_phi);
    let g = sim.grid();
    for i in 0..g.nx {
        for j in 0..g.ny {
            let c = g.cell(i, j);
            let p = state.pressure[c];
            if p <= 0.0 || !keep(i, j) {
                continue;
            }
            into.ice += 1;
            let s = CellStress::of(sim, i, j, velocity, CellLoad { p, eta: eta[c], zeta: zeta[c] });
            if !sim.rheology().is_plastic(s.delta, PLASTIC_MARGIN) {
                into.viscous += 1;
                continue;
            }
            // The rate-independent part's circle is centred at -p, the full stress's at
            // -(p + q) (measured on the full stress, for the evidence); the radius R is what is
            // checked.
            let mean = (0..4).map(|k| s.full(k).mohr().0).sum::<f64>() / 4.0;
            let d = ratio_deviation(p, s.rms_radius, kp);
            into.deviations.push(d);
            into.in_bounds.push(d / roundoff_bound(&s, g.dx));
            if s.q > 0.0 {
                into.compressing += 1;
                into.full_deviations.push(ratio_deviation(-mean, s.rms_radius, kp));
            }
            for t in &s.points {
                let r = t.mohr().1;
                into.points += 1;
                into.points_within += usize::from(ratio_deviation(p, r, kp) <= RATIO_TOLERANCE);
            }
            let r = s.centre.mohr().1;
            into.centres_within += usize::from(ratio_deviation(p, r, kp) <= RATIO_TOLERANCE);
        }
    }
}

/// The cell viscosities eta = p sin(phi)/max(Delta, floor) of velocities (u, v), evaluated by the
/// harness (Delta from the Gauss points) with the scene's sin(phi).
fn viscosities_of(sim: &Simulation, state: &State, sin_phi: f64, u: &[f64], v: &[f64]) -> Vec<f64> {
    let g = sim.grid();
    let mut eta = vec![0.0; g.cells()];
    for i in 0..g.nx {
        for j in 0..g.ny {
            let c = g.cell(i, j);
            let p = state.pressure[c];
            if p > 0.0 {
                let d = CellStress::of(sim, i, j, Velocity { u, v }, CellLoad { p, eta: 0.0, zeta: 0.0 }).delta;
                eta[c] = p * sin_phi / d.max(sim.rheology().delta_floor);
            }
        }
    }
    eta
}

/// Why the one-step probe of the lagged census could not be taken.
#[derive(Debug, thiserror::Error)]
enum ProbeError {
    #[error(transparent)]
    Run(#[from] RunError),
    #[error("the run ended before step {0}")]
    EndedBefore(usize),
}

/// The step from `state` taken with at most `k` pseudo-iterations, on a copy; returns the new
/// state and the simulation that took it (its pressure is the step's). One step from a given
/// state, not a run: `Simulation::step` itself rather than `run_with`.
fn step_capped(scene: &Scene, state: &State, k: u32) -> Result<(Simulation, State, u32, bool, f64), ProbeError> {
    let scene = runner::set(scene, &format!("solver.max_pseudo_iterations={k}"));
    let (mut sim, _) = Simulation::new(&scene)?;
    let mut s = state.clone();
    let rec = sim.step(&mut s)?;
    let m = &rec.diagnostics.momentum;
    Ok((sim, s, m.pseudo_iterations, m.converged, m.residual))
}

/// Lagged census of one step from `state` capped at `k` iterations: the velocity u^(m) of the
/// m <= k iterations the step took, with eta from u^(m-1) (the same step capped at m - 1: the
/// step is a function of the state alone, so that is the same iteration stopped one earlier).
/// Lagging by the iterations actually taken, not by the cap, keeps the census honest when the
/// step converges before the cap.
fn lagged(scene: &Scene, state: &State, k: u32) -> Result<(Census, u32, bool, f64), ProbeError> {
    let (sim, after, iters, converged, residual) = step_capped(scene, state, k)?;
    let (ul, vl) = if iters <= 1 {
        (state.u.clone(), state.v.clone())
    } else {
        let (_, prev, ..) = step_capped(scene, state, iters - 1)?;
        (prev.u, prev.v)
    };
    let sin_phi = scene.rheology.sin_phi();
    let eta = viscosities_of(&sim, &after, sin_phi, &ul, &vl);
    let mut c = Census::default();
    let velocity = Velocity { u: &after.u, v: &after.v };
    census(
        &sim,
        &after,
        sin_phi,
        CensusFields { velocity, eta: &eta, zeta: sim.shock_viscosity() },
        |_, _| true,
        &mut c,
    );
    Ok((c, iters, converged, residual))
}

/// Run `scene` for all but its last step and return the state before the last step.
fn state_before_last(scene: &Scene) -> Result<State, ProbeError> {
    let last = scene.steps().saturating_sub(1);
    if last == 0 {
        return Ok(Simulation::new(scene).map(|(_, state)| state)?);
    }
    let mut before = None;
    Simulation::run_with(scene, |_, state, _| {
        if state.step < last {
            return ControlFlow::Continue(());
        }
        before = Some(state.clone());
        ControlFlow::Break(())
    })
    .map_err(|stopped| stopped.error)?;
    before.ok_or(ProbeError::EndedBefore(last))
}

pub fn check(level: Level) -> Vec<CheckResult> {
    vec![yield_surface(level), balanced_vs_iterations(level), uniaxial(level)]
}

/// The friction angles of `yield_surface` (deg).
pub const FRICTION_ANGLES: [f64; 4] = [30.0, 35.0, 40.0, 45.0];

/// Claim `yield_surface` on the base case of `level` at [`FRICTION_ANGLES`].
pub fn yield_surface(level: Level) -> CheckResult {
    yield_surface_of(level, &FRICTION_ANGLES, 1.0)
}

/// Claim `yield_surface` with the census's sin(phi) scaled by `sin_phi_scale` (1 for the
/// claim; a test perturbs it to show that the claim fails when the stress and the solver's
/// eta disagree on sin(phi)).
pub fn yield_surface_of(level: Level, angles: &[f64], sin_phi_scale: f64) -> CheckResult {
    let mut t = Table::new(&[
        "phi_deg",
        "Kp",
        "ice_cells",
        "plastic",
        "viscous",
        "max_dev",
        "max_dev_over_roundoff",
        "points_within_1pc",
        "centres_within_1pc",
        "compressing",
        "full_stress_median_dev_compressing",
        "unconverged_steps",
        "status",
    ]);
    let mut worst: f64 = 0.0;
    let mut worst_dev: f64 = 0.0;
    let mut notes = Vec::new();
    let (mut all_completed, mut all_converged, mut any_plastic) = (true, true, true);
    for &phi in angles {
        let scene = runner::set(&runner::base_case(level), &format!("rheology.friction_angle_deg={phi}"));
        let sin_phi = scene.rheology.sin_phi() * sin_phi_scale;
        let mut cen = Census::default();
        let run = runner::run_observed(&scene, |sim, state, _| {
            let velocity = Velocity { u: &state.u, v: &state.v };
            let fields = CensusFields { velocity, eta: sim.eta(), zeta: sim.shock_viscosity() };
            census(sim, state, sin_phi, fields, |_, _| true, &mut cen);
        });
        let m = cen.max_in_bounds();
        any_plastic &= cen.plastic() > 0;
        worst = worst.max(if m.is_nan() { f64::INFINITY } else { m });
        worst_dev = worst_dev.max(cen.max());
        all_completed &= run.completed();
        all_converged &= run.summary.unconverged_solves == 0;
        if !run.completed() {
            notes.push(format!("phi = {phi}: run stopped: {}", run.status()));
        }
        t.push(vec![
            phi.into(),
            passive_ratio(phi).into(),
            cen.ice.into(),
            cen.plastic().into(),
            cen.viscous.into(),
            cen.max().into(),
            m.into(),
            cen.points_fraction().into(),
            cen.centres_fraction().into(),
            cen.compressing.into(),
            cen.full_median().into(),
            run.summary.unconverged_solves.into(),
            run.status().into(),
        ]);
    }
    let mut r = CheckResult::new(
        CHECK,
        "stress_ratio.yield_surface",
        "In every plastic cell (Delta > 10 x floor, ice present) of every step of the converged reduced base case at phi = 30, 35, 40, 45 deg, the stress the momentum equation integrates (-(p + q) I + eta (2e - tr e I) at the Gauss points, with the solver's eta and shock viscosity q), less its shock-viscosity part q I, has the principal stresses -p -+ R of its RMS Mohr circle in the ratio (1 + sin phi)/(1 - sin phi).",
        "max over cells, steps and phi of |((p + R)/(p - R))/Kp - 1| in units of the cell's round-off bound",
        worst,
        Expected::AtMost { bound: 1.0 },
        "round-off: R = eta Delta = p sin(phi) exactly in the cell-mean formulation; the bound is 16 eps (1 + sum |u| / (dx Delta)), the uncertainty of Delta from differences of velocities, amplified <= 2.9 by the ratio",
    )
    .with_rounding(Rounding::RoundOff)
    .with_evidence(t)
    .metric("max_deviation", worst_dev)
    .require(all_completed, "a run stopped early")
    .require(all_converged, "a step ended above the solver tolerance: its stress is not in balance")
    .require(any_plastic, "no plastic cell was found for some phi");
    r.notes.extend(notes);
    r
}

/// Claim `balanced`: the deviation with eta lagged one iterate, for k = 1, 2, 4, ... iterations.
pub fn balanced_vs_iterations(level: Level) -> CheckResult {
    let scene = runner::base_case(level);
    let ks: &[u32] = match level {
        Level::Test | Level::Quick => &[1, 2, 4, 8, 16],
        _ => &[1, 2, 4, 8, 16, 32],
    };
    let mut t = Table::new(&[
        "k",
        "iterations",
        "converged",
        "residual_m_s",
        "ice_cells",
        "plastic",
        "viscous",
        "max_dev",
        "p99_dev",
        "within_1pc",
    ]);
    let mut last_p99 = f64::NAN;
    let mut first_p99 = f64::NAN;
    let mut last_converged = false;
    let mut notes = Vec::new();
    match state_before_last(&scene) {
        Err(e) => notes.push(format!("the prefix run stopped: {e}")),
        Ok(state) => {
            for &k in ks {
                match lagged(&scene, &state, k) {
                    Ok((c, iters, conv, res)) => {
                        let p99 = c.p99();
                        if first_p99.is_nan() {
                            first_p99 = p99;
                        }
                        last_p99 = p99;
                        last_converged = conv;
                        t.push(vec![
                            k.into(),
                            iters.into(),
                            conv.into(),
                            res.into(),
                            c.ice.into(),
                            c.plastic().into(),
                            c.viscous.into(),
                            c.max().into(),
                            p99.into(),
                            c.within(RATIO_TOLERANCE).into(),
                        ]);
                    }
                    Err(e) => {
                        notes.push(format!("k = {k}: step failed: {e}"));
                        last_p99 = f64::NAN;
                    }
                }
            }
        }
    }
    let kmax = *ks.last().expect("non-empty");
    let mut r = CheckResult::new(
        CHECK,
        "stress_ratio.balanced",
        "With eta lagged one nonlinear iterate (from u^(m-1), velocity u^(m), m the iterations the step took under a cap k) the RMS principal-stress ratio of the plastic cells is Kp within 1 % for 99 % of the cells at the last step of the reduced base case, at the largest cap, where the step has converged.",
        &format!("99th percentile of |((p + R)/(p - R))/Kp - 1| at the cap k = {kmax}"),
        last_p99,
        Expected::AtMost { bound: RATIO_TOLERANCE },
        "1 % on the ratio; near the fixed point the last iterate changes little, so eta lagged by it is nearly that of the final velocity",
    )
    .with_evidence(t)
    .with_rounding(Rounding::RoundOff)
    .metric("p99_at_k1", first_p99)
    .metric("p99_at_kmax", last_p99)
    .metric("phi_deg", scene.rheology.friction_angle_deg)
    .note(format!(
        "t = {} s (the last step of the reduced base case), phi = {} deg",
        scene.time.duration, scene.rheology.friction_angle_deg
    ))
    .require(last_converged, format!("the step has not converged within k = {kmax}"));
    r.notes.extend(notes);
    r
}

/// The uniaxial set-up: a 100 m wide, 600 m long channel blocked by a 100 m square at its
/// downstream end (x from 0 to 100 m); ice from the wall to the upstream end, concentration 0.8,
/// 5 particles per cell at concentration 1 (= 4 per cell, a 2 x 2 lattice aligned with the
/// cells, so the mapped concentration is uniform across y); 10 m cells.
pub fn uniaxial_scene(level: Level) -> Scene {
    use icepic_solver::scene::{Shape, Structure, Structures};
    runner::scene_with(|s| {
        s.domain.length = 600.0;
        s.domain.width = 100.0;
        s.domain.cell_size = 10.0;
        s.structure = Structures::One(Structure { shape: Shape::Square, width: 100.0, center: [50.0, 50.0] });
        s.ice.x_min = 100.0;
        s.ice.x_max = 600.0;
        s.ice.particles_per_cell = 5.0;
        s.time.duration = match level {
            Level::Test | Level::Quick => 20.0,
            Level::Standard | Level::Full => 60.0,
        };
    })
}

/// Claim `uniaxial`: sigma_xx / sigma_yy = Kp in the compressing plastic cells away from the
/// ends, with the cell-mean stress of the solver's eta.
pub fn uniaxial(level: Level) -> CheckResult {
    let scene = uniaxial_scene(level);
    let kp = passive_ratio(scene.rheology.friction_angle_deg);
    let g = Simulation::new(&scene).map(|(s, _)| *s.grid()).ok();
    // Away from the ends: not the two columns next to the wall, not the last four upstream
    // columns (the ice edge recedes there; no ice enters at x = length).
    let (nx, wall_col) = g.map_or((0, 0), |g| (g.nx, (100.0 / g.dx).round() as usize));
    let keep = move |i: usize, _j: usize| i >= wall_col + 2 && i + 4 < nx;
    let mut deviations = Vec::new();
    let mut full = Vec::new();
    let (mut ice, mut viscous) = (0usize, 0usize);
    let mut max_v: f64 = 0.0;
    let run = runner::run_observed(&scene, |sim, state, _| {
        let g = sim.grid();
        for i in 0..g.nx {
            for j in 0..g.ny {
                let c = g.cell(i, j);
                let p = state.pressure[c];
                if p <= 0.0 || !keep(i, j) {
                    continue;
                }
                ice += 1;
                let velocity = Velocity { u: &state.u, v: &state.v };
                let s = CellStress::of(
                    sim,
                    i,
                    j,
                    velocity,
                    CellLoad { p, eta: sim.eta()[c], zeta: sim.shock_viscosity()[c] },
                );
                let ux = gradient_at(sim, i, j, &state.u, &state.v, 0.5, 0.5)[0];
                if !sim.rheology().is_plastic(s.delta, PLASTIC_MARGIN) || ux >= 0.0 {
                    viscous += usize::from(!sim.rheology().is_plastic(s.delta, PLASTIC_MARGIN));
                    continue;
                }
                // The cell mean of the deviator (the mean of the Gauss points) and of the stress:
                // the rate-independent part -p I + s, the full one -(p + q) I + s.
                let mean = |f: fn(&Tensor) -> f64| s.points.iter().map(f).sum::<f64>() / 4.0;
                let (sxx, syy) = (mean(|t| t.xx), mean(|t| t.yy));
                deviations.push(((sxx - p) / (syy - p) / kp - 1.0).abs());
                if s.q > 0.0 {
                    full.push(((sxx - p - s.q) / (syy - p - s.q) / kp - 1.0).abs());
                }
            }
        }
        max_v = state.v.iter().fold(max_v, |m, v| m.max(v.abs()));
    });
    let measured = deviations.iter().cloned().fold(f64::NAN, f64::max);
    let mut t = Table::new(&[
        "ice_cells",
        "compressing_plastic",
        "viscous",
        "max_dev",
        "p99_dev",
        "with_q",
        "full_stress_median_dev",
        "max_abs_v_m_s",
    ]);
    t.push(vec![
        ice.into(),
        deviations.len().into(),
        viscous.into(),
        measured.into(),
        quantile(&deviations, 0.99).into(),
        full.len().into(),
        quantile(&full, 0.5).into(),
        max_v.into(),
    ]);
    CheckResult::new(
        CHECK,
        "stress_ratio.uniaxial",
        "Ice driven against a wall spanning a narrow channel is in the passive state: in every compressing plastic cell away from the ends, the cell-mean rate-independent stress (the stress less the shock viscosity's isotropic q) with the solver's eta has sigma_xx/sigma_yy = (1+sin phi)/(1-sin phi).",
        "max over cells and steps of |(sigma_xx/sigma_yy)/Kp - 1|",
        measured,
        Expected::AtMost { bound: 1e-9 },
        "the set-up is uniform across y, so e_xy and v are round-off; the deviation is quadratic in e_xy/Delta; 1e-9 allows e_xy/Delta up to 3e-5",
    )
    .with_rounding(Rounding::RoundOff)
    .with_evidence(t)
    .metric("max_abs_v_m_s", max_v)
    .metric("full_stress_median_dev_with_q", quantile(&full, 0.5))
    .metric("unconverged_steps", run.summary.unconverged_solves as f64)
    .require(run.completed(), format!("run stopped: {}", run.status()))
    .require(run.summary.unconverged_solves == 0, "a step ended above the solver tolerance")
    .require(!deviations.is_empty(), "no compressing plastic cell away from the ends")
}
