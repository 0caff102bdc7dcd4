#!/usr/bin/env bash
# Runs the mutants listed in ci/mutants-required.txt (the code slips the tests must catch), each
# against the tests its line names, and fails if a listed mutant survives or no longer exists.
# Needs cargo-mutants (`cargo install cargo-mutants --locked`). Some 20-40 s a mutant on the
# 2-core machine against the solver's tests, a minute or two against the harness's. Not part of
# .ci/run: run it after changing a physics file. Extra arguments go to cargo-mutants (e.g.
# --in-place to build in this tree instead of a copy).
set -euo pipefail
cd "$(dirname "$0")/.."
command -v cargo-mutants >/dev/null || { echo "cargo-mutants is not installed: cargo install cargo-mutants --locked" >&2; exit 2; }
list=ci/mutants-required.txt
outs=()
# MUTANTS_GROUPS (space-separated, as `mutants_required.py groups` names them) runs only those.
groups=${MUTANTS_GROUPS:-$(python3 ci/mutants_required.py groups "$list")}
for group in $groups; do
  out=target/mutants-required/$group
  mkdir -p "$out"
  args=()
  [ -n "${MUTANTS_JOBS:-}" ] && args+=(-j "$MUTANTS_JOBS")
  for f in $(python3 ci/mutants_required.py files "$list" "$group"); do args+=(-f "$f"); done
  while IFS= read -r re; do args+=(-F "$re"); done <<< "$(python3 ci/mutants_required.py filters "$list" "$group")"
  read -r package tests <<< "$(python3 ci/mutants_required.py tests "$list" "$group")"
  test_args=()
  # cargo-mutants 27 with --workspace tests the mutated package whatever --test-package says, so
  # another package's tests are added to its cargo test command.
  [ "$package" != icepic-solver ] && test_args+=(--cargo-test-arg="--package=$package")
  for t in $tests; do test_args+=(--cargo-test-arg="--test=$t"); done
  # cargo-mutants exits non-zero when a mutant is missed; the verdict below is the one that counts.
  PROPTEST_CASES=16 cargo mutants --no-config --workspace --test-package "$package" \
    --timeout-multiplier 3 --output "$out" "${args[@]}" "${test_args[@]}" "$@" || true
  outs+=("$out/mutants.out/outcomes.json")
done
python3 ci/mutants_required.py check "$list" "${groups// /,}" "${outs[@]}"
