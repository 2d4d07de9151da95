"""The architecture's rules, checked on the source so that a change that breaks one fails.

- Layers only point down: a module imports only from its own layer or the layers below
  (``LAYERS``, lowest first); the data flow of docs/architecture.md.
- Functions fit on a screen: none over ``MAX_FUNCTION_LINES`` lines, except the numba
  kernels, whose loops are kept whole for speed.
- Modules have one job: none over ``MAX_MODULE_LINES`` lines, except ``LONG_MODULES``.
- The project carries its own protocol: no reference to the external spec in ``src/``.
- Test files import no test file: what two share lives in a helper module or a conftest.py.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import networkx as nx
import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "exogen"
TESTS = Path(__file__).resolve().parent
#: lowest first; modules of one entry may import each other
LAYERS: tuple[tuple[str, ...], ...] = (
    (
        *("errors", "atomic", "parquet", "results", "layout"),
        *("kalman", "kalman_params", "registry", "strict", "version", "references"),
    ),
    ("data",),
    ("preprocess",),
    ("datasets",),
    ("samples",),
    ("training",),
    ("config",),
    ("models",),
    ("store",),
    ("evaluation",),
    ("execution",),
    ("analysis",),
    ("report",),
    ("experiments",),
    ("cli", "__main__"),
)
MAX_FUNCTION_LINES = 60
#: numba kernels: long loops kept whole so that the compiler sees them at once
KERNEL_FILES = ("models/lwpr_kernels.py",)
MAX_MODULE_LINES = 600
#: the modules allowed beyond ``MAX_MODULE_LINES``: the numba kernels, as one module so
#: that its compiled functions call one another without crossing a module (and its long
#: loops stay whole, as above)
LONG_MODULES = KERNEL_FILES


def layer_of(module: str) -> int | None:
    """The layer index of ``exogen.<part>...``; None for the package itself."""
    parts = module.split(".")
    if parts[0] != "exogen" or len(parts) < 2:
        return None
    for index, names in enumerate(LAYERS):
        if parts[1] in names:
            return index
    raise AssertionError(f"module {module} is in no layer; add it to LAYERS")


def source_files() -> list[Path]:
    return sorted(p for p in SRC.rglob("*.py") if p.name != "__init__.py" or p.parent != SRC)


def module_name(path: Path) -> str:
    parts = path.relative_to(SRC.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imported_modules(tree: ast.AST) -> list[tuple[int, str]]:
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            found.append((node.lineno, node.module))
        elif isinstance(node, ast.Import):
            found += [(node.lineno, alias.name) for alias in node.names]
    return found


def test_every_layer_imports_only_from_itself_or_below():
    upward = []
    for path in source_files():
        own = layer_of(module_name(path))
        if own is None:
            continue
        for line, module in imported_modules(ast.parse(path.read_text(encoding="utf-8"))):
            target = layer_of(module) if module.startswith("exogen.") else None
            if target is not None and target > own:
                upward.append(f"{path.relative_to(SRC)}:{line} imports {module}")
    assert upward == []


def test_the_checker_sees_an_upward_import():
    tree = ast.parse("from exogen.report import build_report\n")
    assert layer_of(imported_modules(tree)[0][1]) > layer_of("exogen.data.schema")


def code_lines(node: ast.FunctionDef | ast.AsyncFunctionDef) -> int:
    """A function's lines without its docstring (an Examples section is documentation,
    not code to read on one screen)."""
    lines = node.end_lineno - node.lineno + 1
    first = node.body[0]
    docstring = isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant)
    if docstring and isinstance(first.value.value, str):
        lines -= first.end_lineno - first.lineno + 1
    return lines


def long_functions(path: Path) -> list[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    return [
        f"{path.relative_to(SRC)}:{node.lineno} {node.name} ({code_lines(node)})"
        for node in ast.walk(tree)
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef)
        and code_lines(node) > MAX_FUNCTION_LINES
    ]


def test_no_function_is_longer_than_a_screen():
    kernels = {SRC / name for name in KERNEL_FILES}
    found = [f for path in source_files() if path not in kernels for f in long_functions(path)]
    assert found == []


def physical_lines(path: Path) -> int:
    """A file's lines as an editor counts them (a last line without a newline counts)."""
    return len(path.read_bytes().splitlines())


def test_no_module_is_longer_than_its_job():
    long = {SRC / name for name in LONG_MODULES}
    found = [
        f"{path.relative_to(SRC)} ({physical_lines(path)})"
        for path in source_files()
        if path not in long and physical_lines(path) > MAX_MODULE_LINES
    ]
    assert found == []


def test_the_module_checker_counts_physical_lines(tmp_path):
    path = tmp_path / "module.py"
    path.write_bytes(b'"""Doc."""\n\n\nx = 1\r\ny = 2')
    assert physical_lines(path) == 5
    assert all((SRC / name).is_file() for name in LONG_MODULES)


@pytest.mark.parametrize("word", ["STUDY.md", "pending"])
def test_no_leftover_of_the_external_spec_or_the_pending_models(word):
    hits = [
        f"{path.relative_to(SRC)}:{number}"
        for path in source_files()
        for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1)
        if word in line
    ]
    assert hits == []


def all_imports(path: Path, modules: set[str]) -> set[str]:
    """The exogen modules a file imports, at its top or inside a function (a cycle hidden
    in a function's import is still a cycle of the design); ``from pkg import submodule``
    counts as an import of the submodule."""
    names = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            for alias in node.names:
                submodule = f"{node.module}.{alias.name}"
                names.add(submodule if submodule in modules else node.module)
        elif isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
    return {name for name in names if name in modules}


def test_no_import_cycle():
    modules = {module_name(path): path for path in source_files()}
    graph = nx.DiGraph()
    for name, path in modules.items():
        graph.add_node(name)
        graph.add_edges_from((name, target) for target in all_imports(path, set(modules)))
    cycles = [cycle for cycle in nx.simple_cycles(graph) if len(cycle) > 1]
    assert cycles == []


def test_console_output_lives_in_the_cli_only():
    talkers = []
    for path in source_files():
        if path.relative_to(SRC).parts[0] == "cli":
            continue
        tree = ast.parse(path.read_text(encoding="utf-8"))
        imports_rich = any(name.split(".")[0] == "rich" for _, name in imported_modules(tree))
        prints = any(
            isinstance(node, ast.Call) and getattr(node.func, "id", None) == "print"
            for node in ast.walk(tree)
        )
        if imports_rich or prints:
            talkers.append(str(path.relative_to(SRC)))
    assert talkers == []


def test_the_cycle_checker_sees_an_import_inside_a_function(tmp_path):
    path = tmp_path / "module.py"
    path.write_text("def f():\n    from exogen.data import registry\n", encoding="utf-8")
    assert all_imports(path, {"exogen.data.registry"}) == {"exogen.data.registry"}


def test_no_module_imports_the_package_root():
    """The root only names what the layers define (and imports them lazily): a module that
    imported it would load every layer's names; the version is in the leaf ``version``."""
    rooted = [
        f"{path.relative_to(SRC)}:{line}"
        for path in source_files()
        for line, module in imported_modules(ast.parse(path.read_text(encoding="utf-8")))
        if module == "exogen"
    ]
    assert rooted == []


def named_in_architecture_doc() -> set[str]:
    """The package paragraphs of docs/architecture.md ("**`exogen.data`**: ...")."""
    doc = (SRC.parents[1] / "docs" / "architecture.md").read_text(encoding="utf-8")
    return set(re.findall(r"^\*\*`exogen\.([a-z_]+)`\*\*", doc, flags=re.MULTILINE))


def test_the_architecture_doc_names_every_package_and_only_packages_that_exist():
    """Every package of src/exogen has its paragraph in docs/architecture.md, and every
    paragraph names a package or module that exists (a renamed package fails here)."""
    packages = {path.parent.name for path in SRC.glob("*/__init__.py")}
    named = named_in_architecture_doc()
    assert packages - named == set(), "packages without a paragraph in architecture.md"
    modules = {path.stem for path in SRC.glob("*.py")}
    assert named - packages - modules == set(), "paragraphs of packages that do not exist"


def test_every_layer_entry_is_a_package_or_module_that_exists():
    """``LAYERS`` (and so the doc's layer list it mirrors) names only real code."""
    existing = {path.parent.name for path in SRC.glob("*/__init__.py")}
    existing |= {path.stem for path in SRC.glob("*.py")}
    assert {name for layer in LAYERS for name in layer} - existing == set()


def is_test_module(name: str) -> bool:
    """``tests.<...>.test_<name>``: a module pytest collects (``tests/**/test_*.py``)."""
    parts = name.split(".")
    return parts[0] == "tests" and parts[-1].startswith("test_")


def imported_test_modules(tree: ast.AST) -> list[tuple[int, str]]:
    """The test modules a module imports, at its top or inside a function, as ``import
    tests.x.test_y``, ``from tests.x.test_y import name`` or ``from tests.x import test_y``."""
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [node.module, *(f"{node.module}.{alias.name}" for alias in node.names)]
        elif isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        else:
            continue
        found += [(node.lineno, name) for name in names if is_test_module(name)]
    return sorted(found)


def test_no_test_module_is_imported_by_another_module():
    """A test file's helpers stay its own to change: a helper or fixture that several files
    share lives in a module not named ``test_*`` (``tests/files.py``,
    ``tests/evaluation/study_fakes.py``) or in the folder's conftest.py."""
    found = [
        f"{path.relative_to(TESTS.parent)}:{line} imports {name}"
        for path in sorted(TESTS.rglob("*.py"))
        for line, name in imported_test_modules(ast.parse(path.read_text(encoding="utf-8")))
    ]
    assert found == []


def test_the_test_module_checker_sees_each_form_of_import():
    tree = ast.parse(
        "import tests.cli.test_fit_cli\n"
        "from tests.data.test_model_files import NAME\n"
        "from tests.files import hashes\n"
        "import tests.slow\n"
        "def f():\n"
        "    from tests.analysis import test_forecast, forecast_skills\n"
    )
    assert imported_test_modules(tree) == [
        (1, "tests.cli.test_fit_cli"),
        (2, "tests.data.test_model_files"),
        (6, "tests.analysis.test_forecast"),
    ]
