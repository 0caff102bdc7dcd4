//! The rounded summary of `icepic verify --quick` (each claim's verdict, its measured value and
//! bound to two significant digits, one for round-off quantities: `check::Rounding`, and a known
//! failure's pinned band) is held in an insta snapshot, so that a change in a verdict or a value
//! is reviewed. Every claim enters it, the known failures with their values; no claim that fails
//! the gate can (a failure outside `check::known_failures`, a known failure outside its band, or
//! one that passes). Update with
//! `INSTA_UPDATE=always cargo test -p icepic-harness --test verify_quick_snapshot` (or
//! `cargo insta review`) after checking the change; with CI=true a mismatch fails.

use icepic_harness::check::known_failures::audit;
use icepic_harness::check::runner::Level;
use icepic_harness::check::snapshot_rows;

#[test]
fn verify_quick_summary_is_reviewed_and_fails_only_where_known() {
    let results = icepic_harness::check::suite::run_all(Level::Quick, |_| {});
    if let Err(errors) = audit(&results, Level::Quick) {
        panic!("{}", errors.join("\n"));
    }
    let rows = snapshot_rows(&results).unwrap_or_else(|e| panic!("{e}"));
    insta::assert_yaml_snapshot!("verify_quick", rows);
}
