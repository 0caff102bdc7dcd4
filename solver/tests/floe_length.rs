//! The floe-length law on whole runs: the tension cut-off keeps its meaning, every step's
//! (u, v, g) problem converges, and a length far below the cell gives the paper's answer.

use icepic_solver::strain::Gradients;
use icepic_solver::{Scene, Simulation};

/// The base case on 20 m cells with 4 particles per cell for 60 s, past the impact and into
/// the loading (a few seconds of CPU), at the 1 s step its bounds were measured at.
fn scene(length: f64) -> Scene {
    let mut s = Scene::default();
    s.time.dt = 1.0;
    s.domain.cell_size = 20.0;
    s.ice.particles_per_cell = 4.0;
    s.time.duration = 60.0;
    s.rheology.floe_length = length;
    s
}

/// With a length the cell's Mohr radius eta Delta may exceed the local law's p sin(phi) (the
/// smoothed rate g can be below Delta inside a band), but never p: the largest principal stress
/// -p + eta Delta_centre stays at most zero. Tolerance 1e-12 of p: eta is p s / max(g, s Delta)
/// with Delta >= Delta_centre, so the bound holds to a few roundings.
#[test]
fn the_tension_cut_off_holds_with_a_floe_length() {
    let (mut sim, mut state) = Simulation::new(&scene(40.0)).unwrap();
    let g = *sim.grid();
    let mut above_local = 0usize;
    for _ in 0..sim.scene().steps() {
        let rec = sim.step(&mut state).unwrap();
        assert!(rec.diagnostics.momentum.converged, "step {} did not converge", rec.diagnostics.step);
        for i in 0..g.nx {
            for j in 0..g.ny {
                let c = g.cell(i, j);
                let p = state.pressure[c];
                if p == 0.0 {
                    continue;
                }
                let radius = sim.eta()[c] * Gradients::of_cell(&g, i, j, &state.u, &state.v).delta_centre();
                assert!(radius <= p * (1.0 + 1e-12), "cell ({i}, {j}): eta Delta = {radius:e} > p = {p:e}");
                above_local += usize::from(radius > p * sim.rheology().sin_phi * (1.0 + 1e-9));
            }
        }
    }
    assert!(above_local > 0, "no cell carried a nonlocal stress: the law was not exercised");
}

/// l = 0.5 m on 20 m cells weighs the gradient term 6e-4 of a cell's own: the force history is
/// that of the paper's law to 0.5 % (measured 0.05 % at the peak, 0.31096 against 0.31111 MN;
/// the bound leaves room for the
/// different iteration paths of the two Newton methods within their tolerance).
#[test]
fn a_length_far_below_the_cell_gives_the_papers_force() {
    let peak = |length: f64| {
        let out = Simulation::run(&scene(length), |_, _| {}).unwrap();
        out.forces.iter().map(|f| f.fx).fold(0.0, f64::max)
    };
    let (local, short) = (peak(0.0), peak(0.5));
    assert!((short - local).abs() <= 5e-3 * local, "peak {short:e} N against the paper's {local:e} N");
}
