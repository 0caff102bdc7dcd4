#!/usr/bin/env bash
# The README's test command, exactly, plus the formatting and lint checks that the repository keeps.
set -euo pipefail
cd "$(dirname "$0")/.."

cargo fmt --all -- --check
# No module import circle (a.rs uses b, b.rs uses a, or longer) in any workspace crate; the
# self-test plants one and must find it.
python3 ci/check-import-cycles.py --self-test
python3 ci/check-import-cycles.py
# No incremental cache on CI: a clean clone never reuses it, and it doubles the disk the build needs.
if [[ "${CI:-}" == "true" ]]; then export CARGO_INCREMENTAL=0; fi
# Every lint of every target is an error: warnings that pile up hide the one that matters.
cargo clippy --workspace --all-targets -- -D warnings
cargo test --workspace
