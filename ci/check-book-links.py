#!/usr/bin/env python3
"""Check the internal links of the book (docs/src) and of the README: every relative link, image
and include directive must name a file that exists, and every #anchor a heading of its page (with
mdBook's heading ids). External links (http, https, mailto) are not fetched. Exit 1 listing every
broken link.

Usage: python3 ci/check-book-links.py [REPO_ROOT]"""
import os
import re
import sys

LINK = re.compile(r"!?\[(?:[^\]\[]|\[[^\]]*\])*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
INCLUDE = re.compile(r"\{\{#include\s+([^}\s]+)\s*\}\}")
HEADING = re.compile(r"^(#{1,6})\s+(.*?)\s*#*\s*$")
FENCE = re.compile(r"^\s*(```|~~~)")


def without_code(text):
    """The text with fenced code blocks and inline code spans blanked (links there are not links)."""
    out, fenced = [], False
    for line in text.split("\n"):
        if FENCE.match(line):
            fenced = not fenced
            out.append("")
            continue
        out.append("" if fenced else re.sub(r"`[^`]*`", "``", line))
    return "\n".join(out)


def heading_id(title):
    """mdBook's id of a heading: markup removed, lower case, spaces to '-', other punctuation
    but '-' and '_' dropped."""
    text = re.sub(r"`([^`]*)`", r"\1", title)
    text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", text)
    text = re.sub(r"<[^>]+>", "", text)
    text = text.replace("*", "")
    out = []
    for c in text.strip().lower():
        if c.isalnum() or c in "-_":
            out.append(c)
        elif c.isspace():
            out.append("-")
    return "".join(out)


def expand_includes(path, text, seen=()):
    def sub(m):
        target = os.path.normpath(os.path.join(os.path.dirname(path), m.group(1)))
        if not os.path.isfile(target) or target in seen:
            return ""
        with open(target, encoding="utf-8") as f:
            return expand_includes(target, f.read(), seen + (target,))

    return INCLUDE.sub(sub, text)


def anchors(path, cache={}):
    if path not in cache:
        with open(path, encoding="utf-8") as f:
            text = without_code(expand_includes(path, f.read()))
        ids, counts = set(), {}
        for line in text.split("\n"):
            m = HEADING.match(line)
            if m:
                base = heading_id(m.group(2))
                n = counts.get(base, 0)
                ids.add(base if n == 0 else f"{base}-{n}")
                counts[base] = n + 1
        cache[path] = ids
    return cache[path]


def check_file(path, root):
    broken = []
    with open(path, encoding="utf-8") as f:
        raw = f.read()
    for m in INCLUDE.finditer(raw):
        target = os.path.normpath(os.path.join(os.path.dirname(path), m.group(1)))
        if not os.path.isfile(target):
            broken.append(f"{os.path.relpath(path, root)}: include {m.group(1)}: no such file")
    text = without_code(raw)
    for m in LINK.finditer(text):
        target = m.group(1)
        if re.match(r"^[a-z][a-z0-9+.-]*:", target):  # http:, https:, mailto:
            continue
        file_part, _, anchor = target.partition("#")
        dest = path if not file_part else os.path.normpath(os.path.join(os.path.dirname(path), file_part))
        where = f"{os.path.relpath(path, root)}: link {target}"
        if not os.path.exists(dest):
            broken.append(f"{where}: no such file")
        elif anchor and dest.endswith(".md") and anchor not in anchors(dest):
            broken.append(f"{where}: no heading #{anchor} in {os.path.relpath(dest, root)}")
    return broken


def main(root):
    src = os.path.join(root, "docs", "src")
    files = [os.path.join(root, "README.md")]
    for d, _, names in os.walk(src):
        files += [os.path.join(d, n) for n in sorted(names) if n.endswith(".md")]
    broken = [b for f in files for b in check_file(f, root)]
    for b in broken:
        print(f"broken: {b}", file=sys.stderr)
    print(f"{len(files)} pages checked, {len(broken)} broken links")
    return 1 if broken else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..")))
