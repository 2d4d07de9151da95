"""Fixtures shared by the command tests."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from tests.cli.fit_helpers import SMALL


@pytest.fixture(autouse=True)
def console_width_from_the_environment(monkeypatch):
    """The CLI's consoles measure the terminal at each call, as in a shell: rich fixes a
    console's width from ``COLUMNS`` when the console is built, and a test process may
    build it with one set (pytest-xdist's workers inherit ``COLUMNS=80``, and so does a
    ``CliRunner`` call given ``env={"COLUMNS": ...}`` that first imports the CLI), so the
    width a later test gives would not reach it."""
    from exogen.cli.common import console, err_console

    for built in (console, err_console):
        monkeypatch.setattr(built, "_width", None)


@pytest.fixture
def config(tmp_path) -> Path:
    """A study config on the small synthetic MyoPro: every sample, one step of history."""
    path = tmp_path / "fit.yaml"
    path.write_text(
        yaml.safe_dump(
            {
                "dataset": {"name": "synthetic", "params": SMALL},
                "selection": {"kind": "all"},
                "history": 1,
            }
        )
    )
    return path
