//! The tension cut-off in closed form where it binds: ice drawn away from a structure with the
//! viscoplastic regularisation (harness/src/checks/tension_cutoff.rs).

mod common;

use std::sync::OnceLock;

use common::{assert_pass, assert_pass_or_known, claim};
use icepic_harness::check::runner::Level;
use icepic_harness::check::{CheckResult, Verdict};
use icepic_harness::checks::tension_cutoff;

fn results() -> &'static [CheckResult] {
    static R: OnceLock<Vec<CheckResult>> = OnceLock::new();
    R.get_or_init(|| tension_cutoff::check(Level::Test))
}

/// Tolerance: 64 eps of p (the roundings of eta, the stress and its principal values).
#[test]
fn where_the_cut_off_binds_the_principal_stresses_are_zero_and_minus_two_p() {
    assert_pass(claim(results(), "tension_cutoff.uniaxial_extension"));
}

/// A known failure (`check::known_failures`): the momentum solve does not cap the rate part of
/// eta, so the structure feels a pull the reported stress shows as zero.
#[test]
fn the_structure_feels_the_reported_stress_or_is_a_known_failure() {
    assert_pass_or_known(claim(results(), "tension_cutoff.structure_feels_reported_stress"), Level::Test);
}

/// Planted defects from the test side: the solver run without the cut-off (its largest
/// principal stress tensile) or with tau 10 % above the claim's (eta off the closed form) while
/// the claim keeps the nominal rheology; the claim must fail.
#[test]
fn no_cut_off_or_another_relaxation_time_fails_the_closed_form() {
    let nominal = tension_cutoff::scene(Level::Test);
    for (what, edit) in [
        (
            "no cut-off",
            (|s: &mut icepic_solver::Scene| s.rheology.tension_cutoff = false) as fn(&mut icepic_solver::Scene),
        ),
        ("tau x 1.1", |s| s.rheology.relaxation_time *= 1.1),
    ] {
        let mut perturbed = nominal.clone();
        edit(&mut perturbed);
        let r = tension_cutoff::claims(&perturbed, &nominal);
        let c = claim(&r, "tension_cutoff.uniaxial_extension");
        assert_eq!(c.verdict, Verdict::Fail, "{what}: measured {:e}, bound {}", c.measured, c.expected.describe());
    }
}
