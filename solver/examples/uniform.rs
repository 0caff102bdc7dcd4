use icepic_solver::{scene::Structures, Scene, Simulation};
fn main() {
    let mut s = Scene::default();
    for o in ["domain.cell_size=20", "ice.particles_per_cell=5", "ice.x_min=0", "time.duration=10"] {
        s = s.with_override(o).unwrap();
    }
    s.structure = Structures::Many(vec![]);
    let (mut sim, mut st) = Simulation::new(&s).unwrap();
    for k in 0..10 {
        let r = sim.step(&mut st).unwrap();
        let g = sim.grid;
        let row: Vec<String> = (0..=g.nx).step_by(4).map(|i| format!("{:.1e}", st.u[g.node(i, 12)] + 0.5)).collect();
        let c: Vec<String> =
            (0..g.nx).step_by(8).map(|i| format!("{:.3}", sim.fields.concentration[g.cell(i, 12)])).collect();
        println!(
            "step {k} it {} res {:.1e}\n u+V {}\n c {}",
            r.diagnostics.momentum.pseudo_iterations,
            r.diagnostics.momentum.residual,
            row.join(" "),
            c.join(" ")
        );
    }
}
