"""The layers below ``exogen.samples``: data imports only errors, atomic, results, layout,
kalman and itself; the Kalman filter is a leaf; preprocess sits on data. Read from the
source with ``ast``, so a lazy import inside a function counts too."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import exogen

PACKAGE = Path(exogen.__file__).parent
BOTTOM = ("exogen.errors", "exogen.atomic", "exogen.results", "exogen.layout", "exogen.kalman")


def imports(path: Path) -> set[str]:
    """Every module a file imports, wherever in the file the import stands."""
    names: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module)
    return names


def exogen_imports(folder: str) -> dict[str, set[str]]:
    return {
        str(path.relative_to(PACKAGE)): {n for n in imports(path) if n.split(".")[0] == "exogen"}
        for path in sorted((PACKAGE / folder).rglob("*.py"))
    }


def within(name: str, allowed: tuple[str, ...]) -> bool:
    return name == "exogen" or any(name == a or name.startswith(a + ".") for a in allowed)


@pytest.mark.parametrize(
    ("folder", "allowed"),
    [
        ("data", (*BOTTOM, "exogen.data")),
        ("preprocess", (*BOTTOM, "exogen.data", "exogen.preprocess")),
    ],
)
def test_a_layer_imports_only_the_layers_below_it(folder, allowed):
    found = exogen_imports(folder)
    assert len(found) > 3  # the folder was read
    upward = {
        file: sorted(n for n in names if not within(n, allowed)) for file, names in found.items()
    }
    assert {file: names for file, names in upward.items() if names} == {}


def test_the_kalman_filter_is_a_leaf():
    names = imports(PACKAGE / "kalman.py")
    assert {n for n in names if n.startswith("exogen")} == {"exogen.errors"}
    third_party = {n.split(".")[0] for n in names} - {"__future__", "dataclasses", "exogen"}
    assert third_party <= {"numpy", "numba", "scipy", "filterpy"}
