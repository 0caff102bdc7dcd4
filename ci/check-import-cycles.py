#!/usr/bin/env python3
"""Check that no workspace crate has a circle of module imports: if a.rs names b (by `use`, or a
path `crate::b::..`, `super::..`, `self::..` in its code) and b.rs names a, directly or through
other modules, the two cannot be read or changed one without the other. Exit 1 listing every
circle found (one per strongly connected component, as a path of modules).

A module is a file (`lib.rs`/`main.rs` the crate root, `a.rs` or `a/mod.rs` the module `a`);
inline `mod name { .. }` blocks (tests) belong to their file. A path names the longest module
that is a prefix of it (`crate::momentum::Work` names `momentum`, `crate::momentum::newton::X`
names `momentum::newton`); declaring a child (`mod b;`) is not a use of it.

Usage: python3 ci/check-import-cycles.py [CRATE_SRC_DIR ...]   (default: the workspace crates)
       python3 ci/check-import-cycles.py --self-test            (plants circles, checks they are found)

It fails on a circle planted in the real solver, e.g.
  cp -r solver/src /tmp/plant && sed -i '1i use crate::run::Summary;' /tmp/plant/diagnostics.rs
  python3 ci/check-import-cycles.py /tmp/plant   # diagnostics -> run -> diagnostics, exit 1"""
import os
import re
import sys
import tempfile

CRATES = ["src", "solver/src", "harness/src", "viz/src"]
PATH = re.compile(r"(?<![\w:])(crate|super|self)((?:\s*::\s*\w+)+)")
USE = re.compile(r"\buse\s+([^;]*);")
# A bare path from the current module's child: `newton::Newton` in momentum/mod.rs.
CHILD = re.compile(r"(?<![\w:])(\w+)\s*::")


def strip(text):
    """The code with comments, string and char literals blanked (line breaks kept)."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            i = n if j < 0 else j
        elif text.startswith("/*", i):
            depth, i = 1, i + 2
            while i < n and depth:
                if text.startswith("/*", i):
                    depth, i = depth + 1, i + 2
                elif text.startswith("*/", i):
                    depth, i = depth - 1, i + 2
                else:
                    out.append("\n" if text[i] == "\n" else "")
                    i += 1
        elif c == "r" and re.match(r'r#*"', text[i:i + 10]) and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")):
            hashes = re.match(r'r(#*)"', text[i:]).group(1)
            end = text.find('"' + hashes, i + 2 + len(hashes))
            chunk = text[i:end + 1 + len(hashes)]
            out.append('""' + "\n" * chunk.count("\n"))
            i = end + 1 + len(hashes)
        elif c == '"':
            j = i + 1
            while j < n and text[j] != '"':
                j += 2 if text[j] == "\\" else 1
            out.append('""' + "\n" * text[i:j].count("\n"))
            i = j + 1
        elif c == "'" and re.match(r"'(\\.|[^\\'])'|'\\u\{[0-9a-fA-F]+\}'|'\\x[0-9a-fA-F]{2}'", text[i:i + 12]):
            m = re.match(r"'(\\.|[^\\'])'|'\\u\{[0-9a-fA-F]+\}'|'\\x[0-9a-fA-F]{2}'", text[i:])
            out.append("' '")
            i += len(m.group(0))
        else:
            out.append(c)
            i += 1
    return "".join(out)


def expand(tree):
    """The paths of a use tree: `a::{b, c::{d, e}}` -> a::b, a::c::d, a::c::e."""
    tree = re.sub(r"\s+", "", re.sub(r"\s+as\s+\w+", "", tree))
    depth = 0
    for k, ch in enumerate(tree):
        if ch == "{" and depth == 0:
            prefix, inner = tree[:k], tree[k + 1:tree.rindex("}")]
            parts, d, start = [], 0, 0
            for m, c in enumerate(inner):
                d += c == "{"
                d -= c == "}"
                if c == "," and d == 0:
                    parts.append(inner[start:m])
                    start = m + 1
            parts.append(inner[start:])
            return [p for part in parts if part for p in expand(prefix + part)]
        depth += ch == "{"
        depth -= ch == "}"
    return [tree]


def modules(src):
    """{module path (tuple of names): file} for the crate whose root directory is `src`."""
    mods = {}
    for root, _, files in os.walk(src):
        for f in files:
            if not f.endswith(".rs"):
                continue
            rel = os.path.relpath(os.path.join(root, f), src)[:-3].split(os.sep)
            if rel[-1] == "mod" or (len(rel) == 1 and rel[0] in ("lib", "main")):
                rel = rel[:-1]
            mods[tuple(rel)] = os.path.join(root, f)
    return mods


def resolve(module, path, mods):
    """The module of this crate that `path` (a list of names) names, or None (another crate)."""
    head, rest = path[0], path[1:]
    if head == "crate":
        base = ()
    elif head == "self":
        base = module
    elif head == "super":
        base = module[:-1]
        while rest and rest[0] == "super":
            base, rest = base[:-1], rest[1:]
    elif module + (head,) in mods:
        base, rest = module, path
    else:
        return None
    rest = [r for r in rest if r not in ("*", "self")]
    best = base
    for k in range(1, len(rest) + 1):
        cand = base + tuple(rest[:k])
        if cand in mods:
            best = cand
    return best if best in mods else None


def graph(src):
    """The graph with `super::`/`self::` inside inline `mod x { .. }` blocks resolved one level
    deeper (they are relative to the inline module, not the file)."""
    mods = modules(src)
    edges = {m: set() for m in mods}
    for m, file in mods.items():
        with open(file, encoding="utf-8") as fh:
            code = strip(fh.read())
        # The depth of inline modules at each offset of the code.
        opener = re.compile(r"\bmod\s+\w+\s*\{")
        inline_depth = [0] * (len(code) + 1)
        stack, depth, level, i = [], 0, 0, 0
        while i < len(code):
            mo = opener.match(code, i) if code[i] == "m" else None
            if mo:
                depth += 1
                stack.append(depth)
                level += 1
                for j in range(i, mo.end()):
                    inline_depth[j] = level
                i = mo.end()
                continue
            if code[i] == "{":
                depth += 1
            elif code[i] == "}":
                if stack and stack[-1] == depth:
                    stack.pop()
                    level -= 1
                depth -= 1
            inline_depth[i] = level
            i += 1
        found = []
        for mo in USE.finditer(code):
            for p in expand(mo.group(1)):
                found.append((mo.start(), p.split("::")))
        masked = USE.sub(lambda mo: " " * len(mo.group(0)), code)
        for mo in PATH.finditer(masked):
            head, tail = mo.group(1), mo.group(2)
            found.append((mo.start(), [head] + [t for t in re.sub(r"\s+", "", tail).split("::") if t]))
        for mo in CHILD.finditer(masked):
            if m + (mo.group(1),) in mods and not inline_depth[mo.start()]:
                found.append((mo.start(), [mo.group(1)]))
        for pos, p in found:
            inner = inline_depth[pos]
            here = m + ("<inline>",) * inner
            if inner and p[0] not in ("super", "self", "crate"):
                continue  # a bare path inside an inline module starts from that module
            if p[0] in ("super", "self") and inner:
                target = resolve(here, p, {**mods, here: None})
                if target is not None and len(target) > len(m) and target[: len(m)] == m and "<inline>" in target:
                    continue
            else:
                target = resolve(m, p, mods)
            if target is not None and target != m and "<inline>" not in target:
                edges[m].add(target)
    return mods, edges


def circles(edges):
    """Strongly connected components with more than one module (Tarjan), each as a cycle path."""
    index, low, on, stack, out, counter = {}, {}, set(), [], [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(edges[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(cycle_through(sorted(comp), edges))

    sys.setrecursionlimit(10000)
    for v in sorted(edges):
        if v not in index:
            visit(v)
    return out


def cycle_through(comp, edges):
    """One cycle inside a strongly connected component, from its first module (breadth-first)."""
    start, members = comp[0], set(comp)
    prev, queue = {start: None}, [start]
    while queue:
        v = queue.pop(0)
        for w in sorted(edges[v]):
            if w == start:
                path = [v]
                while prev[path[-1]] is not None:
                    path.append(prev[path[-1]])
                return list(reversed(path)) + [start]
            if w in members and w not in prev:
                prev[w] = v
                queue.append(w)
    return comp


def name(module):
    return "crate" if not module else "::".join(module)


def check(dirs):
    bad = 0
    for src in dirs:
        _, edges = graph(src)
        for cyc in circles(edges):
            bad += 1
            print(f"{src}: import circle: {' -> '.join(name(m) for m in cyc)}")
    return bad


def self_test():
    """A planted circle (a uses b, b uses a through super) must be found; the same crate without
    b's use must pass; `super::` in an inline test module must not count."""
    with tempfile.TemporaryDirectory() as d:
        os.makedirs(os.path.join(d, "b"))
        files = {
            "lib.rs": "pub mod a;\npub mod b;\n",
            "a.rs": "use crate::b::inner::Thing;\n#[cfg(test)]\nmod tests {\n    use super::*;\n}\n",
            "b/mod.rs": "pub mod inner;\n",
            "b/inner.rs": "pub struct Thing;\nfn f() { let _ = super::super::a::g(); } // crate::a\n",
        }
        for f, text in files.items():
            with open(os.path.join(d, f), "w") as fh:
                fh.write(text)
        _, edges = graph(d)
        found = circles(edges)
        assert found == [[("a",), ("b", "inner"), ("a",)]], found
        with open(os.path.join(d, "b/inner.rs"), "w") as fh:
            fh.write('pub struct Thing;\n/// crate::a::g()\nfn f() { let _ = "crate::a"; }\n')
        _, edges = graph(d)
        assert circles(edges) == [], circles(edges)
        with open(os.path.join(d, "b/inner.rs"), "w") as fh:
            fh.write("pub struct Thing;\nuse crate::{b, a as other};\n")
        _, edges = graph(d)
        assert circles(edges) == [[("a",), ("b", "inner"), ("a",)]], circles(edges)
    print("check-import-cycles self-test: a planted circle is found, comments and strings are not paths")


if __name__ == "__main__":
    args = sys.argv[1:]
    if args == ["--self-test"]:
        self_test()
        sys.exit(0)
    root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
    dirs = args or [os.path.join(root, c) for c in CRATES]
    n = check(dirs)
    if n:
        print(f"{n} import circle(s)")
        sys.exit(1)
    print(f"no import circle in {len(dirs)} crate(s)")
