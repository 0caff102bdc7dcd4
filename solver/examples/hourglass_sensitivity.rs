//! How much the base case's force depends on the stiffness of the cell-scale (hourglass) modes:
//! the run with the constant 1/sqrt(6) of `strain::HOURGLASS` as it is (`plain`) or doubled
//! (`doubled`, the planted defect `HourglassDoubled`), printing the peak and the 150-250 s mean
//! of Fx (the book's floe-length page). `cargo run --release -p icepic-solver --example
//! hourglass_sensitivity -- plain|doubled [KEY=VALUE]...`.
use icepic_solver::planted::{self, Bug};
use icepic_solver::step_control::StepControl;
use icepic_solver::{Scene, Simulation};
fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let doubled = args[0] == "doubled";
    let mut scene = Scene::default();
    for a in &args[1..] {
        scene = scene.with_override(a).unwrap();
    }
    let run = || {
        let (mut sim, mut state) = Simulation::new(&scene).unwrap();
        let mut control = StepControl::new(&scene);
        let mut f = Vec::new();
        let mut unconv = 0;
        while !control.done(&state) {
            let r = control.advance(&mut sim, &mut state).unwrap();
            unconv += usize::from(!r.diagnostics.momentum.converged);
            f.push((r.force.t, r.force.fx, r.diagnostics.dt));
        }
        (f, unconv)
    };
    let (f, unconv) = if doubled { planted::with(Bug::HourglassDoubled, run) } else { run() };
    let peak = f.iter().map(|x| x.1).fold(0.0, f64::max);
    let (mut s, mut w) = (0.0, 0.0);
    for &(t, fx, dt) in &f {
        if t > 150.0 && t <= 250.0 {
            s += fx * dt;
            w += dt;
        }
    }
    println!("{args:?}: peak {:.4} MN mean150-250 {:.4} MN unconverged {unconv}", peak / 1e6, s / w / 1e6);
}
