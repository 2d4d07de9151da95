"""Fixtures shared by the command tests."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from tests.cli.fit_helpers import SMALL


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
