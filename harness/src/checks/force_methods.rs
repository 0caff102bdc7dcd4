//! The two force methods against each other where they must agree: on a structure that spans
//! the channel wall to wall, the paper's line force (method (b), the mean of -sigma_xx along the
//! upstream face times the width: [`icepic_solver::force::line_force_and_max_stress`]) equals
//! the reaction at the masked nodes (method (a): [`icepic_solver::force::mask_reaction`]), to
//! round-off, at every step.
//!
//! Why. Method (a) sums the stress-divergence force of every cell on its masked corners
//! ([`icepic_solver::stress_divergence::nodal_forces`]). A cell with all four corners masked
//! adds nothing to the sum (its four corner forces sum to zero: the corner signs do). On a wall
//! to wall structure whose upstream face lies on a node line, the only other cells with masked
//! corners are the face column's, and each has exactly its two left corners (0,0), (0,1)
//! masked. Over those two corners the signs sum to a_x = -2, a_y = 0, s = 0, so the shear and
//! hourglass terms cancel within the cell and its x force is half dx (-2) (p - eta (u_x - v_y))
//! = dx sigma_xx, its y force dx sigma_xy: Fx(a) = -sum_j dx sigma_xx,j and Fy(a) = sum_j dx
//! sigma_xy,j, the rheology's stress plus the shock viscosity's q. Method (b) takes the same
//! column (all ny rows: the face spans the channel) and the presented width ny dx, so Fx(b) =
//! (ny dx / ny) sum_j (-sigma_xx,j): the same sum. With the paper's law the tension cut-off of
//! method (b)'s stress never binds at the solved viscosity (eta Delta_c <= p sin phi < p,
//! [`icepic_solver::rheology`]), so both read one stress (with tau > 0 it can bind, and then
//! the two differ: [`super::tension_cutoff`]). Where the structure leaves a gap at
//! a wall, or on any structure narrower than the channel, the flanks' shear and the cells
//! beside the face enter (a) and not (b): the relation is exact only wall to wall, and a
//! uniform compressed state is not needed (the shear cancels cell by cell).
//!
//! Set-up: the paper's one-dimensional jam ([`super::jam::scene`]: a square as wide as the
//! 240 m channel, 20 m cells, 20 particles per cell, dt = 1 s), 10 s at the test level and 30
//! s above, the ice compacting against the face from the first step.
//!
//! Tolerance: both are sums of at most n = 4 (ny + 1) nodal terms each bounded by the column's
//! scale S = dx sum_j (p_j + q_j + |sigma_xx,j| + |sigma_xy,j|) (four corner terms a cell);
//! recursive summation errs by at most gamma_n = n eps / (1 - n eps) of the sum of the
//! magnitudes (Higham, Accuracy and Stability of Numerical Algorithms, 2002, section 4.2), so
//! |F(a) - F(b)| <= 2 gamma_n 4 S per component and step. The claim asks for the worst ratio
//! over the steps and components within 1.
//!
//! The solver runs `solver_scene`, the claim's line the structure of `nominal`: the same
//! scene, except in a planted-defect test, which gives the solver a structure that leaves a
//! gap at the walls and must see the claim fail.

use icepic_solver::force::{self, CellStress};
use icepic_solver::shock_viscosity;
use icepic_solver::strain::Gradients;
use icepic_solver::{Scene, Simulation};

use super::jam::{self, JamParameters, JamResolution};
use crate::check::runner::Level;
use crate::check::{CheckResult, Expected, Table};

const CHECK: &str = "force_methods";

/// The paper's jam on 20 m cells, run for 10 s (test) or 30 s.
pub fn scene(level: Level) -> Scene {
    let duration = match level {
        Level::Test => 10.0,
        _ => 30.0,
    };
    let r = JamResolution { cell_size: 20.0, particles_per_cell: 20.0, dt: 1.0, duration };
    jam::scene(&JamParameters::paper(), &r)
}

pub fn check(level: Level) -> Vec<CheckResult> {
    let s = scene(level);
    vec![wall_to_wall(&s, &s)]
}

/// The claim for the run of `solver_scene` with method (b) taken along the structure of
/// `nominal`.
pub fn wall_to_wall(solver_scene: &Scene, nominal: &Scene) -> CheckResult {
    let mut t = Table::new(&["t_s", "fx_mask_N", "fx_line_N", "fy_mask_N", "fy_line_N", "bound_N"]);
    let (mut worst, mut worst_abs, mut max_fx, mut steps) = (0.0f64, 0.0f64, 0.0f64, 0usize);
    let mut error = None;
    match Simulation::new(solver_scene) {
        Err(e) => error = Some(e.to_string()),
        Ok((mut sim, mut state)) => {
            let g = *sim.grid();
            let n = solver_scene.steps();
            let every = (n / 10).max(1);
            for k in 0..n {
                let rec = match sim.step(&mut state) {
                    Ok(r) => r,
                    Err(e) => {
                        error = Some(e.to_string());
                        break;
                    }
                };
                let cells = CellStress { pressure: &state.pressure, eta: sim.eta(), zeta: sim.shock_viscosity() };
                let (fx_b, fy_b, _) = force::line_force_and_max_stress(
                    &g,
                    sim.rheology(),
                    nominal.structures(),
                    sim.mask(),
                    cells,
                    (&state.u, &state.v),
                );
                // The column's scale S (module docs).
                let mut scale = 0.0;
                for s in nominal.structures() {
                    let (col, rows) = force::face_line(&g, s);
                    for j in rows {
                        let c = g.cell(col, j);
                        let grad = Gradients::of_cell(&g, col, j, &state.u, &state.v);
                        let st = sim.rheology().stress(state.pressure[c], sim.eta()[c], &grad);
                        let q = shock_viscosity::stress(sim.shock_viscosity()[c], &grad);
                        scale += g.dx * (state.pressure[c] + q.abs() + (st.xx - q).abs() + st.xy.abs());
                    }
                }
                let terms = 4.0 * (g.ny as f64 + 1.0);
                let gamma = terms * f64::EPSILON / (1.0 - terms * f64::EPSILON);
                let bound = 2.0 * gamma * 4.0 * scale;
                let (fx, fy) = (rec.force.fx, rec.force.fy);
                let diff = (fx - fx_b).abs().max((fy - fy_b).abs());
                worst = worst.max(if bound > 0.0 { diff / bound } else { f64::INFINITY * diff });
                worst_abs = worst_abs.max(diff);
                max_fx = max_fx.max(fx.abs());
                steps += 1;
                if k % every == every - 1 {
                    t.push(vec![rec.force.t.into(), fx.into(), fx_b.into(), fy.into(), fy_b.into(), bound.into()]);
                }
            }
        }
    }
    CheckResult::new(
        CHECK,
        "force_methods.wall_to_wall",
        "On a structure spanning the channel wall to wall, the paper's line force along the upstream face (method (b)) equals the mask reaction (method (a)) in both components at every step.",
        "max over steps and components of |F_mask - F_line| / the step's round-off bound",
        worst,
        Expected::AtMost { bound: 1.0 },
        "the two are one sum over the face column (derived in force_methods.rs); recursive summation of n = 4 (ny + 1) terms errs by at most gamma_n times their magnitudes (Higham 2002, 4.2)",
    )
    .with_evidence(t)
    .metric("max_abs_difference_N", worst_abs)
    .metric("max_fx_N", max_fx)
    .require(error.is_none(), format!("run stopped: {}", error.clone().unwrap_or_default()))
    .require(steps > 0, "no step ran")
    .require(max_fx > 0.0, "no force on the structure: the scene does not test the relation")
}
