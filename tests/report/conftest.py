"""Report fixtures: synthetic study directories, and their reports built once per session."""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import pytest

from exogen.report import build_report
from tests.analysis.synthetic_study import QUALITY, SUMMARY, results_table, write_study

SMALL_ALGORITHMS = ("knn", "svr")
#: what summary.json says of a run beyond the synthetic SUMMARY: tuning, warnings, units
RUN_SUMMARY = SUMMARY | {
    "tuned": [
        {"participant": p, "algorithm": "lwpr", "home_task": t, "params": {"init_D": d}}
        | {"inner_r2": r}
        for p, t, d, r in ((1, "H", 0.5, 7.04), (1, "V", 0.1, 14.68), (2, "H", 25.0, 30.38))
    ],
    "not_requested": ["zero_delta", "same_step"],
    "warnings": {"mlp: ConvergenceWarning: lbfgs failed to converge": 12},
    "units": {"computed": 558, "reused": 0, "recomputed": 0},
}


@pytest.fixture(scope="module")
def chromium() -> str:
    """The headless browser the page tests open pages in."""
    path = shutil.which("chromium") or shutil.which("chromium-browser")
    if path is None:
        if os.environ.get("CI"):
            pytest.fail("CI must provide chromium (Debian package `chromium`)")
        pytest.skip("chromium is not installed (apt-get install chromium)")
    return path


@pytest.fixture(scope="session")
def full_study(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Six algorithms, trials, data-quality findings and a run summary: every section has
    content."""
    study = write_study(tmp_path_factory.mktemp("full_study"), quality=QUALITY)
    (study / "summary.json").write_text(json.dumps(RUN_SUMMARY))
    return study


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
