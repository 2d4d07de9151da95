"""Which code computes a unit's numbers: exogen's version, the code of the modules the unit
executes, and the numerical libraries' versions.

Every unit key includes ``code_entry``, so that results computed by other code are never
reused. Its ``source`` is the sha256 of the modules a unit executes: the import closure
(every ``import`` of an exogen module, at module level or in a function, followed module
by module, with the packages that hold them) of the modules that compute its kind
(``evaluation.units``: ``CODE`` of the unit's class) and of its dataset's factory
(``dataset_modules``). Each module counts as its syntax tree without docstrings (comments
and line numbers are not in it): editing a docstring or a comment keeps every key, and so
does editing a module no unit imports (a figure, ``data.quality``, the command line);
editing code a unit imports gives it a new key, and a folder dataset's units hold the
preprocessing pipeline and the filter's defaults (``kalman_params``) while PeARL's, read
from published files, do not.

The closure does not enter the packages whose results a unit's description holds as values
(``NOT_FOLLOWED``, with why). ``change_reason`` says in a few words why a unit was
recomputed.
"""

from __future__ import annotations

import ast
import functools
import hashlib
import os
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from exogen.store import code_cache
from exogen.version import NUMBER_LIBRARIES, __version__, package_versions

#: the exogen package whose code runs (``code_identity`` reads any copy of it)
PACKAGE = Path(__file__).resolve().parents[1]
#: the packages an import closure does not enter, and why their code decides no number
NOT_FOLLOWED: dict[str, str] = {
    "exogen.config": "a config's values are in the description as resolved (CONFIG_IN_KEY)",
    "exogen.training": "a unit's training set is in its description (members, shots, adapt)",
    "exogen.store": "it names and keeps finished units; the key hashes the description",
    "exogen.datasets": "it picks the unit's dataset, whose own modules are added instead",
}


def _dump(node: Any) -> str:
    """A syntax tree as text, without the fields a tree leaves empty (so that a Python
    version that adds a field, e.g. 3.12's ``type_params``, describes it alike)."""
    if isinstance(node, ast.AST):
        fields = (
            f"{name}={_dump(value)}"
            for name, value in ast.iter_fields(node)
            if value is not None and value != []
        )
        return f"{type(node).__name__}({','.join(fields)})"
    if isinstance(node, list):
        return f"[{','.join(_dump(item) for item in node)}]"
    return repr(node)


class _WithoutDocstrings(ast.NodeTransformer):
    """Drops every statement that is a string alone (a docstring, or a string that only
    comments): it computes nothing."""

    def visit_Expr(self, node: ast.Expr) -> ast.Expr | None:
        if isinstance(node.value, ast.Constant) and isinstance(node.value.value, str):
            return None
        return node


def _absolute(module: str, is_package: bool, node: ast.ImportFrom) -> str:
    """The module an ``ImportFrom`` names, a relative one resolved from ``module``."""
    if not node.level:
        return node.module or ""
    parts = module.split(".")
    base = parts[: len(parts) - node.level + (1 if is_package else 0)]
    return ".".join([*base, node.module] if node.module else base)


def parse_module(module: str, is_package: bool, source: bytes) -> code_cache.Entry:
    """A module's code hash (its tree without docstrings) and the exogen modules its
    imports may name (each ``from M import N`` as ``M`` and ``M.N``: N may be a module)."""
    tree = ast.parse(source)
    named: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            named.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = _absolute(module, is_package, node)
            named.add(base)
            named.update(f"{base}.{alias.name}" for alias in node.names)
    code = _dump(_WithoutDocstrings().visit(tree))
    digest = hashlib.sha256(code.encode("utf-8")).hexdigest()
    return digest, frozenset(n for n in named if n.startswith("exogen."))


def module_files(package: Path) -> dict[str, str]:
    """Every module under ``package`` (a directory laid out like ``exogen``) by name, with
    its source file (a package's ``__init__.py``)."""
    files = {}
    for folder, subfolders, names in os.walk(package):
        subfolders[:] = [name for name in subfolders if name != "__pycache__"]
        parts = ["exogen", *os.path.relpath(folder, package).split(os.sep)]
        parts = [part for part in parts if part != "."]
        for name in names:
            if name.endswith(".py"):
                stem = name[: -len(".py")]
                files[".".join(parts if stem == "__init__" else [*parts, stem])] = os.path.join(
                    folder, name
                )
    return files


def _not_followed(module: str) -> bool:
    return any(module == p or module.startswith(f"{p}.") for p in NOT_FOLLOWED)


def closure(package: Path, roots: Iterable[str]) -> dict[str, str]:
    """Every module the ``roots`` execute, by name, with its code hash: the roots, what
    they import, what that imports, ..., and the packages that hold each one (the
    top-level ``exogen``, which only names what the layers define, aside). Each module is
    parsed once per content of its file (``exogen.store.code_cache``)."""
    files = module_files(package)
    cache_path = code_cache.code_cache_path()
    cached = code_cache.read_entries(cache_path)
    fresh: dict[str, code_cache.Entry] = {}
    found: dict[str, str] = {}
    to_read = list(roots)
    while to_read:
        module = to_read.pop()
        path = files.get(module)
        if module in found or path is None or _not_followed(module):
            continue
        with open(path, "rb") as handle:
            source = handle.read()
        key = code_cache.entry_key(module, source)
        entry = cached.get(key) or fresh.get(key)
        if entry is None:
            is_package = path.endswith("__init__.py")
            entry = fresh[key] = parse_module(module, is_package, source)
        found[module] = entry[0]
        parts = module.split(".")
        to_read += [".".join(parts[:end]) for end in range(2, len(parts))]
        to_read += sorted(entry[1])
    if fresh:
        code_cache.add_entries(cache_path, fresh)
    return found


def code_identity(package: Path, roots: Sequence[str]) -> str:
    """The sha256 over the names and code hashes of the ``closure`` of ``roots`` under
    ``package`` (a directory laid out like ``exogen``)."""
    digest = hashlib.sha256()
    for module, code in sorted(closure(package, roots).items()):
        digest.update(f"{module}\0{code}\0".encode())
    return digest.hexdigest()


def dataset_modules(name: str | None) -> tuple[str, ...]:
    """The modules that build and load the dataset ``name``: its factory's, for one
    defined in exogen; every built-in dataset's for one defined elsewhere (its own code
    is not exogen's to read, but it may call any of theirs); none without a dataset."""
    if name is None:
        return ()
    from exogen.datasets import BUILTIN as BUILTIN_DATASETS  # the datasets load pandas & co.
    from exogen.datasets import REGISTRY as DATASETS

    module = getattr(DATASETS.get(name), "__module__", None) or ""
    if module.startswith("exogen.") and not _not_followed(module):
        return (module,)
    return tuple(sorted({factory.__module__ for factory in BUILTIN_DATASETS.values()}))


@functools.cache
def installed_code_identity(roots: tuple[str, ...]) -> str:
    """``code_identity`` of the running ``exogen`` (computed once per process and roots)."""
    return code_identity(PACKAGE, roots)


@functools.cache
def library_versions() -> dict[str, str]:
    """The installed version of each of ``NUMBER_LIBRARIES``."""
    return package_versions(NUMBER_LIBRARIES)


def code_entry(modules: Sequence[str], dataset: str | None = None) -> dict[str, Any]:
    """The ``code`` entry of a unit computed by ``modules`` (its kind's ``CODE``) on the
    dataset named ``dataset``."""
    roots = tuple(sorted({*modules, *dataset_modules(dataset)}))
    return {
        "exogen": __version__,
        "source": installed_code_identity(roots),
        "libraries": dict(library_versions()),
    }


def change_reason(old: Mapping[str, Any], new: Mapping[str, Any]) -> str:
    """What differs between two code entries, e.g. ``"scikit-learn 1.9.0 -> 1.9.1"`` or
    ``"exogen code changed"`` (several changes joined by commas)."""
    changes = []
    if old.get("exogen") != new.get("exogen"):
        changes.append(f"exogen {old.get('exogen')} -> {new.get('exogen')}")
    if old.get("source") != new.get("source"):
        changes.append("exogen code changed")
    before, after = old.get("libraries", {}), new.get("libraries", {})
    for name in sorted(set(before) | set(after)):
        if before.get(name) != after.get(name):
            changes.append(f"{name} {before.get(name, 'absent')} -> {after.get(name, 'absent')}")
    return ", ".join(changes) or "unit key changed"
