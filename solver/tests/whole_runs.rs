//! Claims about whole runs at reduced size.

use icepic_solver::particle_to_grid::{particles_to_grid, IceFields};
use icepic_solver::scene::Structures;
use icepic_solver::strain::Gradients;
use icepic_solver::{Scene, Simulation};

fn scene(overrides: &[&str]) -> Scene {
    let mut s = Scene::default();
    for o in overrides {
        s = s.with_override(o).unwrap();
    }
    s
}

fn drifting(overrides: &[&str], steps: usize) -> (Simulation, icepic_solver::State, Vec<f64>, IceFields) {
    // 5 particles per cell at A = 0.8: a 2 x 2 lattice per cell, so A.6 gives exactly 0.8.
    let mut all = vec!["domain.cell_size=20", "ice.particles_per_cell=5", "ice.x_min=0", "time.duration=100"];
    all.extend_from_slice(overrides);
    let mut s = scene(&all);
    s.structure = Structures::Many(vec![]);
    let (mut sim, mut state) = Simulation::new(&s).unwrap();
    let x0 = state.particles.x.clone();
    let mut f0 = IceFields::zeros(sim.grid());
    particles_to_grid(sim.grid(), &state.particles, &mut f0);
    for _ in 0..steps {
        let r = sim.step(&mut state).unwrap();
        assert!(r.diagnostics.momentum.converged);
    }
    (sim, state, x0, f0)
}

/// No structure and (next to) no ice strength: the ice drifts with the current. The velocity
/// stays -V everywhere, particles translate by V dt a step, the concentration field moves
/// with them unchanged (compared after exactly one cell of travel, away from the two edge
/// cells, whose tent weights fold at the domain edge). Tolerance: round-off of positions O(1e3 m) over 40 steps.
#[test]
fn uniform_drift_without_a_structure_stays_uniform() {
    let steps = 40;
    let (sim, state, x0, f0) = drifting(&["rheology.p_star=1e-9"], steps);
    let g = *sim.grid();
    let v = sim.scene().drift.speed;
    let worst = (0..g.nodes()).map(|n| (state.u[n] + v).abs().max(state.v[n].abs())).fold(0.0, f64::max);
    assert!(worst < 1e-12, "velocity deviates by {worst:e} m/s");
    let travel = v * steps as f64 * sim.scene().time.dt;
    // Particles are laid out column by column from x = 0, and only the first columns leave,
    // so the survivors keep their order: particle k started as k + removed.
    let removed = x0.len() - state.particles.len();
    for (k, x) in state.particles.x.iter().enumerate() {
        assert!((x - (x0[k + removed] - travel)).abs() < 1e-9, "particle {k} at {x}");
    }
    let mut f1 = IceFields::zeros(&g);
    particles_to_grid(&g, &state.particles, &mut f1);
    let shift = (travel / g.dx).round() as usize;
    assert_eq!(shift as f64 * g.dx, travel);
    for i in 1..g.nx - shift - 1 {
        for j in 0..g.ny {
            let (a, b) = (f1.concentration[g.cell(i, j)], f0.concentration[g.cell(i + shift, j)]);
            assert!((a - b).abs() < 1e-12, "concentration at ({i},{j}) {a} vs {b}");
        }
    }
    assert!((0..g.cells()).all(|c| Gradients::of_cell(&g, c / g.ny, c % g.ny, &state.u, &state.v).delta() < 1e-12));
}

/// With the base-case strength the free ice edges spread and push on the cover, but the
/// cover away from them stays rigid: one velocity for all interior nodes, no deformation.
#[test]
fn drifting_cover_stays_rigid_away_from_its_free_edges() {
    let (sim, state, _, _) = drifting(&[], 10);
    let g = *sim.grid();
    // The edge disturbance is a few cells deep after 10 s; keep 15 cells clear.
    let interior: Vec<usize> =
        (15..g.nx - 15).flat_map(|i| (0..=g.ny).map(move |j| (i, j))).map(|(i, j)| g.node(i, j)).collect();
    let (u0, v0) = (state.u[interior[0]], state.v[interior[0]]);
    let spread = interior.iter().map(|&n| (state.u[n] - u0).abs().max((state.v[n] - v0).abs())).fold(0.0, f64::max);
    // Rigid to the solver's resolution: Delta below the floor over a cell means velocity
    // differences below floor x dx; allow the nonlinear tolerance (1e-6 m/s) on top.
    assert!(spread < 1e-6, "interior velocities differ by {spread:e} m/s");
}

#[test]
fn reduced_base_case_gives_a_positive_peak_with_negligible_side_force() {
    let s = scene(&["domain.cell_size=20", "ice.particles_per_cell=8", "time.duration=150"]);
    let out = Simulation::run(&s, |_, _| {}).unwrap();
    let sum = &out.summary;
    assert_eq!(sum.unconverged_solves, 0, "every step converged");
    assert!(out.forces.iter().all(|f| f.fx.is_finite() && f.fy.is_finite()));
    assert!(sum.peak_fx_newtons > 1e5 && sum.peak_fx_newtons < 2e6, "peak {} N", sum.peak_fx_newtons);
    assert!(sum.peak_fx_line_newtons > 0.0);
    // The scene is symmetric about the centre line: Fy is round-off and particle noise.
    assert!(sum.max_abs_fy_newtons < 0.02 * sum.peak_fx_newtons, "|Fy| {} N", sum.max_abs_fy_newtons);
    assert!(sum.ice_volume_relative_drift.abs() < 1e-12);
    assert!(sum.grid_volume_max_relative_error < 1e-12);
}

/// An ice strip held by a wall across a 240 m channel (10 m cells): its upstream edge faces
/// open water, where nothing but water drag and the node's inertia acts on the velocity. The
/// edge node may spread a little faster than the drift (measured: at most 1.13 m/s over 170 s),
/// but no node may run away: with the momentum advection of App. B by lagged central
/// differences (unstable at every Courant number) the edge speed rose from 0.6 m/s to 10 m/s
/// by t = 134 s and 8e4 m/s by t = 168 s, until the solve diverged. Bound: 4 times the drift.
#[test]
fn an_ice_edge_beside_open_water_does_not_run_away() {
    let s = Scene::default()
        .with_overrides(&[
            "domain.length=600",
            "domain.width=240",
            "domain.cell_size=10",
            "structure.shape=\"square\"",
            "structure.width=240",
            "structure.center=[120,120]",
            "ice.x_min=240",
            "ice.x_max=400",
            "ice.particles_per_cell=8",
            "time.duration=170",
        ])
        .unwrap();
    let (mut sim, mut state) = Simulation::new(&s).unwrap();
    let mut fastest: f64 = 0.0;
    for _ in 0..s.steps() {
        let r = sim.step(&mut state).unwrap();
        assert!(r.diagnostics.momentum.converged, "step at t = {}", r.force.t);
        fastest = state.u.iter().zip(&state.v).fold(fastest, |m, (u, v)| m.max(u.hypot(*v)));
    }
    assert!(fastest < 4.0 * s.drift.speed, "a node reached {fastest} m/s");
}
