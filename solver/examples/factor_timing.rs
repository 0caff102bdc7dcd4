//! Time the banded Cholesky factorisations on a base-case-sized band (13,362 unknowns, half
//! bandwidth 105): `cargo run --release -p icepic-solver --example factor_timing`. Prints the
//! minimum over repeats (the machine may be shared).

use icepic_solver::linear::banded::{BandMatrix, Factorisation};
use std::time::Instant;

fn main() {
    let (n, bw) = (13362, 105);
    let mut a = BandMatrix::zeros(n, bw);
    for r in 0..n {
        for c in r.saturating_sub(bw)..r {
            a.add(r, c, (((r * 7 + c * 13) % 17) as f64 - 8.0) / 1000.0);
        }
        a.add(r, r, 2.0);
    }
    for method in [Factorisation::RowDot, Factorisation::Tiled] {
        let mut best = f64::INFINITY;
        for _ in 0..7 {
            let mut m = a.clone();
            let t = Instant::now();
            m.factor_with(method).unwrap();
            best = best.min(t.elapsed().as_secs_f64());
            std::hint::black_box(&m);
        }
        println!(
            "{method:?}: {:.2} ms ({:.2} G multiply-adds/s)",
            best * 1e3,
            n as f64 * (bw * bw) as f64 / 2.0 / best / 1e9
        );
    }
}
