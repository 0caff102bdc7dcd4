//! `icepic run --plot`, `icepic plot` and `icepic report` end to end, on a tiny scene.

mod common;
use common::{icepic, text, TINY};

const FILES: [&str; 8] = [
    "fig2_force.png",
    "fig2_force.svg",
    "fig3_concentration.png",
    "fig3_concentration.svg",
    "fig4_sigma_xx.png",
    "fig4_sigma_xx.svg",
    "fig5_velocity.png",
    "fig5_velocity.svg",
];

#[test]
fn run_plot_writes_each_figure_beside_the_run_file() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("tiny.toml");
    std::fs::write(&scene, TINY).unwrap();
    let out = dir.path().join("out");
    let o = icepic(&["run", scene.to_str().unwrap(), "--out", out.to_str().unwrap(), "--plot"]);
    assert!(o.status.success(), "{}", text(&o));
    for f in FILES {
        assert!(std::fs::metadata(out.join(f)).map(|m| m.len() > 0).unwrap_or(false), "{f}");
    }
    assert!(text(&o).contains("captured during the run"), "{}", text(&o));
}

#[test]
fn plot_says_whether_it_read_snapshots_or_reran_the_scene() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("tiny.toml");
    std::fs::write(&scene, TINY).unwrap();
    for (every, says) in [("0", "rerunning the stored scene"), ("2", "read from the run file's snapshots")] {
        let out = dir.path().join(format!("run{every}"));
        let set = format!("record.fields_every={every}");
        let o = icepic(&["run", scene.to_str().unwrap(), "--set", &set, "--out", out.to_str().unwrap()]);
        assert!(o.status.success(), "{}", text(&o));
        let figs = dir.path().join(format!("figs{every}"));
        let o = icepic(&["plot", out.join("run.mcap").to_str().unwrap(), "--out", figs.to_str().unwrap()]);
        assert!(o.status.success(), "{}", text(&o));
        assert!(text(&o).contains(says), "fields_every = {every}: {}", text(&o));
        for f in FILES {
            assert!(figs.join(f).is_file(), "{f}");
        }
    }
}

#[test]
fn plot_of_a_missing_file_is_bad_input() {
    let o = icepic(&["plot", "/nonexistent/run.mcap"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("error: /nonexistent/run.mcap"), "{}", text(&o));
}

#[test]
fn report_from_verify_json_is_written_atomically_and_names_missing_inputs() {
    use icepic_harness::check::{CheckResult, Expected};
    let dir = tempfile::tempdir().unwrap();
    let r = CheckResult::new("c", "c.claim", "a claim", "q", 0.5, Expected::AtMost { bound: 1.0 }, "why");
    let json = serde_json::json!({"solver_version": "x", "level": "quick", "failed": 0, "results": [r]});
    let verify = dir.path().join("verify.json");
    std::fs::write(&verify, json.to_string()).unwrap();
    let html = dir.path().join("report.html");
    let o = icepic(&["report", "--verify", verify.to_str().unwrap(), "--out", html.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o));
    let page = std::fs::read_to_string(&html).unwrap();
    assert!(page.contains("<code>c.claim</code>") && page.contains("not available"), "{page}");
    let names: Vec<String> =
        std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert_eq!(names.len(), 2, "no temporary file left: {names:?}");
    let o = icepic(&["report", "--verify", html.to_str().unwrap(), "--out", html.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "a file that is not verify --json output is bad input: {}", text(&o));
    assert_eq!(std::fs::read_to_string(&html).unwrap(), page, "and the old report is untouched");
}

/// `--out` may name a folder: the report is `report.html` inside it (it used to fail with "Is a
/// directory"), for a folder that exists and for a new one given with a trailing slash.
#[test]
fn report_out_may_be_a_folder() {
    use icepic_harness::check::{CheckResult, Expected};
    let dir = tempfile::tempdir().unwrap();
    let r = CheckResult::new("c", "c.claim", "a claim", "q", 0.5, Expected::AtMost { bound: 1.0 }, "why");
    let json = serde_json::json!({"solver_version": "x", "level": "quick", "failed": 0, "results": [r]});
    let verify = dir.path().join("verify.json");
    std::fs::write(&verify, json.to_string()).unwrap();
    let existing = dir.path().join("out");
    std::fs::create_dir(&existing).unwrap();
    let new = format!("{}/", dir.path().join("new").display());
    for out in [existing.to_str().unwrap(), new.as_str()] {
        let o = icepic(&["report", "--verify", verify.to_str().unwrap(), "--out", out]);
        assert!(o.status.success(), "--out {out}: {}", text(&o));
        let page = std::fs::read_to_string(std::path::Path::new(out).join("report.html")).unwrap();
        assert!(page.contains("<code>c.claim</code>"), "--out {out}");
    }
}

/// The report shows a known failure as known (amber, its reason and band beside it), not as a
/// red failure, and states whether the gate passes.
#[test]
fn report_shows_a_known_failure_as_known_not_as_a_failure() {
    use icepic_harness::check::{CheckResult, Expected, KnownMark};
    let dir = tempfile::tempdir().unwrap();
    let mut r = CheckResult::new("c", "c.claim", "a claim", "q", 2.0, Expected::AtMost { bound: 1.0 }, "why");
    r.mark_known(Some(KnownMark::new("A known finding.", 1.5, 2.5)));
    let json = serde_json::json!({"solver_version": "x", "level": "quick", "failed": 0, "results": [r]});
    let verify = dir.path().join("verify.json");
    std::fs::write(&verify, json.to_string()).unwrap();
    let html = dir.path().join("report.html");
    let o = icepic(&["report", "--verify", verify.to_str().unwrap(), "--out", html.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o));
    let page = std::fs::read_to_string(&html).unwrap();
    assert!(page.contains("<td class=\"known\">known</td>") && !page.contains("<td class=\"fail\">"), "{page}");
    assert!(page.contains("A known finding. (pinned in [1.500, 2.500])"), "{page}");
    assert!(page.contains("the gate passes"), "{page}");
}
