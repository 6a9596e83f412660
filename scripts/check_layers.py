#!/usr/bin/env python3
"""The layer rule and no import cycle, for every crate of the workspace (`.ci/run` and `make lint` run it).

1. **Crates.** Each crate may depend only on the workspace crates `CRATES` lists for it (its Cargo.toml's
   `[dependencies]`).
2. **Layers.** Within a crate, each top-level module (a folder of `src/`, or a file directly in it) belongs
   to one layer of `LAYERS`, and a layer's files may import only from its own layer and from the layers it
   lists. Test modules (`#[cfg(test)] mod tests { .. }`) are left out: a test may drive anything.
3. **No cycle.** No import cycle between the files of any crate (test modules included).
4. **Shape.** No source file over `MAX_FILE_LINES` lines and no function over `MAX_FN_LINES` (its signature to
   its closing brace; test modules left out): a longer one usually holds more than one job.

Every `crate::a::b` path in a file of `crates/<crate>/src` (in `use` items or in code) is an edge from that
file's module to module `a` (or `a::b` when that is a file: `a/b.rs`); `super::x` in `a/b.rs` is an edge
to `a::x`. A module's `mod.rs`/`lib.rs` only declares and re-exports, so for the cycle check edges into a
folder's `mod.rs` are not followed through it; for the layer rule an edge into a folder counts as one into its
layer. The crate root's and a layer folder's own `mod.rs` are not checked. Prints each violation and exits 1 if any.
`--self-test` first plants a back-import (the method importing its analysis) and an over-long function in a
copy of the tree and fails unless both are refused. docs/architecture.md shows the same tables (checked to be these; written by
`--write-docs`) and the picture.
"""
import pathlib
import re
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent

# Which workspace crates each crate may depend on.
CRATES = {
    "ilnn-core": [],
    "ilnn-baselines": ["ilnn-core"],
    "ilnn-mujoco": ["ilnn-core"],
    "ilnn-experiment": ["ilnn-core", "ilnn-baselines", "ilnn-mujoco"],
    "ilnn-cli": ["ilnn-core", "ilnn-mujoco", "ilnn-experiment"],
    "ilnn-python": ["ilnn-core", "ilnn-baselines", "ilnn-mujoco", "ilnn-experiment", "ilnn-cli"],
}

# Per crate: layer -> (its top-level modules, the layers it may import besides its own). Bottom first.
LAYERS = {
    "ilnn-core": {
        "base": (["error", "coordinates", "bounded"], []),
        "problem": (["problem"], ["base"]),
        "plants": (["plants"], ["base", "problem"]),
        "trial": (["trial"], ["base", "problem"]),
        "method": (["ilnn"], ["base", "problem", "trial"]),
        "analysis": (["analysis"], ["base", "problem", "trial", "method"]),
    },
    "ilnn-baselines": {
        "common": (["common"], []),
        "joint": (["joint"], ["common"]),
        "task": (["task"], ["common"]),
        "lifted": (["lifted"], ["common"]),
    },
    "ilnn-experiment": {
        "base": (["error", "kind", "paths"], []),
        "plant": (["plant"], ["base"]),
        "config": (["config"], ["base", "plant"]),
        "setup": (["setup"], ["base", "plant", "config"]),
        "controllers": (["controllers"], ["base", "plant", "config", "setup"]),
        "record": (["record"], ["base", "plant", "config", "setup"]),
        "run": (["run"], ["base", "plant", "config", "setup", "controllers", "record"]),
        "api": (["api"], ["base", "plant", "config", "setup", "controllers", "record", "run"]),
        "batch": (["batch"], ["base", "plant", "config", "setup", "controllers", "record", "run", "api"]),
    },
    # One layer: flat crates, held by the cycle check alone.
    "ilnn-mujoco": {"all": (["*"], [])},
    "ilnn-cli": {"all": (["*"], [])},
    "ilnn-python": {"all": (["*"], [])},
}
PATH = re.compile(r"\bcrate::((?:[a-z_][a-z0-9_]*::)*[a-z_][a-z0-9_]*|\{)")
USE_GROUP = re.compile(r"\buse\s+crate::\{([^;]*)\};", re.S)
SUPER = re.compile(r"\bsuper::([a-z_][a-z0-9_]*)")
COMMENT = re.compile(r"//[^\n]*")
TEST_MOD = re.compile(r"#\[cfg\(test\)\]\s*(pub(\(crate\))?\s+)?mod\s+\w+\s*\{")


def strip_tests(text: str) -> str:
    """`text` without its `#[cfg(test)] mod x { .. }` blocks (braces matched; comments already removed)."""
    out, pos = [], 0
    for m in TEST_MOD.finditer(text):
        if m.start() < pos:
            continue
        depth, i = 1, m.end()
        while i < len(text) and depth:
            depth += {"{": 1, "}": -1}.get(text[i], 0)
            i += 1
        out.append(text[pos : m.start()])
        pos = i
    out.append(text[pos:])
    return "".join(out)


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


def edges(mods: dict, tests: bool = True, through_mod: bool = False) -> dict:
    out = {m: set() for m in mods}
    for m, f in mods.items():
        text = COMMENT.sub("", f.read_text())
        if not tests:
            text = strip_tests(text)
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
            if t is not None and t != m and (through_mod or mods[t].name not in ("mod.rs", "lib.rs")):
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


def layer_of(table: dict, module: tuple) -> str:
    """The layer of a module (its top-level name), or None where the crate's table does not list it."""
    top = module[0] if module else ""
    for layer, (members, _) in table.items():
        if top in members or "*" in members:
            return layer
    return None


def layer_violations(crate: str, src: pathlib.Path) -> list:
    table = LAYERS.get(crate)
    if table is None:
        return [f"{crate}: no layer table in scripts/check_layers.py; add one"]
    mods = modules(src)
    out = []
    for m in sorted(mods):
        if not m or mods[m].name in ("mod.rs", "lib.rs", "main.rs") and len(m) <= 1:
            continue
        if layer_of(table, m) is None:
            out.append(f"{mods[m].relative_to(ROOT)}: module `{m[0]}` is in no layer of {crate}'s table")
    for m, targets in edges(mods, tests=False, through_mod=True).items():
        if not m or mods[m].name in ("lib.rs", "main.rs") or (mods[m].name == "mod.rs" and len(m) == 1):
            continue
        own = layer_of(table, m)
        if own is None:
            continue
        allowed = set(table[own][1]) | {own}
        for t in sorted(targets):
            other = layer_of(table, t)
            if other is not None and other not in allowed:
                out.append(
                    f"{mods[m].relative_to(ROOT)}: layer `{own}` imports `{'::'.join(t)}` of layer `{other}`, "
                    f"which it may not (it may import: {', '.join(sorted(allowed))})"
                )
    return out


def crate_violations(crate: str, manifest: pathlib.Path) -> list:
    allowed = CRATES.get(crate)
    if allowed is None:
        return [f"{crate}: not in the crate table of scripts/check_layers.py; add it"]
    deps, section = [], None
    for line in manifest.read_text().splitlines():
        s = line.strip()
        if s.startswith("["):
            section = s
            continue
        if section == "[dependencies]":
            name = re.match(r"([A-Za-z0-9_-]+)", s)
            if name and name.group(1).startswith("ilnn-"):
                deps.append(name.group(1))
    return [f"{manifest.relative_to(ROOT)}: {crate} depends on {d}, which it may not" for d in deps if d not in allowed]


MAX_FILE_LINES = 600
MAX_FN_LINES = 80
FN = re.compile(r"^[ \t]*(?:pub(?:\([^)]*\))?\s+)?(?:const\s+)?(?:async\s+)?(?:unsafe\s+)?fn\s+(\w+)", re.M)


def code_only(text: str) -> str:
    """`text` with its comments and the contents of its string and char literals blanked (newlines kept, so
    line numbers stay): a `'{'` or a `"}"` then no longer counts as a brace. Lifetimes (`'a`) stay."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append("".join(ch if ch == "\n" else " " for ch in text[i:j]))
            i = j
        elif c == "r" and re.match(r'r#*"', text[i:]) and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")):
            hashes = re.match(r'r(#*)"', text[i:]).group(1)
            end = text.find('"' + hashes, i + 2 + len(hashes))
            j = n if end < 0 else end + 1 + len(hashes)
            out.append('""' + "".join("\n" for ch in text[i:j] if ch == "\n"))
            i = j
        elif c == '"':
            j = i + 1
            while j < n and text[j] != '"':
                j += 2 if text[j] == "\\" else 1
            j = min(j + 1, n)
            out.append('""' + "".join("\n" for ch in text[i:j] if ch == "\n"))
            i = j
        elif c == "'" and (m := re.match(r"'(?:\\.[^']*|[^'\\\n])'", text[i:])):
            out.append("' '")
            i += m.end()
        else:
            out.append(c)
            i += 1
    return "".join(out)


def shape_problems(root: pathlib.Path) -> list:
    """Files over MAX_FILE_LINES lines and functions over MAX_FN_LINES, in every crate's `src`."""
    out = []
    for f in sorted(root.glob("crates/*/src/**/*.rs")):
        text = f.read_text()
        rel = f.relative_to(root)
        if text.count("\n") > MAX_FILE_LINES:
            out.append(f"{rel}: {text.count(chr(10))} lines, over {MAX_FILE_LINES}; split it by job")
        code = strip_tests(code_only(text))
        for m in FN.finditer(code):
            open_at, semi = code.find("{", m.end()), code.find(";", m.end())
            if open_at < 0 or (0 <= semi < open_at):
                continue  # a declaration without a body
            depth, i = 0, open_at
            while i < len(code):
                depth += {"{": 1, "}": -1}.get(code[i], 0)
                if depth == 0:
                    break
                i += 1
            lines = code.count("\n", m.start(), i) + 1
            if lines > MAX_FN_LINES:
                line = code.count("\n", 0, m.start()) + 1
                out.append(f"{rel}:{line}: fn {m.group(1)} has {lines} lines, over {MAX_FN_LINES}; split it by job")
    return out


DOC = "docs/architecture.md"
BEGIN, END = "<!-- layers: begin (scripts/check_layers.py --write-docs) -->", "<!-- layers: end -->"


def layer_table() -> str:
    """The tables above as Markdown: one row per crate, then one per layer of each layered crate."""
    rows = ["| crate | may depend on |", "|---|---|"]
    rows += [f"| `{c}` | {', '.join(f'`{d}`' for d in deps) or 'no crate of the workspace'} |" for c, deps in CRATES.items()]
    for crate, table in LAYERS.items():
        if list(table) == ["all"]:
            continue
        rows += ["", f"`{crate}`, bottom first:", "", "| layer | modules | may import |", "|---|---|---|"]
        for layer, (members, allowed) in table.items():
            mods = ", ".join(f"`{m}/`" if (ROOT / "crates" / crate / "src" / m).is_dir() else f"`{m}.rs`" for m in members)
            rows.append(f"| {layer} | {mods} | {', '.join(allowed) or 'nothing else'} |")
    return "\n".join(rows)


def doc_problems(root: pathlib.Path) -> list:
    doc = root / DOC
    if not doc.is_file():
        return []
    text = doc.read_text()
    if BEGIN not in text or END not in text:
        return [f"{DOC}: the layer table's markers are missing"]
    shown = text.split(BEGIN, 1)[1].split(END, 1)[0].strip()
    if shown != layer_table().strip():
        return [f"{DOC}: the layer table differs from scripts/check_layers.py's; run `python3 scripts/check_layers.py --write-docs`"]
    return []


def write_docs() -> None:
    doc = ROOT / DOC
    text = doc.read_text()
    head, rest = text.split(BEGIN, 1)
    tail = rest.split(END, 1)[1]
    doc.write_text(head + BEGIN + "\n" + layer_table() + "\n" + END + tail)


def check(root: pathlib.Path) -> list:
    problems = doc_problems(root) + shape_problems(root)
    for src in sorted(root.glob("crates/*/src")):
        crate = src.parent.name
        problems += crate_violations(crate, src.parent / "Cargo.toml")
        problems += layer_violations(crate, src)
        for comp in cycles(edges(modules(src))):
            names = " <-> ".join("::".join(c) or "lib" for c in comp)
            problems.append(f"import cycle in {src.relative_to(root)}: {names}")
    return problems


def self_test() -> int:
    """Plant a back-import (the method importing its analysis) in a copy of the tree: it must be refused."""
    import shutil
    import tempfile

    global ROOT
    real = ROOT
    with tempfile.TemporaryDirectory() as tmp:
        copy = pathlib.Path(tmp)
        for src in real.glob("crates/*/src"):
            shutil.copytree(src, copy / src.relative_to(real))
            shutil.copy(src.parent / "Cargo.toml", copy / src.parent.relative_to(real) / "Cargo.toml")
        kernel = copy / "crates/ilnn-core/src/ilnn/kernel.rs"
        kernel.write_text(kernel.read_text() + "\nuse crate::analysis::margin::GRID;\n")
        long_fn = "\npub fn planted_long() {\n" + "    let _ = 1;\n" * MAX_FN_LINES + "}\n"
        deadzone = copy / "crates/ilnn-core/src/ilnn/deadzone.rs"
        deadzone.write_text(long_fn + deadzone.read_text())
        ROOT = copy
        try:
            found = check(copy)
        finally:
            ROOT = real
    planted = [p for p in found if "ilnn/kernel.rs" in p and "analysis::margin" in p]
    long = [p for p in found if "ilnn/deadzone.rs" in p and "planted_long" in p]
    if not planted or not long:
        print("self-test failed: a planted back-import (ilnn/kernel.rs -> analysis::margin) or a planted long function was not refused")
        return 1
    print(f"self-test: the planted back-import and long function are refused ({planted[0]}; {long[0]})")
    return 0


def main() -> int:
    if "--write-docs" in sys.argv[1:]:
        write_docs()
    if "--self-test" in sys.argv[1:] and self_test():
        return 1
    problems = check(ROOT)
    for p in problems:
        print(p)
    if problems:
        print(f"{len(problems)} layer or cycle problem(s): see the tables at the top of scripts/check_layers.py", file=sys.stderr)
        return 1
    print(
        f"every crate keeps its layers, no import cycle between its files, no file over {MAX_FILE_LINES} lines and no "
        f"function over {MAX_FN_LINES}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
