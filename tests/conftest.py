"""Shared fixtures. Real-data tests read the PeARL files through ``EXOGEN_DATA_DIR``.

In CI (``CI`` set) a missing data directory or optional package is an error, never a
silent skip; on a researcher's machine without them, those tests are skipped with the
reason (``require``).
"""

from __future__ import annotations

import importlib
import os
from pathlib import Path
from types import ModuleType

import pytest

from exogen.data.pearl import DATA_DIR_ENV, NAME, PearlDataset
from tests.slow import is_slow

TESTS = Path(__file__).resolve().parent


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Mark the tests ``tests.slow`` names ``slow``: ``pytest -m "not slow"`` leaves them
    out (the fast run of the README)."""
    for item in items:
        if item.path.is_relative_to(TESTS) and is_slow(
            item.path.relative_to(TESTS).as_posix(), getattr(item, "originalname", item.name)
        ):
            item.add_marker(pytest.mark.slow)


def _data_root() -> Path | None:
    data_dir = os.environ.get(DATA_DIR_ENV)
    if data_dir and (Path(data_dir) / NAME).is_dir():
        return Path(data_dir) / NAME
    return None


@pytest.fixture(scope="session")
def pearl_root() -> Path:
    """The local folder holding the PeARL files (``$EXOGEN_DATA_DIR/pearl-myopro-2023``)."""
    root = _data_root()
    if root is None:
        if os.environ.get("CI"):
            pytest.fail(f"CI must set {DATA_DIR_ENV} to a directory holding {NAME}/")
        pytest.skip(f"real-data test: set {DATA_DIR_ENV} to a directory holding {NAME}/")
    return root


@pytest.fixture(scope="session")
def pearl(pearl_root: Path) -> PearlDataset:
    """The PeARL dataset, read from the local copy (no download)."""
    return PearlDataset()


def require(module: str, reason: str) -> ModuleType:
    """Import an optional module for a test: skipped without it, but a failure in CI."""
    try:
        return importlib.import_module(module)
    except ImportError:
        if os.environ.get("CI"):
            pytest.fail(f"CI must install {module} ({reason})")
        pytest.skip(f"{module} is not installed ({reason})")
