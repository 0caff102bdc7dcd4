//! Print the convergence evidence for a scene (default: the reduced base case).
use icepic_harness::convergence::*;
use icepic_solver::Scene;
fn main() {
    let mut scene = Scene::default();
    for a in std::env::args().skip(1) {
        scene = scene.with_override(&a).unwrap();
    }
    let rows = budget_sweep(&scene, &[1.0, 2.0, 4.0, 8.0, 16.0, 32.0], |s, k| {
        s.with_override(&format!("solver.max_pseudo_iterations={k}")).unwrap()
    });
    println!("newton: cap peak_MN t change unconverged mean_it wall");
    for r in &rows {
        println!(
            "{:>4} {:.4} {:>5} {:.2e} {:>4} {:.1} {:.1}",
            r.setting,
            r.peak_fx / 1e6,
            r.peak_time,
            r.change,
            r.unconverged_steps,
            r.mean_iterations,
            r.wall_seconds
        );
    }
    let zh = scene.with_override("solver.nonlinear=\"zhang_hibler\"").unwrap();
    let rows = budget_sweep(&zh, &[1.0, 2.0, 4.0, 8.0, 16.0, 32.0], |s, k| {
        s.with_override(&format!("solver.max_pseudo_iterations={k}")).unwrap()
    });
    println!("zhang-hibler direct: cap peak_MN t change unconverged mean_it wall");
    for r in &rows {
        println!(
            "{:>4} {:.4} {:>5} {:.2e} {:>4} {:.1} {:.1}",
            r.setting,
            r.peak_fx / 1e6,
            r.peak_time,
            r.change,
            r.unconverged_steps,
            r.mean_iterations,
            r.wall_seconds
        );
    }
    for h in hard_steps(&scene).unwrap() {
        println!(
            "{} (step {}, t={}): {:?}",
            h.label,
            h.step,
            h.t,
            h.residual.iter().map(|x| format!("{x:.1e}")).collect::<Vec<_>>()
        );
    }
    for r in yield_surface_study(&scene, scene.steps() / 2, &[1, 2, 4, 8, 16, 32]).unwrap() {
        println!("{:?}", r);
    }
}
