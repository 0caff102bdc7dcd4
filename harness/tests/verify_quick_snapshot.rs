//! The rounded summary of `icepic verify --quick` (one leading digit per claim, and the verdict)
//! is held in an insta snapshot, so that a change in a verdict or a leading digit is reviewed.
//! Update with `INSTA_UPDATE=always cargo test -p icepic-harness --test verify_quick_snapshot`
//! (or `cargo insta review`) after checking the change; with CI=true a mismatch fails.

use icepic_harness::check::runner::Level;
use icepic_harness::check::snapshot_rows;

#[test]
fn verify_quick_summary_is_reviewed() {
    let results = icepic_harness::check::suite::run_all(Level::Quick, |_| {});
    insta::assert_yaml_snapshot!("verify_quick", snapshot_rows(&results));
}
