#!/usr/bin/env bash
# The README's test command, exactly, plus the formatting check that the repository keeps.
set -euo pipefail
cd "$(dirname "$0")/.."

cargo fmt --all -- --check
# No incremental cache on CI: a clean clone never reuses it, and it doubles the disk the build needs.
if [[ "${CI:-}" == "true" ]]; then export CARGO_INCREMENTAL=0; fi
cargo test --workspace
