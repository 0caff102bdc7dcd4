//! The tension cut-off (section 2.2, [`icepic_solver::rheology::MohrCoulomb::stress`]) in closed
//! form at the run level, where it binds: ice drawn away from a structure.
//!
//! With the paper's law the cut-off cannot bind at the solved viscosity (eta Delta_c <= p sin
//! phi < p). With the viscoplastic regularisation (`rheology.relaxation_time` tau > 0) eta =
//! p (sin phi / Delta + tau), and in extension at Delta > (1 - sin phi) / tau the larger
//! principal stress -p + eta Delta_c would be tensile; the cut-off lowers eta to p / Delta_c, so
//! the principal stresses -p +- eta Delta_c become exactly
//!   sigma_1 = 0,   sigma_2 = -2 p,
//! whatever the strain's direction (in uniaxial extension along x: sigma_xx = 0, sigma_yy = -2p).
//!
//! Set-up: a 400 m x 100 m channel of 20 m cells with a square as wide as the channel at its
//! upstream end (x = 300-400 m) and ice (A = 0.8, h = 1 m, 8 particles per cell) from x = 0 to
//! its downstream face, drifting with the current (0.5 m/s toward -x, the open end x = 0) away
//! from the face, tau = 40 s (the grid study's regularisation). Beside the face the ice is in
//! uniaxial extension at about V / dx = 0.025 1/s, above (1 - sin phi) / tau = 0.0089 1/s. Five
//! steps of 1 s.
//!
//! Claims, read from the run's cell fields after every step (pressure, eta, velocities: the
//! accessors of [`Simulation`]):
//! - `uniaxial_extension`: in every ice cell where the closed form says the cut-off binds
//!   (eta_cf Delta_c > p with eta_cf = p (sin phi / max(Delta, floor) + tau) of the nominal
//!   rheology), the run's eta is eta_cf and the stress the solver reports (method (b), the
//!   recorded fields) has sigma_1 = 0 and sigma_2 = -2 p: the largest of |eta / eta_cf - 1| and
//!   (|sigma_1| + |sigma_2 + 2 p|) / p within 64 eps (a dozen roundings in each of eta, the
//!   stress and its principal values, each at most eps relative to p).
//! - `structure_feels_reported_stress`: the mask reaction (method (a)) of the downstream face
//!   is the face column's reported sigma_xx times dx, summed: the derivation of
//!   [`super::force_methods`] mirrored (the column's right corners are masked, a_x = +2), so
//!   Fx(a) = dx sum_j sigma_xx,j, here 0 where the cut-off binds. Measured: |Fx(a) - dx sum_j
//!   sigma_xx,j| over dx sum_j p_j, within the round-off bound of [`super::force_methods`] (the
//!   column's terms at the run's eta) in the same unit, the largest over the steps. It fails (a
//!   known failure): the momentum solve applies no cut-off to eta's rate part (module docs of
//!   [`icepic_solver::rheology`]), so the structure feels the uncapped sigma_xx = -p + p (sin
//!   phi + tau u_x) > 0, a pull, which the reported stress shows as zero. The metric
//!   `fx_vs_uncapped` is the largest relative difference of Fx(a) from that uncapped closed
//!   form, dx sum_j p_j (sin phi + tau u_x,j - 1).
//!
//! The solver runs `solver_scene`, the closed form uses `nominal`: the same scene, except in a
//! planted-defect test, which gives the solver no cut-off or another tau.

use icepic_solver::scene::{Shape, Structure, Structures};
use icepic_solver::strain::Gradients;
use icepic_solver::{Scene, Simulation};

use crate::check::runner::{self, Level};
use crate::check::{CheckResult, Expected, Rounding, Table};

const CHECK: &str = "tension_cutoff";
/// The relaxation time tau (s): the grid study's regularisation.
pub const RELAXATION_TIME: f64 = 40.0;
/// The bound on both claims' relative errors (module docs).
const ROUND_OFF: f64 = 64.0 * f64::EPSILON;

/// The channel with the wall to wall square at its upstream end and the ice downstream of it
/// (module docs); the same at every level.
pub fn scene(_level: Level) -> Scene {
    runner::scene_with(|s| {
        s.domain.length = 400.0;
        s.domain.width = 100.0;
        s.domain.cell_size = 20.0;
        s.structure = Structures::One(Structure { shape: Shape::Square, width: 100.0, center: [350.0, 50.0] });
        s.ice.x_min = 0.0;
        s.ice.x_max = 300.0;
        s.ice.particles_per_cell = 8.0;
        s.rheology.relaxation_time = RELAXATION_TIME;
        s.time.duration = 5.0;
    })
}

/// What the run measured.
struct Measured {
    /// Worst relative error of eta and of the reported principal stresses in binding cells.
    worst_eta: f64,
    worst_stress: f64,
    binding: usize,
    /// Worst |Fx(a) - dx sum sigma_xx| / (dx sum p) over the steps, and the largest pull (N).
    worst_face: f64,
    /// The largest round-off bound over the steps, in the same unit.
    face_bound: f64,
    max_pull: f64,
    /// The largest |Fx(a) / (dx sum p (sin phi + tau u_x - 1)) - 1| over the steps.
    fx_vs_uncapped: f64,
    unconverged: usize,
    error: Option<String>,
    table: Table,
}

fn measure(solver_scene: &Scene, nominal: &Scene) -> Measured {
    let mut m = Measured {
        worst_eta: 0.0,
        worst_stress: 0.0,
        binding: 0,
        worst_face: 0.0,
        face_bound: 0.0,
        max_pull: 0.0,
        fx_vs_uncapped: 0.0,
        unconverged: 0,
        error: None,
        table: Table::new(&[
            "t_s",
            "binding_cells",
            "face_strain_rate_per_s",
            "fx_mask_N",
            "fx_reported_N",
            "face_pressure_N",
        ]),
    };
    let r = &nominal.rheology;
    let (sin_phi, tau, floor) = (r.sin_phi(), r.relaxation_time, r.e0.max(nominal.solver.delta_min));
    let (mut sim, mut state) = match Simulation::new(solver_scene) {
        Ok(x) => x,
        Err(e) => {
            m.error = Some(e.to_string());
            return m;
        }
    };
    let g = *sim.grid();
    // The face column: the cells whose right corners lie on the face x = 300 m.
    let face_col = (300.0 / g.dx).round() as usize - 1;
    for _ in 0..solver_scene.steps() {
        let rec = match sim.step(&mut state) {
            Ok(r) => r,
            Err(e) => {
                m.error = Some(e.to_string());
                break;
            }
        };
        m.unconverged += usize::from(!rec.diagnostics.momentum.converged);
        let mut binding = 0;
        for i in 0..g.nx {
            for j in 0..g.ny {
                let c = g.cell(i, j);
                let p = state.pressure[c];
                if p <= 0.0 {
                    continue;
                }
                let grad = Gradients::of_cell(&g, i, j, &state.u, &state.v);
                let eta_cf = p * (sin_phi / grad.delta().max(floor) + tau);
                if eta_cf * grad.delta_centre() <= p {
                    continue;
                }
                binding += 1;
                let (s1, s2) = sim.rheology().stress(p, sim.eta()[c], &grad).principal();
                m.worst_eta = m.worst_eta.max((sim.eta()[c] / eta_cf - 1.0).abs());
                m.worst_stress = m.worst_stress.max((s1.abs() + (s2 + 2.0 * p).abs()) / p);
            }
        }
        m.binding += binding;
        let (mut reported, mut pressure, mut scale, mut rate, mut uncapped) = (0.0, 0.0, 0.0, 0.0f64, 0.0);
        for j in 0..g.ny {
            let c = g.cell(face_col, j);
            let grad = Gradients::of_cell(&g, face_col, j, &state.u, &state.v);
            let (p, eta) = (state.pressure[c], sim.eta()[c]);
            reported += g.dx * sim.rheology().stress(p, eta, &grad).xx;
            pressure += g.dx * p;
            scale += g.dx * (p + (eta * (grad.ux - grad.vy)).abs() + (eta * (grad.uy + grad.vx)).abs());
            rate = rate.max(grad.ux);
            uncapped += g.dx * p * (sin_phi + tau * grad.ux - 1.0);
        }
        let fx = rec.force.fx;
        // Recursive summation of n = 4 (ny + 1) nodal terms (force_methods.rs).
        let terms = 4.0 * (g.ny as f64 + 1.0);
        let bound = 2.0 * terms * f64::EPSILON / (1.0 - terms * f64::EPSILON) * 4.0 * scale;
        if pressure > 0.0 {
            m.worst_face = m.worst_face.max((fx - reported).abs() / pressure);
            m.face_bound = m.face_bound.max(bound / pressure);
        }
        m.max_pull = m.max_pull.max(fx);
        if uncapped != 0.0 {
            m.fx_vs_uncapped = m.fx_vs_uncapped.max((fx / uncapped - 1.0).abs());
        }
        m.table.push(vec![
            rec.force.t.into(),
            binding.into(),
            rate.into(),
            fx.into(),
            reported.into(),
            pressure.into(),
        ]);
    }
    m
}

pub fn check(level: Level) -> Vec<CheckResult> {
    let s = scene(level);
    claims(&s, &s)
}

/// The claims of a run of `solver_scene` against the closed form of `nominal`.
pub fn claims(solver_scene: &Scene, nominal: &Scene) -> Vec<CheckResult> {
    let m = measure(solver_scene, nominal);
    let sound = |r: CheckResult| {
        r.require(m.error.is_none(), format!("run stopped: {}", m.error.clone().unwrap_or_default()))
            .require(m.unconverged == 0, format!("{} step(s) ended above the solver tolerance", m.unconverged))
    };
    vec![
        sound(
            CheckResult::new(
                CHECK,
                "tension_cutoff.uniaxial_extension",
                "Where ice drawn away from a structure extends faster than (1 - sin phi)/tau, eta is p (sin phi/Delta + tau) and the cut-off gives the principal stresses 0 and -2p.",
                "max over binding cells and steps of |eta/eta_cf - 1| and (|sigma_1| + |sigma_2 + 2p|)/p",
                m.worst_eta.max(m.worst_stress),
                Expected::AtMost { bound: ROUND_OFF },
                "64 eps: a dozen roundings in each of eta, the stress and its principal values, each at most eps relative to p",
            )
            .with_evidence(m.table.clone())
            .with_rounding(Rounding::RoundOff)
            .metric("eta_error", m.worst_eta)
            .metric("stress_error", m.worst_stress)
            .metric("binding_cell_steps", m.binding as f64)
            .require(m.binding > 0, "the cut-off binds nowhere: the scene does not test it"),
        ),
        sound(
            CheckResult::new(
                CHECK,
                "tension_cutoff.structure_feels_reported_stress",
                "On the downstream face of a wall-to-wall structure, ice drawn away from it exerts the reported stress: the mask reaction equals dx times the face column's sum of sigma_xx, zero where the cut-off binds.",
                "max over steps of |Fx_mask - dx sum sigma_xx| / (dx sum p) along the face column",
                m.worst_face,
                Expected::AtMost { bound: m.face_bound },
                "the mask reaction of a wall-to-wall face is one sum over its column (derived in force_methods.rs); recursive summation of n = 4 (ny + 1) terms errs by at most gamma_n times their magnitudes (Higham 2002, 4.2)",
            )
            .with_evidence(m.table.clone())
            .metric("max_fx_mask_N", m.max_pull)
            .metric("round_off_bound", m.face_bound)
            .metric("fx_vs_uncapped", m.fx_vs_uncapped),
        ),
    ]
}
