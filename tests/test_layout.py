"""The layout holds: dependencies point inward, the simulated world stays out of the parts,
and no two modules import each other (directly or round a longer circle).

Imports are read from the source (every ``import`` statement, those inside functions and
under ``TYPE_CHECKING`` included), so a circle hidden behind a late import fails here too.
"""

from __future__ import annotations

import ast
from pathlib import Path

import networkx as nx
import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("kb", "grammars", "ontology", "perception", "mapping", "sim", "semmap")
#: the parts: they run on a real robot's data and know nothing of the application or the simulation
PARTS = ("kb", "grammars", "ontology", "perception", "mapping")
#: what each package may import of the others' (kb.terms, kb.errors and kb.files, pure Python, are every part's)
ALLOWED = {
    "kb": {"kb", "grammars", "ontology"},  # kb/grounding.py knows the frames and the taxonomy
    "grammars": {"grammars", "kb.errors", "kb.terms", "kb.files"},
    "ontology": {"ontology", "kb"},
    "perception": {"perception", "kb.errors", "kb.terms", "kb.files"},
    "mapping": {"mapping", "perception", "kb.errors", "kb.terms", "kb.files"},
    "sim": {"sim", "kb", "perception", "mapping"},
}


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _modules() -> dict[str, Path]:
    found = {}
    for pkg in PACKAGES:
        for path in sorted((ROOT / pkg).rglob("*.py")):
            found[_module_name(path)] = path
    return found


def _imports(name: str, path: Path, known: set[str]) -> set[str]:
    """The project modules ``name`` imports (each import resolved to the longest known module)."""
    tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    targets: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            targets.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = package.split(".")
                up = up[: len(up) - (node.level - 1)]
                base = ".".join(up + ([base] if base else []))
            targets.add(base)
            targets.update(f"{base}.{alias.name}" for alias in node.names)
    out = set()
    for t in targets:
        while t and t not in known:
            t = t.rpartition(".")[0]
        if t and t != name:
            out.add(t)
    return out


@pytest.fixture(scope="module")
def graph() -> nx.DiGraph:
    modules = _modules()
    g = nx.DiGraph()
    g.add_nodes_from(modules)
    for name, path in modules.items():
        for target in _imports(name, path, set(modules)):
            if target != name.rpartition(".")[0] or not (ROOT / target.replace(".", "/") / "__init__.py").exists():
                g.add_edge(name, target)
    # a package's __init__ is imported with each of its modules: an edge into it is no circle
    g.remove_edges_from([(a, b) for a, b in list(g.edges) if a.startswith(b + ".")])
    return g


def test_the_parts_never_import_the_application_or_the_simulation(graph):
    wrong = [(a, b) for a, b in graph.edges
             if a.split(".")[0] in PARTS and b.split(".")[0] in ("sim", "semmap")]
    assert wrong == [], f"a part imports the application or the simulated world: {wrong}"


def test_each_package_imports_only_what_lies_below_it(graph):
    wrong = []
    for a, b in graph.edges:
        pkg = a.split(".")[0]
        allowed = ALLOWED.get(pkg)
        if allowed is not None and not any(b == x or b.startswith(x + ".") for x in allowed):
            wrong.append((a, b))
    assert wrong == [], f"imports against the layout of DESIGN.md: {wrong}"


def test_no_import_circles(graph):
    circles = [sorted(c) for c in nx.strongly_connected_components(graph) if len(c) > 1]
    assert circles == [], f"modules that import each other (break the circle by moving the shared piece down): {circles}"


def test_the_reader_catches_a_circle(tmp_path):
    """The check itself: two modules importing each other, one of them inside a function."""
    (tmp_path / "a.py").write_text("import b\n")
    (tmp_path / "b.py").write_text("def f():\n    from a import x\n")
    known = {"a", "b"}
    g = nx.DiGraph([("a", t) for t in _imports("a", tmp_path / "a.py", known)]
                   + [("b", t) for t in _imports("b", tmp_path / "b.py", known)])
    assert [sorted(c) for c in nx.strongly_connected_components(g) if len(c) > 1] == [["a", "b"]]
