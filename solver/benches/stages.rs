//! Criterion benches of each stage of one base-case step (the book's Performance page): the paper's
//! base case (130 x 50 cells of 10 m, 30 particles per cell, dt = 1 s) taken `WARM_STEPS` steps
//! in, when the ice has reached the structure and is deforming. Each bench repeats one stage on
//! that state; stages that change their input get a fresh copy per iteration (not timed).
//!
//! `cargo bench -p icepic-solver --bench stages`; `ICEPIC_BENCH_WARM_STEPS` changes the state;
//! `-- tangent` runs only the direct solvers on the Newton tangent.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use icepic_solver::grid::CENTRE;
use icepic_solver::linear::banded::BandedCholesky;
use icepic_solver::linear::sparse::{SparseCholesky, SparseOrdering};
use icepic_solver::linear::{sor, LinearSolver, SymmetricSystem};
use icepic_solver::momentum::{Momentum, Work};
use icepic_solver::particle_to_grid::particles_to_grid;
use icepic_solver::rheology::viscosities;
use icepic_solver::settings::{Factorisation, LinearMethod, NonlinearMethod};
use icepic_solver::stress_divergence::viscous_stencil;
use icepic_solver::{particle_advection, pressure, ridging, weights, Scene, Simulation, State};

const WARM_STEPS: usize = 30;

/// The base case `WARM_STEPS` in: the simulation and state after that step, and the
/// velocities before it (the u^n of its momentum solve).
struct Fixture {
    sim: Simulation,
    state: State,
    u_old: Vec<f64>,
    v_old: Vec<f64>,
}

fn fixture() -> Fixture {
    let steps = std::env::var("ICEPIC_BENCH_WARM_STEPS").ok().and_then(|s| s.parse().ok()).unwrap_or(WARM_STEPS);
    let scene = Scene::default();
    let (mut sim, mut state) = Simulation::new(&scene).expect("base case is valid");
    let (mut u_old, mut v_old) = (state.u.clone(), state.v.clone());
    for _ in 0..steps {
        u_old.clone_from(&state.u);
        v_old.clone_from(&state.v);
        sim.step(&mut state).expect("base case runs");
    }
    Fixture { sim, state, u_old, v_old }
}

/// The u system of App. B at the fixture's velocities (eta, drag and inertia from them).
fn u_system(f: &Fixture) -> SymmetricSystem {
    let sim = &f.sim;
    let g = *sim.grid();
    let mut eta = vec![0.0; g.cells()];
    viscosities(&g, sim.rheology(), &f.state.pressure, &f.state.u, &f.state.v, &mut eta);
    let mut stencil = vec![[0.0; 9]; g.nodes()];
    viscous_stencil(&g, &eta, &mut stencil);
    let mut sys = SymmetricSystem::new(g, 1);
    let dt = sim.scene().time.dt;
    let drag = sim.forcing().water_drag;
    for n in 0..g.nodes() {
        let (a, m) = (sim.nodes().area[n], sim.nodes().mass[n]);
        let d = drag * (f.state.u[n] - sim.forcing().water[0]).hypot(f.state.v[n]);
        let scale = a * (m / dt + d);
        sys.scale[n] = scale;
        let row = sys.stencil_mut(n);
        row.copy_from_slice(&stencil[n]);
        row[CENTRE] += scale;
        sys.rhs[n] = a * (m * f.u_old[n] / dt + d * sim.forcing().water[0]);
        sys.fixed[n] = sim.nodes().fixed_u[n];
    }
    sys
}

fn stages(c: &mut Criterion) {
    let f = fixture();
    let g = *f.sim.grid();
    let dt = f.sim.scene().time.dt;
    let mut group = c.benchmark_group("stage");
    group.sample_size(20);

    group.bench_function("advection", |b| {
        b.iter_batched_ref(
            || f.state.particles.clone(),
            |p| black_box(particle_advection::advect(&g, &f.state.u, &f.state.v, dt, p)),
            BatchSize::LargeInput,
        )
    });
    group.bench_function("grid_to_particles", |b| {
        let p = &f.state.particles;
        b.iter(|| {
            let mut s = 0.0;
            for k in 0..p.len() {
                let (u, v) = weights::velocity_at(&g, &f.state.u, &f.state.v, p.x[k], p.y[k]);
                s += u + v;
            }
            black_box(s)
        })
    });
    // Does a parallel advection pay? The same per-particle midpoint rule over fixed chunks of
    // particles (disjoint outputs, so bit-identical to the serial loop whatever the thread
    // count), on pools of 1 and 2 threads.
    let serial = {
        let mut p = f.state.particles.clone();
        advect_positions(&g, &f.state.u, &f.state.v, dt, &mut p.x, &mut p.y);
        (p.x, p.y)
    };
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool");
        let mut p = f.state.particles.clone();
        pool.install(|| advect_positions_parallel(&g, &f.state.u, &f.state.v, dt, &mut p.x, &mut p.y));
        assert!(p.x.iter().zip(&serial.0).all(|(a, b)| a.to_bits() == b.to_bits()));
        assert!(p.y.iter().zip(&serial.1).all(|(a, b)| a.to_bits() == b.to_bits()));
        group.bench_function(format!("advection_positions_rayon_{threads}_threads"), |b| {
            b.iter_batched_ref(
                || (f.state.particles.x.clone(), f.state.particles.y.clone()),
                |(x, y)| pool.install(|| advect_positions_parallel(&g, &f.state.u, &f.state.v, dt, x, y)),
                BatchSize::LargeInput,
            )
        });
    }
    group.bench_function("advection_positions_serial", |b| {
        b.iter_batched_ref(
            || (f.state.particles.x.clone(), f.state.particles.y.clone()),
            |(x, y)| advect_positions(&g, &f.state.u, &f.state.v, dt, x, y),
            BatchSize::LargeInput,
        )
    });
    let mut fields = f.sim.ice().clone();
    group.bench_function("particles_to_grid", |b| {
        b.iter(|| particles_to_grid(&g, black_box(&f.state.particles), &mut fields))
    });
    // Ridging starts from the fields as particles_to_grid leaves them (concentrations above 1).
    particles_to_grid(&g, &f.state.particles, &mut fields);
    group.bench_function("ridging", |b| {
        b.iter_batched_ref(
            || (fields.clone(), f.state.particles.clone()),
            |(fl, p)| black_box(ridging::correct(&g, fl, p)),
            BatchSize::LargeInput,
        )
    });
    let mut p = vec![0.0; g.cells()];
    group.bench_function("pressure", |b| {
        b.iter(|| pressure::pressure(&f.sim.scene().rheology, black_box(f.sim.ice()), &mut p))
    });
    let mut eta = vec![0.0; g.cells()];
    group.bench_function("viscosities", |b| {
        b.iter(|| viscosities(&g, f.sim.rheology(), &f.state.pressure, black_box(&f.state.u), &f.state.v, &mut eta))
    });
    let sys = u_system(&f);
    let mut x = f.state.u.clone();
    group.bench_function("sor_sweep", |b| b.iter(|| black_box(sor::sweep(&sys, &mut x, 1.5))));
    group.finish();

    let mut group = c.benchmark_group("momentum_solve");
    group.sample_size(10);
    let methods = [
        ("newton_tiled", NonlinearMethod::Newton, Factorisation::Tiled),
        ("newton_row_dot", NonlinearMethod::Newton, Factorisation::RowDot),
    ];
    let sparse = ("newton_sparse_cholesky", NonlinearMethod::Newton, Factorisation::Tiled);
    let mut tangent = None;
    for (name, nonlinear, factorisation) in methods.into_iter().chain([sparse]) {
        let mut settings = f.sim.scene().solver.clone();
        settings.nonlinear = nonlinear;
        settings.factorisation = factorisation;
        // The banded rows name their solver: the default is the sparse one.
        settings.linear = if name == sparse.0 { LinearMethod::SparseCholesky } else { LinearMethod::Direct };
        let m = Momentum {
            grid: &g,
            rheology: f.sim.rheology(),
            settings: &settings,
            dt,
            pressure: &f.state.pressure,
            shock_viscosity: f.sim.shock_viscosity(),
            nodes: f.sim.nodes(),
            advection: f.sim.advection(),
            forcing: f.sim.forcing(),
            u_old: &f.u_old,
            v_old: &f.v_old,
        };
        let mut work = Work::new(&g);
        let mut eta = vec![0.0; g.cells()];
        // One solve outside the bench (which a filter may skip) leaves the step's last tangent.
        let (mut u, mut v) = (f.u_old.clone(), f.v_old.clone());
        m.solve(&mut u, &mut v, &mut eta, &mut work).expect("solves");
        tangent = work.last_system().cloned();
        group.bench_function(name, |b| {
            b.iter_batched_ref(
                || (f.u_old.clone(), f.v_old.clone()),
                |(u, v)| black_box(m.solve(u, v, &mut eta, &mut work).expect("solves")),
                BatchSize::LargeInput,
            )
        });
    }
    group.finish();

    // One linear solve (fill, factorise, solve) of the last Newton tangent of the
    // fixture's step, by each direct solver (the book's Performance page).
    let tangent = tangent.expect("Newton assembled a tangent");
    let mut group = c.benchmark_group("tangent");
    group.sample_size(20);
    let solvers: [(&str, Box<dyn LinearSolver>); 3] = [
        ("banded_tiled", Box::new(BandedCholesky::new(Factorisation::Tiled))),
        ("sparse_nested_dissection", Box::new(SparseCholesky::new(SparseOrdering::NestedDissection))),
        ("sparse_amd", Box::new(SparseCholesky::new(SparseOrdering::Amd))),
    ];
    for (name, mut solver) in solvers {
        let mut x = vec![0.0; tangent.dofs()];
        group.bench_function(name, |b| b.iter(|| black_box(solver.solve(&tangent, &mut x).expect("SPD"))));
    }
    group.finish();

    // One whole step on the default pool (RAYON_NUM_THREADS, else all cores), and on pools of
    // 1 and 2 threads: what the parallel stages (advection, the tangent's cell blocks, the dual
    // update) give.
    let mut group = c.benchmark_group("step");
    group.sample_size(10);
    group.bench_function("base_case", |b| {
        b.iter_batched_ref(
            || (f.sim.clone(), f.state.clone()),
            |(sim, state)| black_box(sim.step(state).expect("steps")),
            BatchSize::LargeInput,
        )
    });
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool");
        group.bench_function(format!("base_case_{threads}_threads"), |b| {
            b.iter_batched_ref(
                || (f.sim.clone(), f.state.clone()),
                |(sim, state)| pool.install(|| black_box(sim.step(state).expect("steps"))),
                BatchSize::LargeInput,
            )
        });
    }
    group.finish();
}

/// The position update of [`particle_advection::advect`] (midpoint rule, wall reflection), without the
/// removal at the open edges.
fn advect_positions(g: &icepic_solver::grid::Grid, u: &[f64], v: &[f64], dt: f64, x: &mut [f64], y: &mut [f64]) {
    let width = g.width();
    for (px, py) in x.iter_mut().zip(y.iter_mut()) {
        let (u0, v0) = weights::velocity_at(g, u, v, *px, *py);
        let (xm, ym) = (*px + 0.5 * dt * u0, (*py + 0.5 * dt * v0).clamp(0.0, width));
        let (um, vm) = weights::velocity_at(g, u, v, xm, ym);
        *px += dt * um;
        let yn = *py + dt * vm;
        *py = if yn < 0.0 {
            -yn
        } else if yn > width {
            2.0 * width - yn
        } else {
            yn
        }
        .clamp(0.0, width);
    }
}

/// [`advect_positions`] over chunks of 4096 particles in parallel.
fn advect_positions_parallel(
    g: &icepic_solver::grid::Grid,
    u: &[f64],
    v: &[f64],
    dt: f64,
    x: &mut [f64],
    y: &mut [f64],
) {
    use rayon::prelude::*;
    x.par_chunks_mut(4096).zip(y.par_chunks_mut(4096)).for_each(|(x, y)| advect_positions(g, u, v, dt, x, y));
}

criterion_group!(benches, stages);
criterion_main!(benches);
