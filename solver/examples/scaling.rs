//! Cost follows the ice: run the base case for a short time (default 40 s) with more open
//! water and with more or fewer particles, and print the CPU time of each run and its stages.
//! `cargo run --release -p icepic-solver --example scaling [-- SECONDS]`.
//! CPU time is the thread's (/proc/thread-self/schedstat), so that a shared machine's waiting
//! for a core is not counted; the stage times are wall-clock (StepDiagnostics).

use icepic_solver::{Scene, Simulation};

fn cpu_seconds() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next().and_then(|x| x.parse::<f64>().ok()))
        .map_or(f64::NAN, |ns| ns * 1e-9)
}

fn main() {
    let duration: f64 = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(40.0);
    let cases: [(&str, &[&str]); 5] = [
        ("base case", &[]),
        // 300 m more channel upstream of the ice: the open water doubles (150,000 -> 300,000 m^2).
        ("open water doubled", &["domain.length=1600"]),
        ("15 particles per cell", &["ice.particles_per_cell=15"]),
        ("60 particles per cell", &["ice.particles_per_cell=60"]),
        ("120 particles per cell", &["ice.particles_per_cell=120"]),
    ];
    println!(
        "{:<24} {:>9} {:>8} {:>8} {:>8} {:>8} {:>8} {:>9}",
        "case", "particles", "cpu s", "wall s", "advect", "p2g", "ridging", "momentum"
    );
    for (name, sets) in cases {
        let mut sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        sets.push(format!("time.duration={duration}"));
        let scene = Scene::default().with_overrides(&sets).expect("valid scene");
        let mut best: Option<(f64, icepic_solver::RunOutput)> = None;
        for _ in 0..2 {
            let c0 = cpu_seconds();
            let out = Simulation::run(&scene, |_, _| {}).expect("runs");
            let cpu = cpu_seconds() - c0;
            if best.as_ref().is_none_or(|(b, _)| cpu < *b) {
                best = Some((cpu, out));
            }
        }
        let (cpu, out) = best.expect("two runs");
        let sum = |f: fn(&icepic_solver::diagnostics::StageTimes) -> f64| {
            out.diagnostics.iter().map(|d| f(&d.times)).sum::<f64>()
        };
        println!(
            "{:<24} {:>9} {:>8.2} {:>8.2} {:>8.3} {:>8.3} {:>8.3} {:>9.2}",
            name,
            out.diagnostics.first().map_or(0, |d| d.particles),
            cpu,
            out.summary.wall_seconds,
            sum(|t| t.advect),
            sum(|t| t.particles_to_grid),
            sum(|t| t.ridging),
            sum(|t| t.momentum),
        );
    }
}
