//! Claims that tie the discrete momentum equations together: the residual is the gradient of
//! the step's potential, and the stress forces are the adjoint of the strain rates.

use icepic_solver::grid::slot;
use icepic_solver::momentum::newton::ARMIJO;
use icepic_solver::momentum::potential::potential_change;
use icepic_solver::momentum::{Momentum, MomentumReport, Work};
use icepic_solver::momentum_advection::MomentumAdvection;
use icepic_solver::rheology::MohrCoulomb;
use icepic_solver::settings::{LinearMethod, NonlinearMethod, SolverSettings};
use icepic_solver::strain::{strain_operator, Gradients};
use icepic_solver::stress_divergence::{explicit_forces, nodal_forces, viscous_stencil, Component};
use icepic_solver::{Scene, Simulation, State};

/// A small base case advanced until the ice is deforming against the structure (made once,
/// each test gets its own copy). Steps of 0.5 s, not 1 s, so that a dt that multiplies where it
/// should divide shows; a 10 m/s wind, so that the air stress enters the equations.
fn deforming() -> (Simulation, State) {
    static MADE: std::sync::Mutex<Option<(Simulation, State)>> = std::sync::Mutex::new(None);
    let mut made = MADE.lock().unwrap_or_else(|e| e.into_inner());
    made.get_or_insert_with(|| {
        let mut scene = Scene::default();
        for s in [
            "domain.cell_size=20",
            "ice.particles_per_cell=8",
            "time.duration=30",
            "time.dt=0.5",
            "drift.wind_speed=10",
        ] {
            scene = scene.with_override(s).unwrap();
        }
        let (mut sim, mut state) = Simulation::new(&scene).unwrap();
        for _ in 0..40 {
            sim.step(&mut state).unwrap();
        }
        (sim, state)
    })
    .clone()
}

/// The velocities of `state` plus smooth fields of amplitude `au` (u) and `av` (v) on the free
/// nodes: a point away from the step's solution.
fn perturbed(sim: &Simulation, state: &State, au: f64, av: f64) -> (Vec<f64>, Vec<f64>) {
    let g = *sim.grid();
    let (mut u, mut v) = (state.u.clone(), state.v.clone());
    for n in 0..g.nodes() {
        let (i, j) = g.node_ij(n);
        if !sim.nodes().fixed_u[n] {
            u[n] += au * ((i as f64 * 0.3).sin() + (j as f64 * 0.2).cos());
        }
        if !sim.nodes().fixed_v[n] {
            v[n] += av * (i as f64 * 0.17 + j as f64 * 0.4).sin();
        }
    }
    (u, v)
}

#[test]
fn residual_is_the_gradient_of_the_step_potential() {
    let (sim, state) = deforming();
    assert_residual_is_the_gradient(&sim, &state, sim.rheology());
}

/// The directional derivative of the step's potential along a fixed direction, by central
/// differences, against the residual's (R . d), at a point off the solution.
fn assert_residual_is_the_gradient(sim: &Simulation, state: &State, rheology: &MohrCoulomb) {
    let m = Momentum { rheology, ..next_step(sim, state, &sim.scene().solver, sim.scene().time.dt) };
    // A point away from the solution: perturb the velocities smoothly.
    let g = *sim.grid();
    let (u, v) = perturbed(sim, state, 0.05, 0.03);
    let mut work = Work::new(&g);
    let mut eta = vec![0.0; g.cells()];
    m.residual(&u, &v, &mut eta, &mut work);
    let b = strain_operator(g.dx);
    let d: Vec<f64> = (0..2 * g.nodes())
        .map(|k| {
            let fixed = if k % 2 == 0 { sim.nodes().fixed_u[k / 2] } else { sim.nodes().fixed_v[k / 2] };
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
            sim.shock_viscosity()[g.cell(i, j)] > 0.0 && Gradients::of_cell(&g, i, j, &u, &v).divergence() < 0.0
        })
        .count();
    assert!(compressed > 0, "no compressed cell with shock viscosity");
    let slope: f64 = (0..g.nodes()).map(|n| work.ru[n] * d[2 * n] + work.rv[n] * d[2 * n + 1]).sum();
    let t = 1e-6;
    let central = (potential_change(&m, &u, &v, &d, t, &b) - potential_change(&m, &u, &v, &d, -t, &b)) / (2.0 * t);
    // Central differences are O(t^2) accurate where the potential is smooth; cells crossing
    // the floor (a kink in the second derivative) add O(t). 1e-5 relative covers both.
    assert!((central - slope).abs() <= 1e-5 * slope.abs(), "finite difference {central:e} vs residual . d {slope:e}");
}

#[test]
fn stress_forces_do_work_equal_to_minus_the_stress_power() {
    let (sim, state) = deforming();
    let g = *sim.grid();
    let (mut fu, mut fv) = (vec![0.0; g.nodes()], vec![0.0; g.nodes()]);
    nodal_forces(&g, &state.pressure, sim.eta(), &state.u, &state.v, &mut fu, &mut fv);
    let work: f64 = (0..g.nodes()).map(|n| fu[n] * state.u[n] + fv[n] * state.v[n]).sum();
    let mut power = 0.0;
    let mut magnitude = 0.0;
    for i in 0..g.nx {
        for j in 0..g.ny {
            let c = g.cell(i, j);
            let gr = Gradients::of_cell(&g, i, j, &state.u, &state.v);
            let term = g.cell_area() * (sim.eta()[c] * gr.delta().powi(2) - state.pressure[c] * gr.divergence());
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
    let g = *sim.grid();
    let (mut fu, mut fv) = (vec![0.0; g.nodes()], vec![0.0; g.nodes()]);
    icepic_solver::shock_viscosity::add_forces(&g, sim.shock_viscosity(), &state.u, &state.v, &mut fu, &mut fv);
    let work: f64 = (0..g.nodes()).map(|n| fu[n] * state.u[n] + fv[n] * state.v[n]).sum();
    let (mut power, mut magnitude) = (0.0, 0.0);
    for i in 0..g.nx {
        for j in 0..g.ny {
            let gr = Gradients::of_cell(&g, i, j, &state.u, &state.v);
            let q = icepic_solver::shock_viscosity::stress(sim.shock_viscosity()[g.cell(i, j)], &gr);
            let term = g.cell_area() * q * gr.divergence();
            power += term;
            magnitude += term.abs();
        }
    }
    assert!(magnitude > 0.0, "the run has no compressing cell");
    assert!(power < 0.0);
    assert!((work - power).abs() <= 1e-12 * magnitude, "work {work:e} vs q div u {power:e}");
}

/// (K x)_n for the 9-point stencil of [`viscous_stencil`], and sum |K_nm x_m| (the size of the
/// terms it adds, for a round-off bound: floor-limited cells carry eta up to p sin(phi) /
/// delta_min, so single terms dwarf their sum).
fn apply_stencil(g: &icepic_solver::grid::Grid, stencil: &[[f64; 9]], x: &[f64]) -> Vec<(f64, f64)> {
    (0..g.nodes())
        .map(|n| {
            let (i, j) = g.node_ij(n);
            let (mut sum, mut size) = (0.0, 0.0);
            for di in -1i32..=1 {
                for dj in -1i32..=1 {
                    let (ni, nj) = (i as i32 + di, j as i32 + dj);
                    if ni >= 0 && nj >= 0 && ni <= g.nx as i32 && nj <= g.ny as i32 {
                        let term = stencil[n][slot(di, dj)] * x[g.node(ni as usize, nj as usize)];
                        sum += term;
                        size += term.abs();
                    }
                }
            }
            (sum, size)
        })
        .collect()
}

#[test]
fn explicit_forces_minus_the_viscous_operator_are_the_full_stress_forces() {
    // App. B splits the stress divergence of each component into an implicit part K u (the
    // viscous operator of `viscous_stencil`) and a right-hand side (`explicit_forces`: the
    // pressure gradient and the cross terms in the other component). The split is exact: the
    // two parts add up to `nodal_forces` at any velocity, hourglass terms included.
    let (sim, state) = deforming();
    let g = *sim.grid();
    let (u, v) = (&state.u, &state.v);
    let (mut fu, mut fv) = (vec![0.0; g.nodes()], vec![0.0; g.nodes()]);
    nodal_forces(&g, &state.pressure, sim.eta(), u, v, &mut fu, &mut fv);
    let mut stencil = vec![[0.0; 9]; g.nodes()];
    viscous_stencil(&g, sim.eta(), &mut stencil);
    let (ku, kv) = (apply_stencil(&g, &stencil, u), apply_stencil(&g, &stencil, v));
    let (mut eu, mut ev) = (vec![0.0; g.nodes()], vec![0.0; g.nodes()]);
    explicit_forces(&g, &state.pressure, sim.eta(), u, v, Component::U, &mut eu);
    explicit_forces(&g, &state.pressure, sim.eta(), u, v, Component::V, &mut ev);
    // Round-off: 1e-12 of the size of the terms summed at the node (the stencil's, and the
    // forces' themselves, whose cell contributions are of the order of p dx).
    let force_scale = fu.iter().chain(&fv).fold(0.0f64, |m, f| m.max(f.abs()));
    assert!(force_scale > 0.0);
    let mut viscous = 0.0f64;
    for n in 0..g.nodes() {
        let ((ku, su), (kv, sv)) = (ku[n], kv[n]);
        let bound_u = 1e-12 * (su + force_scale);
        let bound_v = 1e-12 * (sv + force_scale);
        assert!((eu[n] - ku - fu[n]).abs() <= bound_u, "u at node {n}: {} - {ku} vs {}", eu[n], fu[n]);
        assert!((ev[n] - kv - fv[n]).abs() <= bound_v, "v at node {n}: {} - {kv} vs {}", ev[n], fv[n]);
        viscous = viscous.max(ku.abs()).max(kv.abs());
    }
    // The state deforms: the implicit part is not a vanishing share of the forces.
    assert!(viscous > 1e-2 * force_scale, "K u is {viscous:e} against forces of {force_scale:e}");
}

/// The step's settings for `nonlinear`, solved to a scaled residual of 1e-9 m/s.
fn tight(sim: &Simulation, nonlinear: NonlinearMethod, max: u32) -> SolverSettings {
    let mut settings = sim.scene().solver.clone();
    settings.nonlinear = nonlinear;
    settings.pseudo_tolerance = 1e-9;
    settings.max_pseudo_iterations = max;
    settings
}

/// The momentum problem of the step of `dt` after `state`, solved with `settings`.
fn next_step<'a>(sim: &'a Simulation, state: &'a State, settings: &'a SolverSettings, dt: f64) -> Momentum<'a> {
    Momentum {
        grid: sim.grid(),
        rheology: sim.rheology(),
        settings,
        dt,
        pressure: &state.pressure,
        shock_viscosity: sim.shock_viscosity(),
        nodes: sim.nodes(),
        advection: sim.advection(),
        forcing: sim.forcing(),
        u_old: &state.u,
        v_old: &state.v,
    }
}

/// The next step's momentum solve from `state` with `settings`.
fn solve_step(sim: &Simulation, state: &State, settings: &SolverSettings) -> (Vec<f64>, Vec<f64>, MomentumReport) {
    let g = *sim.grid();
    let m = next_step(sim, state, settings, sim.scene().time.dt);
    let (mut u, mut v) = (state.u.clone(), state.v.clone());
    let mut eta = vec![0.0; g.cells()];
    let report = m.solve(&mut u, &mut v, &mut eta, &mut Work::new(&g)).unwrap().report;
    (u, v, report)
}

fn converged(report: MomentumReport, what: &str) -> MomentumReport {
    assert!(report.converged, "{what}: {:?} at residual {:e}", report.stop, report.residual);
    report
}

#[test]
fn the_zhang_hibler_loop_and_newton_reach_the_same_step_solution() {
    // Both nonlinear methods solve the same backward-Euler equations (App. B; the potential of
    // `momentum::potential`), so with tight tolerances they land on the same velocities: a
    // check on the paper's path (its right-hand side and its two levels) by the default one.
    let (sim, state) = deforming();
    let g = *sim.grid();
    let (un, vn, newton) = solve_step(&sim, &state, &tight(&sim, NonlinearMethod::Newton, 60));
    let (uz, vz, zh) = solve_step(&sim, &state, &tight(&sim, NonlinearMethod::ZhangHibler, 5000));
    let (newton, zh) = (converged(newton, "Newton"), converged(zh, "Zhang-Hibler"));
    // Two levels of two one-component direct solves per iteration, each to round-off.
    assert_eq!(zh.linear_solves, 4 * zh.pseudo_iterations);
    assert_eq!((zh.linear_unconverged, zh.max_sweeps, zh.total_sweeps), (0, 0, 0));
    let (newton_iterations, zh_iterations) = (newton.pseudo_iterations, zh.pseudo_iterations);
    // The step moves the ice: the solution differs from the start by much more than the gap.
    let moved = (0..g.nodes()).map(|n| (un[n] - state.u[n]).abs().max((vn[n] - state.v[n]).abs())).fold(0.0, f64::max);
    let gap = (0..g.nodes()).map(|n| (un[n] - uz[n]).abs().max((vn[n] - vz[n]).abs())).fold(0.0, f64::max);
    // Each loop stops below 1e-9 m/s of scaled residual (Newton in 3 iterations, the Picard
    // loop in 577); measured gap 2.4e-11 m/s. The bound, 1e-8 m/s, allows the viscous coupling
    // to amplify a residual of 1e-9 tenfold and is 1e-4 of the smallest step change allowed.
    assert!(gap <= 1e-8, "Newton ({newton_iterations} it) and Zhang-Hibler ({zh_iterations} it) differ by {gap:e} m/s");
    assert!(moved > 1e-4, "the step changes the velocities by only {moved:e} m/s");
}

#[test]
fn newton_converges_quadratically_on_a_deforming_step() {
    // With the consistent tangent (inertia, the Hessian of the quadratic drag, the primal-dual
    // plastic tangent and the shock viscosity's) Newton's last iterations square the residual:
    // measured on this step 2.1e-2, 6.6e-5, 2.1e-7, 2.8e-11 m/s, the full step taken every
    // time. An inconsistent tangent converges linearly at best. Bounds: at most 6 iterations
    // to 1e-9 m/s, and the last one reduces the residual at least a thousandfold (measured
    // 7,500).
    let (sim, state) = deforming();
    let (_, _, report) = solve_step(&sim, &state, &tight(&sim, NonlinearMethod::Newton, 60));
    let report = converged(report, "Newton");
    let h = &report.residual_history;
    assert!(report.pseudo_iterations <= 6, "Newton took {} iterations: {h:?}", report.pseudo_iterations);
    let last = h[h.len() - 1] / h[h.len() - 2];
    assert!(last <= 1e-3, "the last iteration reduced the residual by only {:.0}x: {h:?}", 1.0 / last);
    assert_eq!(report.line_search_failures, 0, "{h:?}");
    assert_eq!(report.linear_solves, report.pseudo_iterations, "one tangent solve an iteration");
}

#[test]
fn the_paper_path_counts_its_sor_sweeps_and_the_solves_that_hit_the_sweep_limit() {
    // The paper's point SOR capped at 3 sweeps: every linear solve of two pseudo-time
    // iterations (2 levels x 2 components each) stops at the cap and is counted as such.
    let (sim, state) = deforming();
    let mut settings = tight(&sim, NonlinearMethod::ZhangHibler, 2);
    settings.linear = LinearMethod::Sor;
    settings.max_sor_sweeps = 3;
    let (_, _, r) = solve_step(&sim, &state, &settings);
    assert_eq!(r.pseudo_iterations, 2);
    assert_eq!(r.linear_solves, 8);
    assert_eq!((r.max_sweeps, r.total_sweeps, r.linear_unconverged), (3, 24, 8), "{r:?}");
    assert!(r.max_linear_residual > settings.linear_tolerance, "{r:?}");
}

#[test]
fn newtons_tangent_is_the_derivative_of_the_residual_where_the_potential_is_smooth() {
    // At its first iteration Newton's dual variable is each cell's strain-rate direction, so its
    // tangent is the Hessian of the step's potential: H d = (R(u + t d) - R(u - t d)) / 2t to
    // O(t^2). The potential has kinks (|e| = f, div u = 0 for the shock viscosity, zero
    // relative speed for the drag), so d lives on the nodes all of whose cells are plastic
    // with |e| > 1e-5 1/s and |div u| > 1e-6 1/s where the shock viscosity acts (a step of
    // t = 1e-8 m/s moves a 20 m cell's strain rate by ~1e-9 1/s, far from every kink), and on
    // the open-water nodes (no stressed cell around). Newton starts 0.3 m/s across the current
    // (every node then has a relative speed to the water) and the step is 1000 s, so that at
    // the open-water nodes the drag's Hessian, not the inertia A M / dt, is the tangent.
    let (sim, state) = deforming();
    let g = *sim.grid();
    let settings = tight(&sim, NonlinearMethod::Newton, 1);
    let m = next_step(&sim, &state, &settings, 1000.0);
    let u = state.u.clone();
    let v: Vec<f64> = (0..g.nodes()).map(|n| if sim.nodes().fixed_v[n] { 0.0 } else { state.v[n] + 0.3 }).collect();
    let (u, v) = (&u, &v);
    let smooth = |i: usize, j: usize| {
        let c = g.cell(i, j);
        let gr = Gradients::of_cell(&g, i, j, u, v);
        let div = icepic_solver::shock_viscosity::divergence(&gr);
        state.pressure[c] > 0.0 && gr.delta() > 1e-5 && (sim.shock_viscosity()[c] == 0.0 || div.abs() > 1e-6)
    };
    let water = |n: usize| {
        let (i, j) = g.node_ij(n);
        g.cells_around(i, j).all(|(ci, cj)| state.pressure[g.cell(ci, cj)] == 0.0)
    };
    let ice = |n: usize| {
        let (i, j) = g.node_ij(n);
        let mut around = g.cells_around(i, j).peekable();
        around.peek().is_some() && around.all(|(ci, cj)| smooth(ci, cj))
    };
    let support: Vec<usize> = (0..g.nodes()).filter(|&n| ice(n) || water(n)).collect();
    let (in_ice, in_water) =
        (support.iter().filter(|&&n| ice(n)).count(), support.iter().filter(|&&n| water(n)).count());
    assert!(in_ice >= 20 && in_water >= 20, "{in_ice} ice and {in_water} open-water nodes in the support");
    let mut d = vec![0.0; 2 * g.nodes()];
    for (k, &n) in support.iter().enumerate() {
        if !sim.nodes().fixed_u[n] {
            d[2 * n] = ((k * 7 % 5) as f64 - 2.0) / 2.0;
        }
        if !sim.nodes().fixed_v[n] {
            d[2 * n + 1] = ((k * 3 % 7) as f64 - 3.0) / 3.0;
        }
    }
    // The tangent Newton assembles at (u, v): one iteration from there.
    let mut work = Work::new(&g);
    let (mut un, mut vn) = (u.clone(), v.clone());
    let mut eta = vec![0.0; g.cells()];
    m.solve(&mut un, &mut vn, &mut eta, &mut work).unwrap();
    let h = work.last_system().expect("Newton assembled its tangent");
    let residual_at = |t: f64| {
        let shifted = |k: usize| -> Vec<f64> { (0..g.nodes()).map(|n| [u, v][k][n] + t * d[2 * n + k]).collect() };
        let (us, vs) = (shifted(0), shifted(1));
        let mut w = Work::new(&g);
        m.residual(&us, &vs, &mut eta.clone(), &mut w);
        (w.ru, w.rv)
    };
    let t = 1e-8;
    let ((up_u, up_v), (dn_u, dn_v)) = (residual_at(t), residual_at(-t));
    let hd: Vec<f64> = (0..2 * g.nodes()).map(|r| if h.fixed[r] { 0.0 } else { h.apply_row(r, &d) }).collect();
    let scale = hd.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    // Measured: 3.9e-9 of the largest |H d| over all rows, 3.3e-8 relative at open-water rows
    // (their |H d| is ~1e-6 of the ice rows', so the first bound alone would not see them; the
    // drag Hessian's v-v entry with the wrong sign gives 60 there).
    let (mut worst, mut worst_water) = (0.0f64, 0.0f64);
    for n in 0..g.nodes() {
        for (k, fd) in [(0, (up_u[n] - dn_u[n]) / (2.0 * t)), (1, (up_v[n] - dn_v[n]) / (2.0 * t))] {
            if h.fixed[2 * n + k] {
                continue;
            }
            let gap = (hd[2 * n + k] - fd).abs();
            worst = worst.max(gap);
            if water(n) && hd[2 * n + k] != 0.0 {
                worst_water = worst_water.max(gap / hd[2 * n + k].abs());
            }
        }
    }
    assert!(worst <= 1e-6 * scale, "tangent against finite differences: {worst:e} of {scale:e}");
    assert!(worst_water <= 1e-5, "open-water rows: tangent against finite differences {worst_water:e} relative");
    // The potential's curvature along an open-water direction is the tangent's, d H d: the
    // second difference (Phi(t) + Phi(-t)) / t^2 sees the potential's quadratic terms, which
    // the gradient check (odd in t) does not. Measured agreement 8.6e-9; bound 1e-4 (the
    // inertia A M / dt is 2.6 % of the drag's curvature here).
    let dw: Vec<f64> = (0..2 * g.nodes()).map(|k| if water(k / 2) { d[k] } else { 0.0 }).collect();
    let dhd: f64 = (0..2 * g.nodes()).filter(|&r| !h.fixed[r]).map(|r| dw[r] * h.apply_row(r, &dw)).sum();
    let b = strain_operator(g.dx);
    let t = 1e-4;
    let curvature = (potential_change(&m, u, v, &dw, t, &b) + potential_change(&m, u, v, &dw, -t, &b)) / (t * t);
    assert!(dhd > 0.0 && (curvature - dhd).abs() <= 1e-4 * dhd, "curvature {curvature:e} against d H d {dhd:e}");
}

#[test]
fn a_loop_has_stalled_when_its_residual_held_for_the_whole_window() {
    // Stalled: the last residual and the STALL_WINDOW before it agree to 0.1 %.
    use icepic_solver::momentum::{stalled, STALL_WINDOW};
    let held = vec![1.0; STALL_WINDOW + 1];
    assert!(stalled(&held));
    assert!(!stalled(&held[1..]), "a history no longer than the window has not stalled");
    let mut before = vec![2.0];
    before.extend(&held[1..]);
    assert!(!stalled(&before), "the residual changed within the window");
    before.push(1.0);
    assert!(stalled(&before));
    let mut drifting = held.clone();
    drifting[0] = 1.0011;
    assert!(!stalled(&drifting), "1.1e-3 is more than the 0.1 % the window allows");
    drifting[0] = 1.0009;
    assert!(stalled(&drifting));
}

#[test]
fn the_line_search_takes_the_first_halved_newton_step_that_decreases_the_potential_enough() {
    // Armijo backtracking (Nocedal & Wright 2006, Eq. 3.4): the step t d taken is the first of
    // t = 1, 1/2, 1/4, ... with Phi(u + t d) - Phi(u) <= c t R(u).d. From 0.03 m/s off the
    // state, the first Newton direction of a 50 s step overshoots: measured three halvings, the
    // test's margin -2.3e4 W at t = 1/8 and +5.2e3 W at t = 1/4 (R.d = -5.0e5 W; the potential
    // is a rate of work, N times m/s).
    let (sim, state) = deforming();
    let g = *sim.grid();
    let settings = tight(&sim, NonlinearMethod::Newton, 1);
    let m = next_step(&sim, &state, &settings, 50.0);
    let (u0, v0) = perturbed(&sim, &state, 0.03, 0.03);
    let (mut u, mut v) = (u0.clone(), v0.clone());
    let mut eta = vec![0.0; g.cells()];
    let report = m.solve(&mut u, &mut v, &mut eta, &mut Work::new(&g)).unwrap().report;
    assert_eq!((report.pseudo_iterations, report.line_search_failures), (1, 0), "{report:?}");
    let k = report.line_search_halvings;
    assert!(k >= 1, "the full step was accepted: this start does not test the backtracking");
    let t = 0.5f64.powi(k as i32);
    // The Newton direction, from the step taken (u = u0 + t d).
    let d: Vec<f64> = (0..2 * g.nodes())
        .map(|k| if k % 2 == 0 { (u[k / 2] - u0[k / 2]) / t } else { (v[k / 2] - v0[k / 2]) / t })
        .collect();
    let mut work = Work::new(&g);
    m.residual(&u0, &v0, &mut eta, &mut work);
    let slope: f64 = (0..g.nodes()).map(|n| work.ru[n] * d[2 * n] + work.rv[n] * d[2 * n + 1]).sum();
    assert!(slope < 0.0, "not a descent direction: R.d = {slope:e}");
    let b = strain_operator(g.dx);
    let decrease = |t: f64| potential_change(&m, &u0, &v0, &d, t, &b) - ARMIJO * t * slope;
    assert!(decrease(t) <= 0.0, "the accepted step {t} fails Armijo's test by {:e} J", decrease(t));
    assert!(decrease(2.0 * t) > 0.0, "the step {} passed Armijo's test but was halved", 2.0 * t);
}

#[test]
fn a_loops_stop_is_named_by_why_it_stopped() {
    use icepic_solver::momentum::NonlinearStop;
    let settings = SolverSettings { pseudo_tolerance: 1e-5, max_pseudo_iterations: 10, ..SolverSettings::default() };
    let stop = |residual: f64, iterations: u32| {
        let mut r = MomentumReport { pseudo_iterations: iterations, ..MomentumReport::default() };
        r.finish(residual, 7, &settings);
        assert_eq!(r.converged, r.stop == NonlinearStop::Converged);
        assert_eq!((r.residual_node, r.residual.to_bits()), (7, residual.to_bits()));
        r.stop
    };
    assert_eq!(stop(9e-6, 3), NonlinearStop::Converged);
    assert_eq!(stop(1e-5, 3), NonlinearStop::Stalled, "the tolerance is a strict bound");
    assert_eq!(stop(1e-3, 10), NonlinearStop::IterationLimit);
    assert_eq!(stop(1e-3, 3), NonlinearStop::Stalled, "stopped before the limit and not converged");
    for bad in [f64::NAN, f64::INFINITY] {
        assert_eq!(stop(bad, 3), NonlinearStop::NonFinite);
        assert_eq!(stop(bad, 10), NonlinearStop::NonFinite, "a non-finite residual outranks the limit");
    }
}

#[test]
fn the_paper_paths_linear_residual_is_scaled_by_each_nodes_inertia_and_drag() {
    // Point SOR stops on |b - A x| / (A_n (M/dt + D)), a velocity (m/s), where A_n (M/dt + D) is
    // the node's own diagonal term, the row's centre without the viscous operator's.
    let (sim, state) = deforming();
    let g = *sim.grid();
    let mut settings = tight(&sim, NonlinearMethod::ZhangHibler, 1);
    settings.linear = LinearMethod::Sor;
    settings.max_sor_sweeps = 3;
    let m = next_step(&sim, &state, &settings, sim.scene().time.dt);
    let (mut u, mut v) = (state.u.clone(), state.v.clone());
    let mut eta = vec![0.0; g.cells()];
    let mut work = Work::new(&g);
    let report = m.solve(&mut u, &mut v, &mut eta, &mut work).unwrap().report;
    let sys = work.last_system().expect("the loop keeps its last system");
    for n in 0..g.nodes() {
        let (row, viscous) = (sys.diagonal(n), work.stencil[n][icepic_solver::grid::CENTRE]);
        let own = row - viscous;
        // The difference recovers the node term to the round-off of the row's sum (floor-limited
        // cells put viscous terms far above A_n M/dt).
        let bound = 4.0 * f64::EPSILON * (row.abs() + viscous.abs());
        assert!((sys.scale[n] - own).abs() <= bound, "node {n}: scale {:e}, diagonal {own:e}", sys.scale[n]);
        assert!(own > 0.0);
    }
    // The last solve was level 2's v; its residual at the v returned is one of those reported.
    let (last, _) = sys.scaled_residual(&v);
    assert!(last > 0.0 && last <= report.max_linear_residual, "{last:e} vs {report:?}");
}

#[test]
fn a_relaxation_time_enters_the_viscosity_the_residual_and_newtons_tangent_alike() {
    // eta = p sin(phi)/Delta + p tau and the potential's p tau Delta^2 / 2 must agree (the
    // residual is the potential's gradient), and Newton's tangent must carry the p tau I of its
    // Hessian, or the last iterations stop squaring the residual. tau = 5 s: at Delta = 1e-2 1/s
    // the rate term p tau Delta is 8 % of p sin(phi), and some cells deform faster (asserted).
    let (sim, state) = deforming();
    let rheology = MohrCoulomb { relaxation_time: 5.0, ..*sim.rheology() };
    assert_residual_is_the_gradient(&sim, &state, &rheology);
    let g = *sim.grid();
    let settings = sim.scene().solver.clone();
    let m = Momentum { rheology: &rheology, ..next_step(&sim, &state, &settings, sim.scene().time.dt) };
    let mut eta = vec![0.0; g.cells()];
    m.residual(&state.u, &state.v, &mut eta, &mut Work::new(&g));
    let mut plastic = 0;
    for i in 0..g.nx {
        for j in 0..g.ny {
            let c = g.cell(i, j);
            let (p, delta) = (state.pressure[c], Gradients::of_cell(&g, i, j, &state.u, &state.v).delta());
            let expected = if p > 0.0 {
                p * sim.rheology().sin_phi / delta.max(sim.rheology().delta_floor) + p * 5.0
            } else {
                0.0
            };
            assert!((eta[c] - expected).abs() <= 1e-15 * expected, "cell ({i}, {j}): eta {:e} vs {expected:e}", eta[c]);
            plastic += usize::from(p > 0.0 && delta > 1e-2);
        }
    }
    assert!(plastic > 0, "no cell deforms fast enough for the rate term to matter");
    let (_, _, report) = solve_step(&sim, &state, &tight(&sim, NonlinearMethod::Newton, 60));
    let report = converged(report, "Newton with a relaxation time");
    let h = &report.residual_history;
    let last = h[h.len() - 1] / h[h.len() - 2];
    assert!(last <= 1e-3, "the last iteration reduced the residual by only {:.0}x: {h:?}", 1.0 / last);
}

#[test]
fn the_loop_stops_as_soon_as_its_residual_has_stalled_or_is_no_longer_finite() {
    use icepic_solver::linear::LinearError;
    use icepic_solver::momentum::iteration::{iterate, NonlinearIteration};
    use icepic_solver::momentum::{NonlinearStop, STALL_WINDOW};
    /// A method that leaves the velocities as they are, or (`poison`) makes them infinite.
    struct Idle {
        poison: bool,
    }
    impl NonlinearIteration for Idle {
        fn next_iter(
            &mut self,
            _: &Momentum,
            u: &mut [f64],
            _: &mut [f64],
            _: &mut Work,
            _: &mut MomentumReport,
        ) -> Result<(), LinearError> {
            if self.poison {
                u.iter_mut().for_each(|x| *x = f64::INFINITY);
            }
            Ok(())
        }
    }
    let (sim, state) = deforming();
    let g = *sim.grid();
    let settings = tight(&sim, NonlinearMethod::Newton, 60);
    let m = next_step(&sim, &state, &settings, sim.scene().time.dt);
    let run = |poison: bool| {
        let (mut u, mut v) = (state.u.clone(), state.v.clone());
        let mut eta = vec![0.0; g.cells()];
        iterate(&m, &mut Idle { poison }, &mut u, &mut v, &mut eta, &mut Work::new(&g)).unwrap()
    };
    // An unchanging residual has stalled once it has held for the window: STALL_WINDOW
    // iterations, not the 60 allowed.
    let idle = run(false);
    assert_eq!((idle.stop, idle.pseudo_iterations), (NonlinearStop::Stalled, STALL_WINDOW as u32), "{idle:?}");
    // Infinite velocities once read as converged: |R| - floor was inf - inf = NaN, which
    // f64::max(0.0) turned into 0.
    let poisoned = run(true);
    assert_eq!((poisoned.stop, poisoned.pseudo_iterations), (NonlinearStop::NonFinite, 1), "{poisoned:?}");
}

#[test]
fn a_newton_iteration_that_cannot_descend_is_counted_as_a_failed_line_search() {
    // Open water drifting with the current, nothing else: the residual is exactly zero, so
    // the Newton direction is zero, R.d = 0 is no descent, and each iteration (the tolerance
    // is 0, so the loop goes on) is a line search that failed and takes the full (zero) step.
    use icepic_solver::grid::Grid;
    use icepic_solver::momentum::{Forcing, NodeData};
    let g = Grid::new(2, 2, 10.0);
    let mut nodes = NodeData::new(&g, &vec![false; g.nodes()]);
    nodes.mass.iter_mut().for_each(|m| *m = 45.5);
    let (u, v) = (vec![-0.5; g.nodes()], vec![0.0; g.nodes()]);
    let rheology = icepic_solver::rheology::MohrCoulomb {
        sin_phi: 0.64,
        delta_floor: 1e-10,
        tension_cutoff: true,
        relaxation_time: 0.0,
        floe_length: 0.0,
    };
    let settings = SolverSettings { pseudo_tolerance: 0.0, max_pseudo_iterations: 3, ..SolverSettings::default() };
    let zero = vec![0.0; g.cells()];
    let m = Momentum {
        grid: &g,
        rheology: &rheology,
        settings: &settings,
        dt: 1.0,
        pressure: &zero,
        shock_viscosity: &zero,
        nodes: &nodes,
        advection: &MomentumAdvection::zeros(g.nodes()),
        forcing: Forcing { water: [-0.5, 0.0], water_drag: 5.643, air_stress: None },
        u_old: &u,
        v_old: &v,
    };
    let (mut u1, mut v1) = (u.clone(), v.clone());
    let mut eta = vec![0.0; g.cells()];
    let report = m.solve(&mut u1, &mut v1, &mut eta, &mut Work::new(&g)).unwrap().report;
    assert_eq!(report.residual_history, vec![0.0; 4]);
    assert_eq!((report.pseudo_iterations, report.line_search_failures, report.line_search_halvings), (3, 3, 0));
    assert_eq!((u1, v1), (u, v), "a zero step leaves the velocities as they were");
}

/// Newton's iteration count on a loaded channel: the base case on 20 m cells, 8 particles per
/// cell, 30 fixed steps of 1 s. With the symmetrised primal-dual tangent for every plastic cell
/// and the dual damped with the line search, these steps took 169 iterations, the first 29
/// (measured); with the secant tangent for cells whose dual is inside the yield surface and
/// the dual's full step (`solver/src/momentum/newton.rs`), 137 and at most 15. Bounds between
/// the two, so that the secant undone shows: at most 150 in all and 20 in a step, every step
/// converged. (The dual's full step matters only where the line search shortens a step, which
/// it does not here: damping the dual again leaves this count as it is; on 10 m cells over
/// 200 s, measured with an earlier form of the secant aimed at e* = 0, it took the mean from
/// 9.69 to 9.46 iterations a step and the largest from 36 to 29.)
#[test]
fn newton_takes_at_most_twenty_iterations_a_step_on_the_loaded_channel() {
    let scene = Scene::default()
        .with_overrides(&["domain.cell_size=20", "ice.particles_per_cell=8", "time.duration=30", "time.adaptive=false"])
        .unwrap();
    let out = Simulation::run(&scene, |_, _| {}).unwrap();
    let its: Vec<u32> = out.diagnostics.iter().map(|d| d.momentum.pseudo_iterations).collect();
    assert!(out.diagnostics.iter().all(|d| d.momentum.converged), "{its:?}");
    let total: u32 = its.iter().sum();
    assert!(total <= 150 && its.iter().all(|&k| k <= 20), "{total} iterations: {its:?}");
}
