"""The report package's imports, read from its source: it depends only on the layers
below it (never on the runner or the experiments), and its modules import each other
without a cycle."""

from __future__ import annotations

import ast
from pathlib import Path

import networkx as nx

import exogen.report

PACKAGE = Path(exogen.report.__file__).parent
SOURCE = PACKAGE.parent.parent
#: the exogen modules report may import: the layers below it and the package root
ALLOWED = ("exogen.report", "exogen.analysis", "exogen.results", "exogen.layout")
ALLOWED_MODULES = ("exogen", "exogen.errors", "exogen.atomic")


def is_module(name: str) -> bool:
    base = SOURCE.joinpath(*name.split("."))
    return base.with_suffix(".py").is_file() or (base / "__init__.py").is_file()


def module_name(path: Path) -> str:
    parts = path.relative_to(SOURCE).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def exogen_imports(path: Path) -> set[str]:
    """The exogen modules a file imports (``from a import b``: ``a``, and ``a.b`` when
    that is a module)."""
    names = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            names |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module)
            names |= {f"{node.module}.{alias.name}" for alias in node.names}
    return {n for n in names if n.split(".")[0] == "exogen" and is_module(n)}


def report_modules() -> dict[str, set[str]]:
    return {module_name(p): exogen_imports(p) for p in sorted(PACKAGE.rglob("*.py"))}


def test_report_imports_only_the_layers_below_it() -> None:
    found = report_modules()
    assert "exogen.report.sections.sensitivity" in found  # the walk sees the subpackages
    assert "exogen.analysis.scores" in found["exogen.report.context"]
    for module, imports in found.items():
        outside = [n for n in imports if not n.startswith(ALLOWED) and n not in ALLOWED_MODULES]
        assert outside == [], module


def test_report_modules_import_each_other_without_a_cycle() -> None:
    found = report_modules()
    graph = nx.DiGraph()
    for module, imports in found.items():
        graph.add_node(module)
        graph.add_edges_from((module, name) for name in imports if name in found)
    assert graph.number_of_edges() > len(found)  # the sections import the shared modules
    assert nx.is_directed_acyclic_graph(graph), list(nx.simple_cycles(graph))
