#!/usr/bin/env bash
# The README's test command, exactly, plus the formatting check that the repository keeps.
set -euo pipefail
cd "$(dirname "$0")/.."

cargo fmt --all -- --check
cargo test --workspace
