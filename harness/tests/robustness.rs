//! The reduced robustness sweep (`regression::robustness`): the first 12 points of the sweep on
//! 20 m cells for at most 60 s each, with the default solver settings. Every scene must run to
//! its duration with every step converged; the full sweep (200 scenes on 5-20 m cells, to the
//! plateau) is `icepic sweep`.

use icepic_harness::regression::robustness::{plan, reduced, render_row, run_point};

#[test]
fn the_reduced_sweep_runs_every_scene_to_its_end_with_every_step_converged() {
    let results: Vec<_> = plan(12).into_iter().map(reduced).map(|p| run_point(&p)).collect();
    let rows: Vec<String> = results.iter().map(render_row).collect();
    for r in &results {
        assert!(r.held(), "scene {} did not hold:\n{}", r.point.index, rows.join("\n"));
        assert_eq!(r.final_time_seconds, r.point.duration, "{}", render_row(r));
        assert!(r.peak_fx_newtons > 0.0, "the ice loads the structure: {}", render_row(r));
    }
}
