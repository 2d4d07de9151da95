"""A study of ridge on the fakes (``study_fakes``), the number of its units and the rows of
its results that are numbers of the models, for the tests of study folders and faults."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from exogen.config.study import build_config, build_run_options
from exogen.experiments.study import run_study
from tests.evaluation.study_fakes import FakeRegistry, PairsSource

#: 1 participant x 3 home tasks x 5 folds of ridge
N_UNITS = 15


def study(out: Path | str, **fields):
    raw = {"algorithms": ["ridge"], "selection": {"kind": "all"}, "n_jobs": 1, "out": out}
    raw |= fields
    return run_study(
        build_config(raw), build_run_options(raw), dataset=PairsSource(), registry=FakeRegistry()
    )


def scores(table: pd.DataFrame) -> pd.DataFrame:
    """The rows whose values are numbers of the models (timings vary from run to run)."""
    return table[table["metric"].isin(["r2", "rmse", "mae"])].reset_index(drop=True)
