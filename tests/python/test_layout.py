"""The Python packages' layering, read from their source: the core package never imports
neckgym.training or the studies (the checkout's `studies/`, not installed), the training never
imports the studies (the wheel ships it without them), the packages' imports form no cycle (lazy imports inside functions count), and no Python file of the
repository edits sys.path."""

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
# the installed package, and the studies of the checkout (run from its root as `python -m studies.…`)
PACKAGES = (ROOT / "python" / "neckgym", ROOT / "studies")
HIGHER = ("neckgym.training", "studies")


def module_name(path: Path, package: Path) -> str:
    parts = path.relative_to(package.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


# the extension neckgym._core (its stub) imports nothing of the package
MODULES = {module_name(p, package): p for package in PACKAGES for p in sorted(package.rglob("*.py*"))
           if p.suffix in (".py", ".pyi")}


def imported(name: str, path: Path) -> set[str]:
    """The package's modules that module `name` imports, anywhere in its body (`from p import m`
    of a module m imports m; of a name defined in p's __init__, imports p)."""
    if path.suffix == ".pyi":
        return set()
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.rsplit(".", node.level - 1)[0]
                base = f"{anchor}.{base}" if base else anchor
            for alias in node.names:
                found.add(f"{base}.{alias.name}" if f"{base}.{alias.name}" in MODULES else base)
    return {m for m in found if m in MODULES and m != name}


GRAPH = {name: imported(name, path) for name, path in MODULES.items()}

# imports the parser must find, one of each form the package writes: were it to find none (or
# miss a form), the layering and cycle checks below would pass on an empty graph
KNOWN_EDGES = {
    ("neckgym", "neckgym.env"),  # from .env import NeckEnv, in a package's __init__
    ("neckgym", "neckgym.sb3"),  # lazy, inside __getattr__
    ("neckgym.env", "neckgym._core"),  # from . import _core (a module)
    ("neckgym.sb3", "neckgym.registration"),  # from .registration import resolve_kwargs
    ("neckgym.bench", "neckgym"),  # import neckgym, inside a function
    ("studies.nbdl_cases", "neckgym._core"),  # from neckgym import _core
    ("studies.nbdl_cases", "neckgym.formatting"),  # from neckgym.formatting import ...
    ("studies.derive_model", "studies"),  # from . import REPO (of the __init__)
    ("studies.validation_matrix", "studies.calibrate"),  # lazy, relative
    ("studies.knockout", "neckgym.training.baselines"),  # into the higher layer
}


def assert_known_edges() -> None:
    missing = sorted(e for e in KNOWN_EDGES if e[1] not in GRAPH.get(e[0], set()))
    assert not missing, f"the import parser missed {missing}"


def test_the_import_parser_finds_the_known_imports():
    assert_known_edges()
    # and the rest: 129 edges today
    assert sum(map(len, GRAPH.values())) > 100


def test_the_core_package_never_imports_training_or_the_studies():
    assert_known_edges()
    core = [m for m in GRAPH if not m.startswith(HIGHER)]
    assert "neckgym.env" in core and "neckgym.training.train" in GRAPH
    upward = {m: sorted(i for i in GRAPH[m] if i.startswith(HIGHER)) for m in core}
    assert not {m: i for m, i in upward.items() if i}


def test_the_training_never_imports_the_studies():
    assert_known_edges()
    training = [m for m in GRAPH if m.startswith("neckgym.training")]
    assert "neckgym.training.folds" in training
    upward = {m: sorted(i for i in GRAPH[m] if i.startswith("studies")) for m in training}
    assert not {m: i for m, i in upward.items() if i}


def test_the_package_imports_form_no_cycle():
    assert_known_edges()
    # a package's __init__ is imported with each of its modules: its own imports are edges too
    state: dict[str, str] = {}

    def visit(m: str, trail: list[str]) -> None:
        state[m] = "open"
        for n in sorted(GRAPH[m]):
            assert state.get(n) != "open", "import cycle: " + " -> ".join(trail[trail.index(n):] + [n])
            if n not in state:
                visit(n, trail + [n])
        state[m] = "done"

    for m in sorted(GRAPH):
        if m not in state:
            visit(m, [m])


def test_no_python_file_edits_sys_path():
    sources = [p for d in ("python", "studies", "scripts", "tests", "examples") for p in (ROOT / d).rglob("*.py")]
    assert len(sources) > 40
    editing = []
    for path in sources:
        for node in ast.walk(ast.parse(path.read_text())):
            if (isinstance(node, ast.Attribute) and node.attr == "path" and isinstance(node.value, ast.Name)
                    and node.value.id == "sys"):
                editing.append(str(path.relative_to(ROOT)))
    assert not editing
