//! Cell fields of the base case at given times, one CSV per time (PREFIX-tT.csv): centre,
//! concentration A, thickness h, pressure p, Delta, the floe-length law's smoothed rate g (NaN
//! for the paper's law), div u, the shock viscosity zeta, eta and the step's Fx. Used for the
//! diagnosis on the book's floe-length page. `cargo run --release -p icepic-solver --example
//! cell_fields -- PREFIX T1,T2,... [KEY=VALUE]...` (overrides as for `icepic run --set`).
use icepic_solver::step_control::StepControl;
use icepic_solver::strain::Gradients;
use icepic_solver::{Scene, Simulation};
use std::io::Write;
fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let prefix = &args[0];
    let times: Vec<f64> = args[1].split(',').map(|s| s.parse().unwrap()).collect();
    let mut scene = Scene::default();
    for a in &args[2..] {
        scene = scene.with_override(a).unwrap();
    }
    let (mut sim, mut state) = Simulation::new(&scene).unwrap();
    let mut control = StepControl::new(&scene);
    let mut k = 0;
    while !control.done(&state) && k < times.len() {
        let r = control.advance(&mut sim, &mut state).unwrap();
        if r.force.t + 1e-9 >= times[k] {
            let g = *sim.grid();
            let mut f = std::fs::File::create(format!("{prefix}-t{}.csv", times[k])).unwrap();
            writeln!(f, "x,y,A,h,p,delta,g,div,zeta,eta,fx").unwrap();
            for i in 0..g.nx {
                for j in 0..g.ny {
                    let c = g.cell(i, j);
                    let (x, y) = g.cell_xy(i, j);
                    let gr = Gradients::of_cell(&g, i, j, &state.u, &state.v);
                    let gg = if state.rates.len() == g.cells() { state.rates[c] } else { f64::NAN };
                    writeln!(
                        f,
                        "{x},{y},{},{},{},{},{},{},{},{},{}",
                        sim.ice().concentration[c],
                        sim.ice().thickness[c],
                        state.pressure[c],
                        gr.delta(),
                        gg,
                        gr.divergence(),
                        sim.shock_viscosity()[c],
                        sim.eta()[c],
                        r.force.fx
                    )
                    .unwrap();
                }
            }
            k += 1;
        }
    }
}
