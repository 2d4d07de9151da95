"""scikit-learn's private modules that exogen imports, and the upper bound they need.

A private module (``sklearn.utils._param_validation``) may change in any release without
a deprecation, so the requirement in pyproject.toml bounds scikit-learn above while one
is imported (issue 35). A new private import, or the bound dropped, fails here."""

from __future__ import annotations

import ast
import tomllib
from pathlib import Path

import sklearn
from packaging.requirements import Requirement
from packaging.version import Version

ROOT = Path(__file__).resolve().parents[2]
#: the private modules imported today, and why: parameter constraints as scikit-learn's
#: own estimators declare them (``_parameter_constraints``)
KNOWN = {"sklearn.utils._param_validation"}


def private_imports() -> dict[str, set[str]]:
    """Each private scikit-learn module imported under src/, and the files importing it."""
    found: dict[str, set[str]] = {}
    for path in (ROOT / "src").rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            names = [node.module or ""] if isinstance(node, ast.ImportFrom) else []
            if isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            for name in names:
                parts = name.split(".")
                if parts[0] == "sklearn" and any(p.startswith("_") for p in parts[1:]):
                    found.setdefault(name, set()).add(path.relative_to(ROOT).as_posix())
    return found


def sklearn_requirement() -> Requirement:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    found = [Requirement(r) for r in project["dependencies"] if r.startswith("scikit-learn")]
    assert len(found) == 1, found
    return found[0]


def test_the_private_modules_imported_are_the_known_ones():
    imported = private_imports()
    assert set(imported) == KNOWN, imported


def test_a_private_import_comes_with_an_upper_bound_the_installed_release_meets():
    requirement = sklearn_requirement()
    bounds = [spec for spec in requirement.specifier if spec.operator in ("<", "<=", "~=", "==")]
    assert bounds, f"{requirement}: a private import needs an upper bound"
    assert Version(sklearn.__version__) in requirement.specifier
