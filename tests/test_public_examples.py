"""Every public name of ``import exogen`` has a numpydoc docstring with an Examples
section, and its examples run as written (doctest), as from the repository root: in a
fresh folder that sees the repository's ``examples/``, so that what they write under
``runs/`` is new each time."""

from __future__ import annotations

import doctest
import inspect
from pathlib import Path

import pytest

import exogen

REPO = Path(__file__).resolve().parents[1]
PUBLIC = [name for name in exogen.__all__ if name != "__version__"]
FLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE


@pytest.mark.parametrize("name", PUBLIC)
def test_every_public_name_has_an_examples_section(name):
    assert "Examples\n--------\n" in (inspect.getdoc(getattr(exogen, name)) or "")


@pytest.mark.parametrize("name", PUBLIC)
def test_its_examples_run_as_written(name, monkeypatch, tmp_path):
    (tmp_path / "examples").symlink_to(REPO / "examples")
    monkeypatch.chdir(tmp_path)
    tests = doctest.DocTestFinder(recurse=False).find(getattr(exogen, name), name)
    runner = doctest.DocTestRunner(optionflags=FLAGS)
    for test in tests:
        runner.run(test)
    assert runner.tries > 0 and runner.failures == 0
