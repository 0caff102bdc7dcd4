#!/usr/bin/env bash
# The book and the Python run-file reader, as CI runs them after ci/test.sh:
# 1. mdbook (installed only when missing: `cargo install mdbook --locked`, version pinned, without
#    the serve/watch features, about 3 minutes of CPU) builds docs/ into docs/book/, and
#    ci/check-book-links.py fails on any broken relative link, image, include or #anchor in the
#    book and the README;
# 2. golden/read_mcap.py (the documented independent reader; Python's `mcap` package installed
#    only when missing) reads a fresh run file of `icepic run --out` and every golden file.
set -euo pipefail
cd "$(dirname "$0")/.."
MDBOOK_VERSION=0.5.4

# --- 1. the book ------------------------------------------------------------------------------
if ! command -v mdbook >/dev/null || [ "$(mdbook --version)" != "mdbook v$MDBOOK_VERSION" ]; then
    echo "docs: installing mdbook $MDBOOK_VERSION"
    cargo install mdbook --locked --version "$MDBOOK_VERSION" --no-default-features --features search
fi
export PATH="$HOME/.cargo/bin:$PATH"
mdbook build docs 2>&1 | tee /tmp/icepic-mdbook.log
# mdbook reports a missing include or a bad SUMMARY entry as an error or a warning: neither may pass.
if grep -E '^\S* *(ERROR|WARN)' /tmp/icepic-mdbook.log >/dev/null; then
    echo "docs: FAIL: mdbook printed warnings or errors" >&2
    exit 1
fi
python3 ci/check-book-links.py

# --- 2. the Python reader on a fresh run file and the goldens -----------------------------------
if ! python3 -c 'import mcap' 2>/dev/null; then
    echo "docs: installing the Python mcap package"
    python3 -m pip install --quiet mcap
fi
cargo build -q --profile test --bin icepic
RUN=$(mktemp -d /tmp/icepic-docs.XXXXXX)
trap 'rm -rf "$RUN"' EXIT
target/debug/icepic run scenes/example.toml --set domain.cell_size=20 --set time.duration=40 --out "$RUN" >/dev/null
python3 golden/read_mcap.py "$RUN/run.mcap" golden/*.mcap
echo "docs: the book built with its links whole; the Python reader read a fresh run file and the goldens"
