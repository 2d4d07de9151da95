"""The code in a unit key is exactly the code the unit executes: a docstring or a comment
changes no key, a changed Kalman default changes the folder dataset's keys, a changed
function body in a module a unit executes changes its key, and a change in a module it
does not execute keeps it.

Each test edits a copy of the installed package by hand-written text edits (a comment, a
docstring, a statement) and compares the keys computed from the copy with the keys of the
installed package; which datasets' units run which files follows from what their code
does (PeARL reads published Processed files, the synthetic generator and a folder's
Model files run the Kalman filter)."""

from __future__ import annotations

import ast
import re
import shutil
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest

import exogen
from exogen.config.study import build_config
from exogen.data.pearl import CACHE_DIR_ENV
from exogen.datasets import resolve_dataset
from exogen.evaluation.resolved import resolve_study, study_samples
from exogen.evaluation.units import FitUnit, UnitData, fit_units
from exogen.evaluation.work import run_fit_unit
from exogen.store import identity
from tests.data.folder_helpers import describe, processed_folder

DATASETS = ("pearl-myopro-2023", "synthetic", "folder")


@pytest.fixture(autouse=True)
def cache_dir(tmp_path, monkeypatch):
    """Every parse of these tests goes to a cache of their own."""
    monkeypatch.setenv(CACHE_DIR_ENV, str(tmp_path / "cache"))


@pytest.fixture
def package_copy(tmp_path: Path) -> Path:
    copy = tmp_path / "exogen"
    shutil.copytree(
        Path(exogen.__file__).parent, copy, ignore=shutil.ignore_patterns("__pycache__")
    )
    return copy


def roots(dataset: str) -> tuple[str, ...]:
    return tuple(sorted({*FitUnit.CODE, *identity.dataset_modules(dataset)}))


def identities(package: Path) -> dict[str, str]:
    """The code identity of a fit unit on each dataset, from the package at ``package``."""
    return {name: identity.code_identity(package, roots(name)) for name in DATASETS}


def edit(path: Path, change) -> None:
    """Apply ``change`` to the text of ``path``; the edited file still compiles."""
    before = path.read_text(encoding="utf-8")
    after = change(before)
    assert after != before, f"the edit changed nothing in {path}"
    compile(after, str(path), "exec")
    path.write_text(after, encoding="utf-8")


def comments_and_docstrings_edited(text: str) -> str:
    """A comment line first, a trailing comment on every ``def`` line, and a word added to
    every docstring (a line opening with triple quotes after a line ending with ``:``,
    or the file's first line)."""
    lines = text.splitlines(keepends=True)
    out = ["# a comment added above everything\n"]
    previous = ":"
    for line in lines:
        stripped = line.strip()
        if stripped.startswith('"""') and previous.endswith(":"):
            line = line.replace('"""', '"""Edited. ', 1)
        if stripped.startswith("def ") and stripped.endswith(":"):
            line = line.rstrip("\n") + "  # a trailing comment\n"
        out.append(line)
        previous = stripped or previous
    return "".join(out)


def body_edited(text: str) -> str:
    """A statement added before the first ``return`` of the file: code, not a comment."""
    edited, count = re.subn(
        r"^(\s+)return\b", r"\1_an_edit = 0\n\1return", text, count=1, flags=re.M
    )
    assert count == 1
    names = {n.id for n in ast.walk(ast.parse(edited)) if isinstance(n, ast.Name)}
    assert "_an_edit" in names
    return edited


def test_the_copy_has_the_installed_identity(package_copy):
    assert identities(package_copy) == {
        name: identity.installed_code_identity(roots(name)) for name in DATASETS
    }


def test_a_docstring_or_comment_edit_anywhere_keeps_every_key(package_copy):
    before = identities(package_copy)
    edited = 0
    for path in sorted(package_copy.rglob("*.py")):
        text = path.read_text(encoding="utf-8")
        if '"""' in text:
            edit(path, comments_and_docstrings_edited)
            edited += 1
    assert edited > 150  # (nearly) every module of the package
    assert identities(package_copy) == before


@pytest.fixture
def running_the_copy(package_copy, monkeypatch):
    """The unit keys of this process name the code of ``package_copy``."""
    monkeypatch.setattr(identity, "PACKAGE", package_copy)
    identity.installed_code_identity.cache_clear()
    yield package_copy
    identity.installed_code_identity.cache_clear()


def test_a_changed_kalman_default_recomputes_the_folder_datasets_units(running_the_copy, tmp_path):
    folder = processed_folder(tmp_path / "recordings")
    configs = {
        "folder": {"dataset": {"name": "folder", "params": {"path": str(folder)}}},
        "synthetic": {"dataset": {"name": "synthetic", "params": {"participants": 1}}},
    }
    before = {name: unit_keys(raw) for name, raw in configs.items()}
    pearl = identity.code_entry(FitUnit.CODE, "pearl-myopro-2023")
    edit(
        running_the_copy / "kalman_params.py",
        lambda t: t.replace("R: float = 0.1", "R: float = 0.2"),
    )
    identity.installed_code_identity.cache_clear()
    after = {name: unit_keys(raw) for name, raw in configs.items()}
    assert len(before["folder"]) == 2 * 2 * 5  # participants x home tasks x folds
    assert before["folder"].isdisjoint(after["folder"])
    # the synthetic recordings are filtered too; PeARL's Processed files are published
    assert before["synthetic"].isdisjoint(after["synthetic"])
    assert identity.code_entry(FitUnit.CODE, "pearl-myopro-2023") == pearl


def unit_keys(raw: dict) -> set[str]:
    config = build_config({**raw, "algorithms": ["ridge"], "selection": {"kind": "all"}})
    plan = resolve_study(config)
    return {unit.key for unit in fit_units(plan, {})}


@pytest.mark.parametrize(
    ("edited", "changes"),
    [
        # what every unit runs: fitting, scoring, the samples, the models, the errors
        ("evaluation/work.py", set(DATASETS)),
        ("evaluation/metrics.py", set(DATASETS)),
        ("evaluation/resolved.py", set(DATASETS)),
        ("samples/build.py", set(DATASETS)),
        ("models/knn.py", set(DATASETS)),
        ("models/registry.py", set(DATASETS)),
        ("errors.py", set(DATASETS)),
        ("data/validation.py", set(DATASETS)),
        # what one dataset's units run
        # a folder's checksums use PeARL's sha256 (data.folder.checksums)
        ("data/pearl.py", {"pearl-myopro-2023", "folder"}),
        ("data/synthetic/model.py", {"synthetic"}),
        ("kalman.py", {"synthetic", "folder"}),
        ("preprocess/pipeline.py", {"folder"}),
        ("data/folder/reading.py", {"folder"}),
        # what no unit runs
        ("data/quality/checks.py", set()),
        ("evaluation/table.py", set()),
        ("evaluation/trials.py", set()),
        ("analysis/summary.py", set()),
        ("report/tables.py", set()),
        ("experiments/study.py", set()),
        ("execution/execute.py", set()),
        ("cli/common.py", set()),
        # the folder dataset imports the guard of every writer (data.outputs), which
        # imports the study folder's names
        ("layout.py", {"folder"}),
        # what a unit's description holds as values
        ("config/study.py", set()),
        ("training/kinds/subsets.py", set()),
        ("store/unit_store.py", set()),
    ],
)
def test_a_changed_function_body_changes_the_keys_of_the_units_that_run_it(
    package_copy, edited, changes
):
    before = identities(package_copy)
    edit(package_copy / edited, body_edited)
    after = identities(package_copy)
    assert {name for name in DATASETS if after[name] != before[name]} == changes


def executed_modules(run) -> set[str]:
    """The exogen modules whose functions run while ``run()`` does (a profile hook)."""
    package = str(Path(exogen.__file__).parent)
    seen: set[str] = set()

    def hook(frame, event, arg):
        if event == "call" and frame.f_code.co_filename.startswith(package):
            seen.add(frame.f_code.co_filename)

    sys.setprofile(hook)
    try:
        run()
    finally:
        sys.setprofile(None)
    files = {path: module for module, path in identity.module_files(Path(package)).items()}
    return {files[path] for path in seen}


def test_every_module_a_unit_runs_is_in_its_code():
    raw = {
        "dataset": {"name": "synthetic", "params": {"participants": 1, "blocks": 2}},
        "algorithms": ["knn"],
        "tasks": ["H", "V"],
        "selection": {"kind": "all"},
    }
    plan = resolve_study(build_config(raw))
    unit = fit_units(plan, {})[0]  # its key, and so its code, is known before it runs
    kept: list[dict] = []
    store = SimpleNamespace(save=kept.append)  # computing, not keeping (store, atomic)

    def compute() -> None:
        frames = {(1, t): plan.dataset.load_task(1, t) for t in plan.tasks}
        samples = study_samples(plan, frames)
        data = UnitData(samples={task: samples[(1, task, 1)] for task in plan.tasks})
        run_fit_unit(unit, data, plan.registry, store)  # type: ignore[arg-type]

    ran = executed_modules(compute)
    code = identity.closure(Path(exogen.__file__).parent, roots("synthetic"))
    outside = {
        m for m in ran - set(code) if not any(m.startswith(p) for p in identity.NOT_FOLLOWED)
    }
    assert {"exogen.data.synthetic.dataset", "exogen.kalman", "exogen.models.knn"} <= ran
    assert len(kept) == 1 and kept[0]["tests"]
    assert outside == set()


def test_a_folder_of_model_files_runs_the_filter_its_code_holds(tmp_path, pearl_root):
    name = "Model_data_20231212-114813_LeftFootRightEye.csv"
    (tmp_path / "lab").mkdir()
    (tmp_path / "lab" / name).write_bytes((pearl_root / "participant1" / name).read_bytes())
    describe(
        tmp_path / "lab",
        {"files": [{"participant": 1, "task": "LR", "path": name, "format": "model"}]},
    )
    source = resolve_dataset("folder", {"path": str(tmp_path / "lab")})
    ran = executed_modules(lambda: source.load_task(1, "LR"))
    code = identity.closure(Path(exogen.__file__).parent, roots("folder"))
    assert {"exogen.kalman", "exogen.preprocess.pipeline"} <= ran
    assert ran <= set(code)
    # the filter reads the defaults of kalman_params, values no call of a function shows
    assert "exogen.kalman_params" in code


def test_relative_and_function_level_imports_are_followed(tmp_path):
    package = tmp_path / "exogen"
    (package / "inner").mkdir(parents=True)
    files = {
        "__init__.py": "",
        "first.py": "from .inner import second\n",
        "inner/__init__.py": "",
        "inner/second.py": "def f():\n    from ..third import g\n    return g()\n",
        "third.py": "def g():\n    return 1\n",
        "unused.py": "def h():\n    return 2\n",
    }
    for name, text in files.items():
        (package / name).write_text(text, encoding="utf-8")
    found = identity.closure(package, ["exogen.first"])
    assert set(found) == {"exogen.first", "exogen.inner", "exogen.inner.second", "exogen.third"}
