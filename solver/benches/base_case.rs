//! The whole default base case (the built-in scene: 130 x 50 cells of 10 m, 30 particles per
//! cell, 300 s at the default step), start to end, on the default pool and on pools of 1 and
//! 2 threads: the number the book's Performance page quotes, measured by criterion (ten
//! samples, some 15-40 s each) rather than by a timed test. The run's result is checked to be
//! the converged one, so that a faster but unconverged solve does not pass for a speed-up.
//! `cargo bench -p icepic-solver --bench base_case`.

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use icepic_solver::{Scene, Simulation};

fn base_case(c: &mut Criterion) {
    let scene = Scene::default();
    let mut group = c.benchmark_group("run");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(200));
    group.warm_up_time(Duration::from_secs(1));
    let run = |scene: &Scene| {
        let out = Simulation::run(scene, |_, _| {}).expect("the base case runs to its end");
        assert_eq!(out.summary.unconverged_solves, 0, "every step converged");
        black_box(out.summary.peak_fx_newtons)
    };
    group.bench_function("base_case", |b| b.iter(|| run(&scene)));
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool");
        group.bench_function(format!("base_case_{threads}_threads"), |b| b.iter(|| pool.install(|| run(&scene))));
    }
    group.finish();
}

criterion_group!(benches, base_case);
criterion_main!(benches);
