//! Criterion benches of the banded Cholesky on a band of the base case's size (13,362
//! unknowns, half bandwidth 105: Newton's tangent over the node columns touching ice), for
//! each [`Factorisation`], and of the triangular solves.
//!
//! `cargo bench -p icepic-solver --bench factorisation`

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use icepic_solver::linear::banded::{BandMatrix, Factorisation};

fn band(n: usize, bw: usize) -> BandMatrix {
    let mut a = BandMatrix::zeros(n, bw);
    for r in 0..n {
        for c in r.saturating_sub(bw)..r {
            a.add(r, c, (((r * 7 + c * 13) % 17) as f64 - 8.0) / 1000.0);
        }
        a.add(r, r, 2.0);
    }
    a
}

fn factorisation(c: &mut Criterion) {
    let a = band(13362, 105);
    let mut group = c.benchmark_group("cholesky");
    group.sample_size(20);
    for (name, method) in [("row_dot", Factorisation::RowDot), ("tiled", Factorisation::Tiled)] {
        group.bench_function(format!("factor_{name}"), |b| {
            b.iter_batched_ref(|| a.clone(), |m| m.factor_with(method).expect("SPD"), BatchSize::LargeInput)
        });
    }
    let mut l = a.clone();
    l.factor_with(Factorisation::Tiled).expect("SPD");
    let rhs: Vec<f64> = (0..l.n).map(|k| (k % 7) as f64).collect();
    group.bench_function("solve_in_place", |b| {
        b.iter_batched_ref(|| rhs.clone(), |x| l.solve_in_place(black_box(x)), BatchSize::SmallInput)
    });
    group.finish();
}

criterion_group!(benches, factorisation);
criterion_main!(benches);
