//! Claims about the time step of a run: fixed by default, adaptive on request
//! (`solver/src/step_control.rs`).

use std::ops::ControlFlow;

use icepic_solver::step_control::{RejectReason, GROWTH, GROW_AFTER};
use icepic_solver::{RunOutput, Scene, Simulation};

fn scene(overrides: &[&str]) -> Scene {
    // The 1 s step these claims were measured at (the default is 3 s).
    let mut all = vec!["domain.cell_size=20", "ice.particles_per_cell=8", "time.duration=30", "time.dt=1"];
    all.extend_from_slice(overrides);
    Scene::default().with_overrides(&all).unwrap()
}

fn run(s: &Scene) -> RunOutput {
    Simulation::run(s, |_, _| {}).unwrap()
}

/// Without `time.adaptive` the controller only counts steps: the same forces, bit for bit, as
/// calling `Simulation::step` by hand, every step of `time.dt` and nothing rejected.
#[test]
fn fixed_steps_are_what_step_gives() {
    let s = scene(&[]);
    let out = run(&s);
    let (mut sim, mut state) = Simulation::new(&s).unwrap();
    let by_hand: Vec<_> = (0..s.steps()).map(|_| sim.step(&mut state).unwrap().force).collect();
    assert_eq!(out.forces, by_hand);
    assert!(out.diagnostics.iter().all(|d| d.dt == s.time.dt && d.rejected.is_empty()));
    assert_eq!(out.summary.rejected_steps, 0);
}

/// A nonlinear iteration limit of 9, too low for some steps at dt = 1 s (this scene's fixed
/// steps need 2-15 Newton iterations, the first one 15), makes them fail (10 rejected attempts
/// beside 101 kept steps, measured: the first step down to 1/512 s, one more at 13 s); each is
/// retried from the saved state with half the step until it converges. Claims: every kept step converged; each rejection halves the attempt
/// before it and the kept step is half the last rejected one; the step never exceeds dt_max
/// and grows by at most GROWTH after GROW_AFTER kept steps; the steps sum to the duration
/// (to round-off of the additions); the run is bit-reproducible.
#[test]
fn a_failed_step_is_retried_with_half_the_step() {
    let s = scene(&["time.adaptive=true", "solver.max_pseudo_iterations=9"]);
    let out = run(&s);
    assert!(out.summary.rejected_steps > 0, "the limit should make some steps fail");
    assert_eq!(out.summary.unconverged_solves, 0);
    let mut t = 0.0;
    let mut since_change = 0;
    let mut previous = s.time.dt;
    for d in &out.diagnostics {
        assert!(d.momentum.converged, "step at t = {}", d.t);
        assert!(d.dt <= s.time.dt_max(), "dt {} > dt_max", d.dt);
        for (k, r) in d.rejected.iter().enumerate() {
            if k == 0 {
                assert!(r.dt <= GROWTH * previous * (1.0 + 1e-12), "first attempt {} after {previous}", r.dt);
            } else {
                assert_eq!(r.dt, 0.5 * d.rejected[k - 1].dt, "attempt {k} at t = {}", d.t);
            }
            assert_eq!(r.reason, RejectReason::Unconverged);
        }
        if let Some(last) = d.rejected.last() {
            assert_eq!(d.dt, 0.5 * last.dt, "kept step after a rejection at t = {}", d.t);
            since_change = 0;
        } else if d.dt > previous {
            assert!(since_change >= GROW_AFTER, "grew after {since_change} steps");
            assert!(d.dt <= GROWTH * previous * (1.0 + 1e-12), "grew from {previous} to {}", d.dt);
            since_change = 0;
        }
        since_change += 1;
        t += d.dt;
        previous = d.dt;
    }
    assert!((t - s.time.duration).abs() < 1e-12 * s.time.duration, "steps sum to {t}");
    assert!((out.forces.last().unwrap().t - s.time.duration).abs() < 1e-12 * s.time.duration);
    assert_eq!(run(&s).forces, out.forces);
}

/// Each adaptive step keeps the Courant number of the speed it starts from (the largest node
/// speed of the step before) at or below `time.cfl`. At cfl = 0.02 on 20 m cells a 0.5 m/s
/// drift allows 0.8 s, so the bound binds; tolerance: round-off of one division.
#[test]
fn adaptive_steps_respect_the_courant_number() {
    let s = scene(&["time.adaptive=true", "time.cfl=0.02"]);
    let mut start_speed = vec![s.drift.speed];
    let out = Simulation::run_with(&s, |_, state, _| {
        start_speed.push(state.u.iter().zip(&state.v).fold(0.0_f64, |m, (u, v)| m.max(u.hypot(*v))));
        ControlFlow::Continue(())
    })
    .unwrap();
    let dx = s.domain.cell_size;
    let mut binds = false;
    for (d, speed) in out.diagnostics.iter().zip(&start_speed) {
        let courant = speed * d.dt / dx;
        assert!(courant <= 0.02 * (1.0 + 1e-12), "Courant number {courant} at t = {}", d.t);
        binds |= courant > 0.02 * (1.0 - 1e-9);
    }
    assert!(binds, "the bound never bound");
    assert!((out.forces.last().unwrap().t - s.time.duration).abs() < 1e-12 * s.time.duration);
}

/// With `time.max_pressure_change` the splitting-error estimate bounds every kept step, and
/// the step follows it: on the 20 m base case at 8 particles per cell (60 s, dt_max 10 s) a
/// bound of 0.02 lets the step grow from 1 s by GROWTH to 2.24 s and then holds it at
/// 1.45-2.24 s as the estimate's rate changes (35 steps, none rejected; measured). Claims: every kept step is within the bound unless it is at dt_min; the next step
/// is sized from the estimate (it shrinks after a step whose estimate exceeded the target);
/// the steps sum to the duration; the same scene gives the same steps and forces, bit for bit.
#[test]
fn the_pressure_change_bound_holds_at_every_kept_step_and_sizes_the_next() {
    let s = scene(&["time.adaptive=true", "time.dt_max=10", "time.max_pressure_change=0.02", "time.duration=60"]);
    let bound = 0.02;
    let out = run(&s);
    let dt_min = s.time.dt_min();
    for d in &out.diagnostics {
        assert!(d.momentum.converged);
        assert!(
            d.pressure_change <= bound || d.dt <= 2.0 * dt_min,
            "t = {}: estimate {} above the bound at dt {}",
            d.t,
            d.pressure_change,
            d.dt
        );
        for r in &d.rejected {
            if r.reason == RejectReason::PressureChange {
                assert!(r.pressure_change > bound);
            }
        }
    }
    let grew = out.diagnostics.iter().any(|d| d.dt > s.time.dt);
    assert!(grew, "the step never grew past dt while the estimate allowed it");
    for w in out.diagnostics.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        let target = icepic_solver::step_control::PRESSURE_CHANGE_TARGET * bound;
        if a.pressure_change > target && b.rejected.is_empty() && b.t < s.time.duration {
            assert!(
                b.dt < a.dt,
                "t = {}: estimate {} above the target, yet the step did not shrink",
                a.t,
                a.pressure_change
            );
        }
    }
    let total: f64 = out.diagnostics.iter().map(|d| d.dt).sum();
    assert!((total - s.time.duration).abs() < 1e-9);
    assert_eq!(run(&s).forces, out.forces, "bit-reproducible");
}
