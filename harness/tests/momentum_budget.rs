//! The structure's reported force against the run's momentum budget
//! (`checks::momentum_budget`): both components hold to the solver's residual, and a reported
//! force with the sign of Fy flipped, or Fx 1 % off, fails the claim (the defect planted in the
//! measured record, as a slip in the force stage would leave it).

use icepic_harness::check::runner::Level;
use icepic_harness::check::Verdict;
use icepic_harness::checks::momentum_budget;

#[test]
fn the_reported_force_is_the_ice_momentum_and_drag_budget_in_both_components() {
    let m = momentum_budget::measure(&momentum_budget::scene(Level::Test));
    let (steps, _) = m.as_ref().expect("the run completes");
    let b = steps.iter().max_by(|a, b| a.fx.total_cmp(&b.fx)).unwrap();
    eprintln!("at the peak: {b:?}");
    for r in momentum_budget::claims(&m) {
        assert_eq!(r.verdict, Verdict::Pass, "{}: {:e} ({:?}; {:?})", r.id, r.measured, r.metrics, r.notes);
    }
    let planted = |edit: fn(&mut momentum_budget::StepBudget)| {
        let mut p = m.clone().unwrap();
        p.0.iter_mut().for_each(edit);
        momentum_budget::claims(&Ok(p))
    };
    let r = planted(|b| b.fy = -b.fy);
    assert_eq!(r[1].verdict, Verdict::Fail, "Fy with its sign flipped passes: {:e}", r[1].measured);
    let r = planted(|b| b.fx *= 1.01);
    assert_eq!(r[0].verdict, Verdict::Fail, "Fx 1 % off passes: {:e}", r[0].measured);
}
