//! Print one line per accepted step (through the step controller, as `icepic run` steps):
//! force, iterations, final residual, where it is largest, the residual history, and the
//! attempts rejected before it. `cargo run --release -p icepic-solver --example probe -- [SCENE.toml]
//! [KEY=VALUE]...` (overrides as for `icepic run --set`).
use icepic_solver::step_control::StepControl;
use icepic_solver::{Scene, Simulation};
fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut scene = Scene::default();
    for a in &args {
        if a.ends_with(".toml") {
            scene = Scene::from_toml(&std::fs::read_to_string(a).unwrap()).unwrap();
            continue;
        }
        scene = scene.with_override(a).unwrap();
    }
    let (mut sim, mut state) = Simulation::new(&scene).unwrap();
    let mut control = StepControl::new(&scene);
    while !control.done(&state) {
        let r = control.advance(&mut sim, &mut state).unwrap();
        let m = &r.diagnostics.momentum;
        let (i, j) = sim.grid().node_ij(m.residual_node);
        let h: Vec<String> = m
            .residual_history
            .iter()
            .step_by((m.residual_history.len() / 12).max(1))
            .map(|x| format!("{x:.1e}"))
            .collect();
        println!(
            "ls={} t={} fx={:.3e} line={:.3e} it={} res={:.2e} at ({i},{j}) u={:.3e} hist {} rejected {:?}",
            m.line_search_failures,
            r.force.t,
            r.force.fx,
            r.force.fx_line,
            m.pseudo_iterations,
            m.residual,
            state.u[m.residual_node],
            h.join(" "),
            r.diagnostics.rejected
        );
    }
}
