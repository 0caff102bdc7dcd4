#!/usr/bin/env bash
# Runs the mutants listed in ci/mutants-required.txt (the code slips the solver's tests must
# catch) against the solver's tests, and fails if a listed mutant survives or no longer exists.
# Needs cargo-mutants (`cargo install cargo-mutants --locked`). Some 20-40 s a mutant on the
# 2-core machine. Not part of .ci/run: run it after changing a physics file. Extra arguments go
# to cargo-mutants (e.g. --in-place to build in this tree instead of a copy).
set -euo pipefail
cd "$(dirname "$0")/.."
command -v cargo-mutants >/dev/null || { echo "cargo-mutants is not installed: cargo install cargo-mutants --locked" >&2; exit 2; }
out=target/mutants-required
filters=$(python3 ci/mutants_required.py filters ci/mutants-required.txt)
files=$(python3 ci/mutants_required.py files ci/mutants-required.txt)
args=()
[ -n "${MUTANTS_JOBS:-}" ] && args+=(-j "$MUTANTS_JOBS")
for f in $files; do args+=(-f "$f"); done
while IFS= read -r re; do args+=(-F "$re"); done <<< "$filters"
# cargo-mutants exits non-zero when a mutant is missed; the verdict below is the one that counts.
PROPTEST_CASES=16 cargo mutants --no-config --workspace --test-package icepic-solver \
  --timeout-multiplier 3 --output "$out" "${args[@]}" "$@" || true
python3 ci/mutants_required.py check ci/mutants-required.txt "$out/mutants.out/outcomes.json"
