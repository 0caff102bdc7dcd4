//! The parallel stages (particle advection, the Newton tangent's assembly) give the same bits
//! for any thread count: each parallel task writes its own outputs and every sum keeps its
//! order on one thread.

use icepic_solver::{Scene, Simulation};

/// Bits of everything a run carries from step to step, after `steps` steps of the base case at
/// 20 m cells and 8 particles per cell (the ice touches the structure from the first step,
/// so the tangent has plastic and rigid cells), on a pool of `threads` threads.
fn run_bits(threads: usize, steps: usize) -> Vec<u64> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("thread pool");
    pool.install(|| {
        let mut scene = Scene::default();
        for o in ["domain.cell_size=20", "ice.particles_per_cell=8"] {
            scene = scene.with_override(o).expect("valid override");
        }
        let (mut sim, mut state) = Simulation::new(&scene).expect("valid scene");
        let mut bits = Vec::new();
        for _ in 0..steps {
            let r = sim.step(&mut state).expect("steps");
            assert!(r.diagnostics.momentum.converged);
            bits.extend([r.force.fx, r.force.fy, r.force.max_stress].map(f64::to_bits));
        }
        let p = &state.particles;
        for field in [&state.u, &state.v, &p.x, &p.y, &p.volume] {
            bits.extend(field.iter().map(|x| x.to_bits()));
        }
        bits
    })
}

#[test]
fn a_run_on_two_threads_is_bit_identical_to_one_on_one_thread() {
    let steps = 15;
    let (one, two) = (run_bits(1, steps), run_bits(2, steps));
    assert_eq!(one.len(), two.len(), "particle counts differ");
    let first = one.iter().zip(&two).position(|(a, b)| a != b);
    assert_eq!(first, None, "first differing value at index {first:?}");
}
