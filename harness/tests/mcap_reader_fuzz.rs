//! Fuzzing the MCAP reader: arbitrary bytes, and a real recording truncated,
//! spliced or overwritten at random, never make `record::decode` panic; a damaged file is an
//! error. Counts: 2000 arbitrary inputs and 2000 mutations of a real file per `cargo test`
//! (PROPTEST_CASES raises both). A failing input is saved to `mcap_reader_fuzz.proptest-regressions`
//! beside this file (proptest's source-parallel persistence) and replayed first on every later
//! run: commit that file with the fix.

use std::sync::OnceLock;

use icepic_harness::record::{self, Provenance, RecordingInput};
use icepic_solver::{Scene, Simulation};
use proptest::prelude::*;
use proptest::test_runner::FileFailurePersistence;

/// A real recording of a tiny run.
fn good() -> &'static [u8] {
    static GOOD: OnceLock<Vec<u8>> = OnceLock::new();
    GOOD.get_or_init(|| {
        let s = Scene::default()
            .with_overrides(&[
                "domain.length=200",
                "domain.width=100",
                "domain.cell_size=20",
                "structure.width=40",
                "structure.center=[60,50]",
                "ice.x_min=100",
                "ice.x_max=200",
                "ice.particles_per_cell=4",
                "time.duration=3",
            ])
            .unwrap();
        let out = Simulation::run(&s, |_, _| {}).unwrap();
        let input = RecordingInput {
            scene: &s,
            scene_file: None,
            overrides: &[],
            provenance: Provenance::current(),
            golden: None,
        };
        record::encode(&out, &input).unwrap()
    })
}

fn cases() -> u32 {
    std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(2000)
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: cases(),
        failure_persistence: Some(Box::new(FileFailurePersistence::SourceParallel("proptest-regressions"))),
        ..ProptestConfig::default()
    })]

    #[test]
    fn arbitrary_bytes_never_panic_the_reader(bytes in proptest::collection::vec(any::<u8>(), 0..4096)) {
        let _ = record::decode(&bytes);
    }

    #[test]
    fn a_damaged_recording_is_an_error_not_a_panic(cut in 0usize..100_000, at in 0usize..100_000, junk in proptest::collection::vec(any::<u8>(), 1..64)) {
        let good = good();
        let cut = cut % good.len();
        let at = at % good.len();
        // Truncated.
        prop_assert!(record::decode(&good[..cut]).is_err());
        // Overwritten in place (if the junk changes anything, the CRCs must catch it).
        let mut bad = good.to_vec();
        let end = (at + junk.len()).min(bad.len());
        bad[at..end].copy_from_slice(&junk[..end - at]);
        if bad != good {
            prop_assert!(record::decode(&bad).is_err());
        }
        // Spliced: junk inserted.
        let mut spliced = good[..at].to_vec();
        spliced.extend_from_slice(&junk);
        spliced.extend_from_slice(&good[at..]);
        let _ = record::decode(&spliced);
    }
}
