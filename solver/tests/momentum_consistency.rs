//! Claims that tie the discrete momentum equations together: the residual is the gradient of
//! the step's potential, and the stress forces are the adjoint of the strain rates.

use icepic_solver::momentum::potential::potential_change;
use icepic_solver::momentum::{Momentum, Work};
use icepic_solver::strain::{strain_operator, Gradients};
use icepic_solver::stress_divergence::nodal_forces;
use icepic_solver::{Scene, Simulation, State};

/// A small base case advanced until the ice is deforming against the structure.
fn deforming() -> (Simulation, State) {
    let mut scene = Scene::default();
    for s in ["domain.cell_size=20", "ice.particles_per_cell=8", "time.duration=30"] {
        scene = scene.with_override(s).unwrap();
    }
    let (mut sim, mut state) = Simulation::new(&scene).unwrap();
    for _ in 0..20 {
        sim.step(&mut state).unwrap();
    }
    (sim, state)
}

#[test]
fn residual_is_the_gradient_of_the_step_potential() {
    let (sim, state) = deforming();
    let (u_old, v_old) = (state.u.clone(), state.v.clone());
    let m = Momentum {
        grid: &sim.grid,
        rheology: &sim.rheology,
        settings: &sim.scene.solver,
        dt: sim.scene.time.dt,
        pressure: &sim.pressure,
        shock_viscosity: &sim.shock_viscosity,
        nodes: &sim.nodes,
        forcing: sim.forcing,
        u_old: &u_old,
        v_old: &v_old,
    };
    // A point away from the solution: perturb the velocities smoothly.
    let g = sim.grid;
    let (mut u, mut v) = (state.u.clone(), state.v.clone());
    for n in 0..g.nodes() {
        let (i, j) = g.node_ij(n);
        if !sim.nodes.fixed_u[n] {
            u[n] += 0.05 * ((i as f64 * 0.3).sin() + (j as f64 * 0.2).cos());
        }
        if !sim.nodes.fixed_v[n] {
            v[n] += 0.03 * (i as f64 * 0.17 + j as f64 * 0.4).sin();
        }
    }
    let mut work = Work::new(&g);
    let mut eta = vec![0.0; g.cells()];
    m.residual(&u, &v, &mut eta, &mut work);
    let b = strain_operator(g.dx);
    let d: Vec<f64> = (0..2 * g.nodes())
        .map(|k| {
            let fixed = if k % 2 == 0 { sim.nodes.fixed_u[k / 2] } else { sim.nodes.fixed_v[k / 2] };
            if fixed {
                0.0
            } else {
                ((k * 37 % 11) as f64 - 5.0) / 5.0
            }
        })
        .collect();
    // The shock viscosity is part of the potential being checked: some cells carry it.
    let compressed = (0..g.nx)
        .flat_map(|i| (0..g.ny).map(move |j| (i, j)))
        .filter(|&(i, j)| {
            sim.shock_viscosity[g.cell(i, j)] > 0.0 && Gradients::of_cell(&g, i, j, &u, &v).divergence() < 0.0
        })
        .count();
    assert!(compressed > 0, "no compressed cell with shock viscosity");
    let slope: f64 = (0..g.nodes()).map(|n| work.ru[n] * d[2 * n] + work.rv[n] * d[2 * n + 1]).sum();
    let t = 1e-6;
    let f = sim.rheology.delta_floor;
    let s = sim.rheology.sin_phi;
    let central =
        (potential_change(&m, &u, &v, &d, t, &b, f, s) - potential_change(&m, &u, &v, &d, -t, &b, f, s)) / (2.0 * t);
    // Central differences are O(t^2) accurate where the potential is smooth; cells crossing
    // the floor (a kink in the second derivative) add O(t). 1e-5 relative covers both.
    assert!((central - slope).abs() <= 1e-5 * slope.abs(), "finite difference {central:e} vs residual . d {slope:e}");
}

#[test]
fn stress_forces_do_work_equal_to_minus_the_stress_power() {
    let (sim, state) = deforming();
    let g = sim.grid;
    let (mut fu, mut fv) = (vec![0.0; g.nodes()], vec![0.0; g.nodes()]);
    nodal_forces(&g, &sim.pressure, &sim.eta, &state.u, &state.v, &mut fu, &mut fv);
    let work: f64 = (0..g.nodes()).map(|n| fu[n] * state.u[n] + fv[n] * state.v[n]).sum();
    let mut power = 0.0;
    let mut magnitude = 0.0;
    for i in 0..g.nx {
        for j in 0..g.ny {
            let c = g.cell(i, j);
            let gr = Gradients::of_cell(&g, i, j, &state.u, &state.v);
            let term = g.cell_area() * (sim.eta[c] * gr.delta().powi(2) - sim.pressure[c] * gr.divergence());
            power += term;
            magnitude += term.abs();
        }
    }
    assert!((work + power).abs() <= 1e-12 * magnitude, "work {work:e} + power {power:e}");
}

#[test]
fn shock_viscosity_forces_do_work_equal_to_minus_its_power() {
    // q = zeta max(-div u, 0) is an extra pressure: its nodal forces do work q div u per unit
    // area (negative: it resists compression), to round-off.
    let (sim, state) = deforming();
    let g = sim.grid;
    let (mut fu, mut fv) = (vec![0.0; g.nodes()], vec![0.0; g.nodes()]);
    icepic_solver::shock_viscosity::add_forces(&g, &sim.shock_viscosity, &state.u, &state.v, &mut fu, &mut fv);
    let work: f64 = (0..g.nodes()).map(|n| fu[n] * state.u[n] + fv[n] * state.v[n]).sum();
    let (mut power, mut magnitude) = (0.0, 0.0);
    for i in 0..g.nx {
        for j in 0..g.ny {
            let gr = Gradients::of_cell(&g, i, j, &state.u, &state.v);
            let q = icepic_solver::shock_viscosity::stress(sim.shock_viscosity[g.cell(i, j)], &gr);
            let term = g.cell_area() * q * gr.divergence();
            power += term;
            magnitude += term.abs();
        }
    }
    assert!(magnitude > 0.0, "the run has no compressing cell");
    assert!(power < 0.0);
    assert!((work - power).abs() <= 1e-12 * magnitude, "work {work:e} vs q div u {power:e}");
}
