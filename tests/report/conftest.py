"""Report fixtures: synthetic study directories, and their reports built once per session."""

from __future__ import annotations

from pathlib import Path

import pytest

from exogen.report import build_report
from tests.analysis.synthetic_study import QUALITY, results_table, write_study

SMALL_ALGORITHMS = ("knn", "svr")


@pytest.fixture(scope="session")
def full_study(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Six algorithms, trials and data-quality findings: every section has content."""
    return write_study(tmp_path_factory.mktemp("full_study"), quality=QUALITY)


@pytest.fixture(scope="session")
def full_report(full_study: Path) -> Path:
    """The ``index.html`` of the full study's report."""
    return build_report(full_study)


@pytest.fixture(scope="session")
def small_study(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Two algorithms (LWPR among the missing), no trials and no quality file."""
    return write_study(
        tmp_path_factory.mktemp("small_study"), results_table(SMALL_ALGORITHMS), trials=False
    )
