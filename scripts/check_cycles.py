#!/usr/bin/env python3
"""No import cycle between the files of any crate (`.ci/run` and `make lint` run it).

Every `crate::a::b` path in a file of `crates/<crate>/src` (in `use` items or in code) is an edge from that
file's module to module `a` (or `a::b` when that is a file: `a/b.rs`); `super::x` in `a/b.rs` is an edge
to `a::x`. A module's `mod.rs`/`lib.rs` only declares and re-exports, so edges into a folder's `mod.rs` are
not followed through it. Prints each cycle (a strongly connected set of files) and exits 1 if any.
"""
import pathlib
import re
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
PATH = re.compile(r"\bcrate::((?:[a-z_][a-z0-9_]*::)*[a-z_][a-z0-9_]*|\{)")
USE_GROUP = re.compile(r"\buse\s+crate::\{([^;]*)\};", re.S)
SUPER = re.compile(r"\bsuper::([a-z_][a-z0-9_]*)")
COMMENT = re.compile(r"//[^\n]*")


def modules(src: pathlib.Path) -> dict:
    """Module path (tuple) -> file, for every .rs file under src (lib.rs and mod.rs are their folder)."""
    out = {}
    for f in src.rglob("*.rs"):
        parts = list(f.relative_to(src).with_suffix("").parts)
        if parts[-1] in ("lib", "mod", "main"):
            parts = parts[:-1]
        out[tuple(parts)] = f
    return out


def target(mods: dict, path: list) -> tuple:
    """The deepest file module that `path` (segments after `crate::`) names."""
    best = None
    for n in range(1, len(path) + 1):
        if tuple(path[:n]) in mods:
            best = tuple(path[:n])
    return best


def edges(mods: dict) -> dict:
    out = {m: set() for m in mods}
    for m, f in mods.items():
        text = COMMENT.sub("", f.read_text())
        paths = []
        for group in USE_GROUP.findall(text):
            for item in re.split(r",", group):
                item = item.strip()
                if item:
                    paths.append(re.split(r"::\{|\s", item)[0].split("::"))
        for p in PATH.findall(text):
            if p != "{":
                paths.append(p.split("::"))
        parent = list(m[:-1]) if f.name not in ("mod.rs", "lib.rs") else list(m)
        for s in SUPER.findall(text):
            paths.append(parent[:-1] + [s] if f.name in ("mod.rs",) else parent + [s])
        for p in paths:
            t = target(mods, p)
            if t is not None and t != m and mods[t].name not in ("mod.rs", "lib.rs"):
                out[m].add(t)
    return out


def cycles(graph: dict) -> list:
    """Strongly connected components of more than one node (Tarjan, iterative)."""
    index, low, on, stack, out, counter = {}, {}, set(), [], [], [0]
    for root in graph:
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = counter[0]
        counter[0] += 1
        stack.append(root)
        on.add(root)
        while work:
            v, it = work[-1]
            w = next(it, None)
            if w is None:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[v])
                if low[v] == index[v]:
                    comp = []
                    while True:
                        x = stack.pop()
                        on.discard(x)
                        comp.append(x)
                        if x == v:
                            break
                    if len(comp) > 1:
                        out.append(sorted(comp))
            elif w not in index:
                index[w] = low[w] = counter[0]
                counter[0] += 1
                stack.append(w)
                on.add(w)
                work.append((w, iter(sorted(graph[w]))))
            elif w in on:
                low[v] = min(low[v], index[w])
    return out


def main() -> int:
    found = 0
    for src in sorted(ROOT.glob("crates/*/src")):
        for comp in cycles(edges(modules(src))):
            found += 1
            names = " <-> ".join("::".join(c) or "lib" for c in comp)
            print(f"import cycle in {src.relative_to(ROOT)}: {names}")
    if found:
        print(f"{found} import cycle(s): move the shared item into a module both can use", file=sys.stderr)
        return 1
    print("no import cycle between the files of any crate")
    return 0


if __name__ == "__main__":
    sys.exit(main())
