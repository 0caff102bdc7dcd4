//! The book's run-file reference (docs/src/reference/run-file.md), generated from the
//! descriptions the writer puts into every file's JSON schemas ([`super::schema`]) and the field
//! names of the snapshots ([`super::fields`]), so that the page and the files cannot disagree
//! (tests/docs_reference.rs compares the committed page with this).

use super::fields::{CELLS_TOPIC, CELL_FIELDS, NODES_TOPIC};
use super::format::{DIAGNOSTICS_TOPIC, FORCE_TOPIC, FORMAT};

/// The whole page as markdown.
pub fn run_file_reference_markdown() -> Result<String, super::schema::UndescribedKey> {
    let (force, diagnostics) = super::schema::channel_rows()?;
    Ok(format!(
        "<!-- Generated from harness/src/record (schema.rs, fields.rs, reference.rs); do not edit:\n     \
         tests/docs_reference.rs fails when this page and the generator differ. -->\n\n\
         # Run-file reference\n\n\
         `icepic run --out DIR` writes `DIR/run.mcap`; the goldens `golden/*.mcap` are the same format\n\
         (`{format}`). It is a chunked, zstd-compressed [MCAP](https://mcap.dev) file with CRCs.\n\
         Every message is JSON; log and publish times are the simulation time in ns, and the sequence\n\
         number is the step. Numbers are written in the shortest form that reads back to the same\n\
         f64. Signs: x is along the channel, the drift is toward -x, and Fx > 0 is ice pushing the\n\
         structure downstream (see [Outputs](../guide/outputs.md#signs-and-directions)).\n\n\
         ## `{FORCE_TOPIC}`\n\n\
         Schema `icepic.ForceSample` (jsonschema), one message per step: the force history.\n\n\
         {force}\n\
         ## `{DIAGNOSTICS_TOPIC}`\n\n\
         Schema `icepic.StepDiagnostics` (jsonschema), one message per step; left out when the scene\n\
         sets `record.diagnostics = false`. The solver's per-step diagnostics, for plotting and\n\
         for checks; not results.\n\n\
         {diagnostics}\n\
         ## `{CELLS_TOPIC}` and `{NODES_TOPIC}`\n\n\
         Schema `foxglove.Grid` (JSON), one message every `record.fields_every` steps when that is\n\
         above 0 (the channels are there, with no messages, otherwise). Values are FLOAT32, rows\n\
         along y; the frame is `channel`, in metres.\n\n\
         - `{CELLS_TOPIC}`: one grid cell per model cell, origin (0, 0); fields {cells}: the\n  \
         concentration (-), the floe thickness (m), the pressure p of Eq. 2.5 (N/m) and -sigma_xx\n  \
         (compressive positive, N/m).\n\
         - `{NODES_TOPIC}`: one grid cell per velocity node, centred on it (origin (-dx/2, -dx/2));\n  \
         fields `u`, `v` (m/s).\n\n\
         ## Metadata and attachment\n\n\
         - `icepic.run`: `format`, `scene_toml` (the resolved scene), `settings_hash` (FNV-1a 64 of\n  \
         it), `solver_version`, `git_commit` (`+dirty` when tracked sources differ), `build_profile`,\n  \
         `created_utc`, `scene_source`, `overrides` (the `--set` list) and `summary` (the run's\n  \
         summary as JSON).\n\
         - `icepic.golden` (golden files only): `name`, `scene_file`, `tolerances`, `refresh_command`.\n\
         - Attachment: the scene file as given (`NAME.toml`, `application/toml`), or the resolved\n  \
         scene for the built-in default.\n\n\
         Readers: `icepic plot RUN.mcap`, Foxglove, and `python3 golden/read_mcap.py RUN.mcap`\n\
         (`pip install mcap`).\n",
        format = FORMAT,
        cells = CELL_FIELDS.iter().map(|f| format!("`{f}`")).collect::<Vec<_>>().join(", "),
    ))
}
