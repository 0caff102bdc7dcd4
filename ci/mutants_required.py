"""The mutants that must be caught (ci/mutants-required.txt), resolved to cargo-mutants names.

A line is `file | marker | mutation`, or `file | marker | mutation | package test ...` to run
the mutant against those tests of that package (default: all of icepic-solver's). Lines with
the same tests form a group, run by one cargo-mutants call.

  mutants_required.py groups LIST                the groups, as names for output folders
  mutants_required.py files LIST GROUP           the source files of a group
  mutants_required.py filters LIST GROUP         one cargo-mutants --re filter a mutant
  mutants_required.py tests LIST GROUP           the package and the test targets of a group
  mutants_required.py check LIST GROUPS OUTCOMES...
                                                 exit 1 unless every listed mutant of GROUPS
                                                 (comma-separated) ran and was caught
"""
import json
import re
import sys


def entries(path):
    for n, raw in enumerate(open(path), 1):
        line = raw.rstrip("\n")
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        parts = [p.strip() for p in line.split(" | ")]
        if len(parts) == 3:
            parts.append("icepic-solver")
        if len(parts) != 4:
            sys.exit(f"{path}:{n}: expected 'file | marker | mutation [| package tests]', got {line!r}")
        yield n, parts


def pattern(path, n, file, marker, mutation):
    """A regex matching exactly the listed mutant's name (file:line:col: mutation in fn)."""
    if not marker:
        return re.escape(file) + r":\d+:\d+: " + re.escape(mutation) + r"$"
    text = marker.replace("^", "")
    src = open(file).read().splitlines()
    hits = [k for k, s in enumerate(src, 1) if text in s]
    if len(hits) != 1:
        sys.exit(f"{path}:{n}: marker {text!r} is on {len(hits)} lines of {file}, not one")
    k = hits[0]
    at = src[k - 1].index(text)
    op = mutation.split()[1] if mutation.startswith("replace ") else None
    col = r"\d+"
    if "^" in marker:
        col = str(at + marker.index("^") + 1)
    elif op and marker.startswith(op):
        col = str(at + 1)
    return re.escape(f"{file}:{k}:") + col + ": " + re.escape(mutation) + r"( in .*)?$"


def main():
    verb, path = sys.argv[1], sys.argv[2]
    items = [(n, p, pattern(path, n, *p[:3])) for n, p in entries(path)]
    group = lambda p: re.sub(r"[^A-Za-z0-9_-]+", "_", p[3])
    mine = [(n, p, rx) for n, p, rx in items if len(sys.argv) < 4 or group(p) == sys.argv[3]]
    if verb == "groups":
        print(" ".join(sorted({group(p) for _, p, _ in items})))
    elif verb == "files":
        print(" ".join(sorted({p[0] for _, p, _ in mine})))
    elif verb == "filters":
        print("\n".join(rx for _, _, rx in mine))
    elif verb == "tests":
        print(mine[0][1][3])
    elif verb == "check":
        ran = sys.argv[3].split(",")
        mine = [(n, p, rx) for n, p, rx in items if group(p) in ran]
        outcomes = []
        for f in sys.argv[4:]:
            try:
                outcomes += json.load(open(f))["outcomes"]
            except OSError as e:
                sys.exit(f"no cargo-mutants outcomes to check ({e}): did the run start?")
        names = {}
        for o in outcomes:
            m = o.get("scenario", {})
            if isinstance(m, dict) and "Mutant" in m:
                mut = m["Mutant"]
                name = mut["name"]
                names[name] = o["summary"]
        bad = 0
        for n, p, rx in mine:
            found = [(k, v) for k, v in names.items() if re.search(rx, k)]
            if len(found) != 1:
                print(f"MISSING  {path}:{n}: {' | '.join(p[:3])} matched {len(found)} mutants run")
                bad += 1
                continue
            k, v = found[0]
            ok = v == "CaughtMutant"
            bad += not ok
            print(f"{'caught ' if ok else 'MISSED '}  {k}  ({v})")
        print(f"{len(mine) - bad} of {len(mine)} required mutants caught (groups {', '.join(ran)})")
        sys.exit(1 if bad else 0)
    else:
        sys.exit(__doc__)


if __name__ == "__main__":
    main()
