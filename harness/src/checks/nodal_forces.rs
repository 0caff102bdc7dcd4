//! A manufactured solution for the 2-D stress of the momentum step: smooth u, v and p on a
//! square, the viscosity of Eq. 2.6 from them, and the solver's cell stresses and nodal forces
//! against the continuous stress and its divergence, on 32, 64 and 128 cells a side.
//!
//! The 1-D checks (the jam, the shear layer, free drift) each see one strain-rate component.
//! Here every term of the stress is non-zero and varies in both directions: the shear
//! sigma_xy = eta (u_y + v_x), the cross terms (v_y in the u equation, u_x in the v
//! equation) and the pressure gradient; the hourglass terms enter Delta and the forces at the
//! scheme's order.
//!
//! Fields (L = 100 m, U = 0.1 m/s, p0 = 10 kN/m, phi = 40 deg):
//!   u = U [3 x/L + 0.3 sin(2 pi x/L) cos(pi y/L)],  v = U [-3 y/L + 0.3 cos(pi x/L) sin(2 pi y/L)],
//!   p = p0 [1 + 0.4 sin(pi x/L + 0.3) cos(pi y/L)],
//! so that u_x - v_y >= U (6 - 1.2 pi)/L > 0: Delta stays at least 2.2e-3 1/s, far above the
//! floor, and eta = p sin(phi)/Delta is smooth. The reference stress is
//!   sigma_xx = -p + eta (u_x - v_y), sigma_yy = -p - eta (u_x - v_y), sigma_xy = eta (u_y + v_x)
//! (zeta = 0, tension positive) with the gradients in closed form; its divergence at a node is
//! taken by fourth-order central differences of that closed form with a step of L / 1000
//! (truncation ~1e-12 and round-off ~1e-13 of the divergence: far below the scheme's errors).
//! A node's force is the cell-area integral of the divergence, so the solver's force over dx^2
//! is compared with it at every node that has four cells.
//!
//! Claims (each the observed order of the finest pair of grids, against the scheme's formal
//! order 2 with the customary 10 % allowance for the next term of the error at these sizes):
//! - `force_order`: the nodal forces (max norm over interior nodes, both components);
//! - `stress_order`: the cell stresses at the cell centres (max norm, all three components).

use icepic_solver::grid::Grid;
use icepic_solver::rheology::{viscosities, MohrCoulomb};
use icepic_solver::scene::Rheology;
use icepic_solver::strain::Gradients;
use icepic_solver::stress_divergence::nodal_forces;

use crate::check::runner::Level;
use crate::check::{CheckResult, Expected, Table};

const CHECK: &str = "nodal_forces";
const L: f64 = 100.0;
const U: f64 = 0.1;
const P0: f64 = 1e4;
const PHI_DEG: f64 = 40.0;
/// Cells a side.
pub const CELLS: [usize; 3] = [32, 64, 128];
/// The smallest observed order accepted: 90 % of the formal order 2.
pub const MIN_ORDER: f64 = 1.8;

/// The manufactured fields and their gradients, in closed form.
struct Fields {
    sin_phi: f64,
}

impl Fields {
    fn velocity(&self, x: f64, y: f64) -> (f64, f64) {
        let (a, b) = (std::f64::consts::PI * x / L, std::f64::consts::PI * y / L);
        (U * (3.0 * x / L + 0.3 * (2.0 * a).sin() * b.cos()), U * (-3.0 * y / L + 0.3 * a.cos() * (2.0 * b).sin()))
    }

    /// (u_x, u_y, v_x, v_y).
    fn gradients(&self, x: f64, y: f64) -> [f64; 4] {
        let k = std::f64::consts::PI / L;
        let (a, b) = (k * x, k * y);
        [
            U * (3.0 / L + 0.6 * k * (2.0 * a).cos() * b.cos()),
            U * (-0.3 * k * (2.0 * a).sin() * b.sin()),
            U * (-0.3 * k * a.sin() * (2.0 * b).sin()),
            U * (-3.0 / L + 0.6 * k * a.cos() * (2.0 * b).cos()),
        ]
    }

    fn pressure(&self, x: f64, y: f64) -> f64 {
        let k = std::f64::consts::PI / L;
        P0 * (1.0 + 0.4 * (k * x + 0.3).sin() * (k * y).cos())
    }

    /// (sigma_xx, sigma_yy, sigma_xy), N/m.
    fn stress(&self, x: f64, y: f64) -> [f64; 3] {
        let [ux, uy, vx, vy] = self.gradients(x, y);
        let (d, s) = (ux - vy, uy + vx);
        let p = self.pressure(x, y);
        let eta = p * self.sin_phi / d.hypot(s);
        [-p + eta * d, -p - eta * d, eta * s]
    }

    /// The divergence of the stress (N/m^2) by fourth-order central differences.
    fn divergence(&self, x: f64, y: f64) -> (f64, f64) {
        let h = L * 1e-3;
        let d = |f: &dyn Fn(f64) -> f64| (f(-2.0 * h) - 8.0 * f(-h) + 8.0 * f(h) - f(2.0 * h)) / (12.0 * h);
        let sxx_x = d(&|e| self.stress(x + e, y)[0]);
        let sxy_y = d(&|e| self.stress(x, y + e)[2]);
        let sxy_x = d(&|e| self.stress(x + e, y)[2]);
        let syy_y = d(&|e| self.stress(x, y + e)[1]);
        (sxx_x + sxy_y, sxy_x + syy_y)
    }
}

/// The errors on one grid: max over interior nodes of |f / dx^2 - div sigma| over the max of
/// |div sigma|, and max over cells of |sigma_h - sigma| over the max of |sigma|.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Errors {
    pub cells: usize,
    pub force: f64,
    pub stress: f64,
}

/// The solver's stresses and forces of the manufactured fields on `n` x `n` cells.
pub fn errors(n: usize) -> Errors {
    let r = Rheology { friction_angle_deg: PHI_DEG, ..Rheology::default() };
    let f = Fields { sin_phi: r.sin_phi() };
    let grid = Grid::new(n, n, L / n as f64);
    let (mut u, mut v) = (vec![0.0; grid.nodes()], vec![0.0; grid.nodes()]);
    for i in 0..=grid.nx {
        for j in 0..=grid.ny {
            let (x, y) = grid.node_xy(i, j);
            (u[grid.node(i, j)], v[grid.node(i, j)]) = f.velocity(x, y);
        }
    }
    let mut p = vec![0.0; grid.cells()];
    for i in 0..grid.nx {
        for j in 0..grid.ny {
            let (x, y) = grid.cell_xy(i, j);
            p[grid.cell(i, j)] = f.pressure(x, y);
        }
    }
    let mc = MohrCoulomb::new(&r, 0.0);
    let mut eta = vec![0.0; grid.cells()];
    viscosities(&grid, &mc, &p, &u, &v, &mut eta);
    let (mut fu, mut fv) = (vec![0.0; grid.nodes()], vec![0.0; grid.nodes()]);
    nodal_forces(&grid, &p, &eta, &u, &v, &mut fu, &mut fv);
    let area = grid.dx * grid.dx;
    let (mut worst, mut scale) = (0.0f64, 0.0f64);
    for i in 1..grid.nx {
        for j in 1..grid.ny {
            let (x, y) = grid.node_xy(i, j);
            let (dx, dy) = f.divergence(x, y);
            let k = grid.node(i, j);
            worst = worst.max((fu[k] / area - dx).abs()).max((fv[k] / area - dy).abs());
            scale = scale.max(dx.abs()).max(dy.abs());
        }
    }
    let (mut worst_s, mut scale_s) = (0.0f64, 0.0f64);
    for i in 0..grid.nx {
        for j in 0..grid.ny {
            let (x, y) = grid.cell_xy(i, j);
            let c = grid.cell(i, j);
            let s = mc.stress(p[c], eta[c], &Gradients::of_cell(&grid, i, j, &u, &v));
            let e = f.stress(x, y);
            for (a, b) in [s.xx, s.yy, s.xy].iter().zip(e) {
                worst_s = worst_s.max((a - b).abs());
                scale_s = scale_s.max(b.abs());
            }
        }
    }
    Errors { cells: n, force: worst / scale, stress: worst_s / scale_s }
}

/// The observed order of two errors on grids a factor 2 apart.
fn order(coarse: f64, fine: f64) -> f64 {
    (coarse / fine).log2()
}

pub fn check(_level: Level) -> Vec<CheckResult> {
    let e: Vec<Errors> = CELLS.iter().map(|&n| errors(n)).collect();
    let mut t = Table::new(&["cells", "dx_m", "force_error_rel", "force_order", "stress_error_rel", "stress_order"]);
    for (k, x) in e.iter().enumerate() {
        let (fo, so) = if k == 0 {
            (f64::NAN, f64::NAN)
        } else {
            (order(e[k - 1].force, x.force), order(e[k - 1].stress, x.stress))
        };
        t.push(vec![
            x.cells.into(),
            (L / x.cells as f64).into(),
            x.force.into(),
            fo.into(),
            x.stress.into(),
            so.into(),
        ]);
    }
    let (a, b) = (e[1], e[2]);
    let why =
        "the scheme's formal order 2 (centred differences of smooth fields), less 10 % for the next term of the error";
    vec![
        CheckResult::new(
            CHECK,
            "nodal_forces.force_order",
            "The nodal forces of a smooth 2-D stress (shear, cross terms, pressure gradient) converge to its divergence at second order.",
            "observed order of max |f/dx^2 - div sigma| / max |div sigma| over interior nodes, 64 to 128 cells",
            order(a.force, b.force),
            Expected::AtLeast { bound: MIN_ORDER },
            why,
        )
        .with_evidence(t.clone())
        .metric("force_error_finest", b.force),
        CheckResult::new(
            CHECK,
            "nodal_forces.stress_order",
            "The cell stresses of a smooth 2-D velocity and pressure (Eq. 2.6 viscosity) converge to the continuous stress at second order.",
            "observed order of max |sigma_h - sigma| / max |sigma| over cell centres, 64 to 128 cells",
            order(a.stress, b.stress),
            Expected::AtLeast { bound: MIN_ORDER },
            why,
        )
        .with_evidence(t)
        .metric("stress_error_finest", b.stress),
    ]
}
