"""The house's structure: the modules of `src/` import each other without a cycle, so that
each layer imports only those below it, and no source file, Rust or Python, is over 700 lines.
(The Python packages' layering: test_layout.py.)

The Rust graph is read from the `crate::`, `super::` and child-module paths of every file
(`use` lines and paths in code alike; comments and `#[cfg(test)]` modules left out: a unit
test may drive its module with the layers above it).
"""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
SRC = REPO / "src"
MAX_LINES = 700


def python_root() -> Path:
    """The Python source root maturin packages (`tool.maturin.python-source`)."""
    config = tomllib.loads((REPO / "pyproject.toml").read_text())
    return REPO / config["tool"]["maturin"]["python-source"]


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One cycle of `graph` as a path that starts and ends at the same node, or None."""
    state: dict[str, int] = {}  # 1: on the current path, 2: done
    path: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        path.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return path[path.index(nxt):] + [nxt]
            if nxt not in state:
                found = visit(nxt)
                if found:
                    return found
        path.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state:
            found = visit(node)
            if found:
                return found
    return None


# --- Rust ---------------------------------------------------------------------------------

def rust_module(path: Path) -> str:
    """`src/a/b.rs` and `src/a/b/mod.rs` are `a::b`; `src/lib.rs` is the crate root ``."""
    parts = list(path.relative_to(SRC).with_suffix("").parts)
    if parts[-1] in ("mod", "lib"):
        parts.pop()
    return "::".join(parts)


def strip_rust(text: str) -> str:
    """The code of a Rust file without comments, string literals and `#[cfg(test)]` modules."""
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    text = re.sub(r'r#*"(?:.|\n)*?"#*', '""', text)
    # re.S: an escape may be a line continuation (`\` then a newline)
    text = re.sub(r'"(?:\\.|[^"\\])*"', '""', text, flags=re.S)
    text = re.sub(r"'(?:\\.|[^'\\])'", "''", text)
    text = "\n".join(line.split("//")[0] for line in text.splitlines())
    # drop #[cfg(test)] mod NAME { ... } by brace matching
    out, i = [], 0
    for m in re.finditer(r"#\[cfg\(test\)\]\s*mod\s+\w+\s*\{", text):
        if m.start() < i:
            continue
        out.append(text[i:m.start()])
        depth, j = 1, m.end()
        while depth and j < len(text):
            depth += {"{": 1, "}": -1}.get(text[j], 0)
            j += 1
        i = j
    out.append(text[i:])
    return "".join(out)


def expand_use_groups(code: str) -> list[str]:
    """Every path a `use` names, groups expanded: `use a::{b, c::d}` gives a::b and a::c::d."""
    paths = []
    for m in re.finditer(r"\buse\s+([^;]+);", code):
        stack = [("", m.group(1).replace(" ", "").replace("\n", ""))]
        while stack:
            prefix, tree = stack.pop()
            brace = tree.find("{")
            if brace < 0:
                for leaf in tree.split(","):
                    if leaf:
                        paths.append(prefix + leaf)
                continue
            head, body = tree[:brace], tree[brace + 1:tree.rfind("}")]
            depth, start = 0, 0
            for k, ch in enumerate(body + ","):
                if ch in "{":
                    depth += 1
                elif ch == "}":
                    depth -= 1
                elif ch == "," and depth == 0:
                    if body[start:k]:
                        stack.append((prefix + head, body[start:k]))
                    start = k + 1
    return paths


def rust_graph() -> tuple[dict[str, set[str]], set[str]]:
    files = {rust_module(p): p for p in SRC.rglob("*.rs") if p.name != "main.rs"}
    modules = set(files)
    graph: dict[str, set[str]] = {m: set() for m in modules}

    def resolve(owner: str, path: str) -> str | None:
        parts = [p for p in path.split("::") if p]
        if not parts:
            return None
        base = owner.split("::") if owner else []
        if parts[0] == "crate":
            base, parts = [], parts[1:]
        elif parts[0] in ("super", "self"):
            while parts and parts[0] in ("super", "self"):
                if parts[0] == "super":
                    base = base[:-1]
                parts = parts[1:]
        elif "::".join(base + parts[:1]) in modules:  # a child module named directly
            pass
        else:
            return None  # an external crate or std
        best = None
        for k in range(len(parts) + 1):
            candidate = "::".join(base + parts[:k])
            if candidate in modules:
                best = candidate
        return best

    for owner, path in files.items():
        code = strip_rust(path.read_text())
        # a child module named without `crate::` or `super::` (`pmhs::case`) is an import too
        roots = ["crate", "super"] + [m.rpartition("::")[2] for m in modules
                                      if m and m.rpartition("::")[0] == owner]
        named = expand_use_groups(code) + re.findall(rf"\b(?:{'|'.join(roots)})(?:::\w+)+", code)
        for p in named:
            target = resolve(owner, p)
            if target is not None and target != owner:
                graph[owner].add(target)
    return graph, modules


def test_rust_modules_import_each_other_without_a_cycle():
    graph, modules = rust_graph()
    assert {"step", "elements", "model", "data", "chain_system", "env"} <= modules
    # the parser sees the edges it must: the step imports the elements, the elements the model
    assert "model" in graph["elements::ligament"] and "elements::bushing" in graph["step::stages"]
    cycle = find_cycle(graph)
    assert cycle is None, "import cycle among the modules of src/: " + " -> ".join(cycle)


def test_the_chain_system_imports_only_nalgebra():
    code = strip_rust((SRC / "chain_system" / "mod.rs").read_text())
    used = {p.split("::")[0] for p in expand_use_groups(code)}
    assert used <= {"nalgebra"}, used
    assert "crate::" not in code


def test_the_cycle_finder_finds_a_cycle_and_passes_a_tree():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b", "c"}, "b": {"c"}, "c": set()}) is None


# --- size ---------------------------------------------------------------------------------

def source_files():
    for base, pattern in ((SRC, "*.rs"), (REPO / "tests", "*.rs"), (REPO / "benches", "*.rs"),
                          (REPO / "examples", "*.rs"), (python_root(), "*.py"),
                          (REPO / "tests" / "python", "*.py"), (REPO / "scripts", "*.py"),
                          (REPO / "studies", "*.py"), (REPO / "examples", "*.py")):
        yield from base.rglob(pattern)


@pytest.mark.parametrize("limit", [MAX_LINES])
def test_no_source_file_is_over_700_lines(limit):
    long = {str(p.relative_to(REPO)): n for p in source_files()
            if (n := len(p.read_text().splitlines())) > limit}
    assert not long, f"source files over {limit} lines: {long}"
