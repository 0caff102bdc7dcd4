//! The book's reference pages are generated from the code, and the committed pages must equal
//! the generators' output, so CI fails when a key or a channel changes without its page: the
//! scene reference from `icepic_solver::scene::keys` (the same table `icepic scene` prints as
//! comments) and the run-file reference from the descriptions the writer puts into every run
//! file's schemas. `ICEPIC_BLESS_DOCS=1 cargo test --test docs_reference` rewrites the pages.

use std::process::Command;

use icepic_solver::Scene;

fn page(name: &str) -> String {
    format!("{}/docs/src/reference/{name}", env!("CARGO_MANIFEST_DIR"))
}

fn assert_page(name: &str, generated: &str) {
    let path = page(name);
    if std::env::var_os("ICEPIC_BLESS_DOCS").is_some() {
        std::fs::write(&path, generated).unwrap();
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    if committed != generated {
        let line = committed.lines().zip(generated.lines()).position(|(a, b)| a != b);
        panic!(
            "{path} differs from its generator (first at line {}): ICEPIC_BLESS_DOCS=1 cargo test --test docs_reference",
            line.map_or("end".into(), |l| (l + 1).to_string())
        );
    }
}

#[test]
fn the_scene_reference_page_is_the_key_tables_rendering() {
    assert_page("scene.md", &Scene::reference_markdown());
}

#[test]
fn the_run_file_reference_page_is_the_schemas_rendering() {
    assert_page("run-file.md", &icepic_harness::record::run_file_reference_markdown().unwrap());
}

fn icepic(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_icepic")).args(args).output().unwrap();
    assert!(out.status.success(), "icepic {args:?}: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

#[test]
fn icepic_scene_prints_commented_toml_that_reads_back_to_the_base_case() {
    let text = icepic(&["scene"]);
    assert_eq!(Scene::from_toml(&text).unwrap(), Scene::default());
    assert!(
        text.contains("# Threshold strain rate e0 in Eq. 2.7 (paper: 1e-20). [1/s; > 0]"),
        "e0 documented:\n{text}"
    );
    assert!(text.contains("\ne0 = 1e-20\n"), "e0 printed as 1e-20:\n{text}");
    assert!(text.contains("\n# cfl =   (when unset, "), "an unset optional key is shown commented out");
}

#[test]
fn icepic_scene_reference_prints_the_book_page() {
    assert_eq!(icepic(&["scene", "--reference"]), Scene::reference_markdown());
}
