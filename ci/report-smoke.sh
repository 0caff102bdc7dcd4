#!/usr/bin/env bash
# Browser check of the HTML report (outside cargo test): load it in headless Chromium and
# require no console message, no load error, every image decoded with a non-zero size, and
# the run page's headline shown, with the design force that `icepic run --json` printed.
#
#   bash ci/report-smoke.sh [REPORT.html]
#
# Without an argument it makes one: a tiny run with its uncertainty study (--uncertainty, five
# runs of a few seconds) and `icepic report --level test --run`, with the icepic binary that
# `cargo test` built (target/debug/icepic, optimised by the test profile), else `cargo build
# --release`. With a report given, the headline's number is not compared (no run to compare
# with). Without chromium it skips loudly (exit 0), except on CI (CI=true), where it fails:
# .ci/run installs it (`apt-get install -y chromium`, Debian).
set -euo pipefail
cd "$(dirname "$0")/.."

browser=$(command -v chromium || command -v chromium-browser || true)
if [ -z "$browser" ]; then
    if [ "${CI:-}" = "true" ]; then
        echo "report-smoke: FAILED: chromium is not installed (apt-get install -y chromium)" >&2
        exit 1
    fi
    echo "report-smoke: SKIPPED: chromium is not installed (apt-get install -y chromium)" >&2
    exit 0
fi

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

if [ $# -ge 1 ]; then
    cp "$1" "$work/report.html"
else
    icepic=target/debug/icepic
    if [ ! -x "$icepic" ]; then
        cargo build --release -q
        icepic=target/release/icepic
    fi
    # 1300 x 500 m at 25 m cells (50 / 25 / 12.5 m in the study), 4 particles per cell, 20 s.
    "$icepic" run --set domain.cell_size=25 --set ice.particles_per_cell=4 --set time.duration=20 \
        --set record.fields_every=5 --uncertainty --json --out "$work/run" >"$work/run.json" 2>"$work/run.err" || {
        echo "report-smoke: FAILED: icepic run" >&2
        cat "$work/run.err" >&2
        exit 1
    }
    # The design force to 4 decimals in MN, as the headline prints it.
    want=$(python3 -c 'import json,sys; print("%.4f" % (json.load(open(sys.argv[1]))["design_force"]["peak_newtons"] / 1e6))' "$work/run.json")
    "$icepic" report --level test --run "$work/run/run.mcap" --out "$work/report.html"
fi

expected=$(grep -o '<img ' "$work/report.html" | wc -l)
if [ "$expected" -eq 0 ]; then
    echo "report-smoke: FAILED: the report has no image" >&2
    exit 1
fi

# A copy with a probe right after <head> (the report writes it on a line of its own): it
# records load errors, and once the page has loaded writes what it found into the DOM, which
# --dump-dom prints.
cat >"$work/probe.js" <<'PROBE'
<script>window.__e=[];addEventListener("error",function(e){__e.push(String(e.message||(e.target&&e.target.src)||e))},true);addEventListener("load",function(){var im=[].slice.call(document.images);var bad=im.filter(function(i){var r=i.getBoundingClientRect();return !(i.complete&&i.naturalWidth>0&&i.naturalHeight>0&&r.width>0&&r.height>0)});var hd=document.getElementById("design-force");var hr=hd?hd.getBoundingClientRect():null;var shown=hd&&hr.width>0&&hr.height>0?hd.innerText.replace(/\s+/g," "):"none";var p=document.createElement("pre");p.id="smoke";p.textContent="SMOKE images="+im.length+" bad="+bad.length+" errors="+__e.length+" "+__e.join("|")+"\nHEADLINE "+shown;document.body.appendChild(p)});</script>
PROBE
grep -qx '<head>' "$work/report.html" || { echo "report-smoke: FAILED: no <head> line" >&2; exit 1; }
sed "/^<head>\$/r $work/probe.js" "$work/report.html" >"$work/probe.html"

timeout 120 "$browser" --headless --no-sandbox --disable-gpu --disable-background-networking \
    --disable-component-update --disable-sync --no-first-run --user-data-dir="$work/profile" \
    --enable-logging=stderr --v=0 --window-size=1280,1000 --virtual-time-budget=10000 \
    --dump-dom "file://$work/probe.html" >"$work/dom.html" 2>"$work/stderr.txt" || {
    echo "report-smoke: FAILED: chromium exited with an error" >&2
    tail -20 "$work/stderr.txt" >&2
    exit 1
}

result=$(grep -o '<pre id="smoke">SMOKE [^<]*' "$work/dom.html" | sed 's/^<pre id="smoke">//' || true)
headline=$(grep -o '^HEADLINE [^<]*' "$work/dom.html" | sed 's/^HEADLINE //' || true)
console=$(grep -E 'CONSOLE|Uncaught|Failed to load' "$work/stderr.txt" || true)
echo "report-smoke: $(du -k "$work/report.html" | cut -f1) KiB, $expected <img> in the file; browser: ${result:-no probe result}"
echo "report-smoke: headline shown: ${headline:-none}"
if [ -n "$console" ]; then
    echo "report-smoke: FAILED: console output:" >&2
    echo "$console" >&2
    exit 1
fi
if [ "$result" != "SMOKE images=$expected bad=0 errors=0 " ]; then
    echo "report-smoke: FAILED: expected \"SMOKE images=$expected bad=0 errors=0\"" >&2
    exit 1
fi
case "$headline" in
"Design force Fx = "*" MN at t = "*) ;;
*)
    echo "report-smoke: FAILED: the page shows no design-force headline" >&2
    exit 1
    ;;
esac
if [ -n "${want:-}" ] && [[ "$headline" != "Design force Fx = $want MN "* ]]; then
    echo "report-smoke: FAILED: the headline does not show the run's design force $want MN" >&2
    exit 1
fi
echo "report-smoke: passed"
