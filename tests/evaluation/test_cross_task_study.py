"""Cross-task intervals in a study: the leave-one-task-out units of ``PairsSource``
calibrate across their two training tasks, add ``difficulty_auroc`` with a learned
scale, leave every other number as it was, and never read the test task."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from exogen.config.study import build_config, build_run_options
from exogen.errors import ConfigError
from exogen.experiments.study import run_study
from tests.evaluation.study_fakes import FakeRegistry, PairsSource

LOTO = {
    "tasks": ["A", "B", "C"],
    "algorithms": ["ridge"],
    "intervals": [0.9],
    "training": {"kind": "leave_one_task_out"},
}
INTERVALS = ("coverage_0.9", "interval_width_0.9")


class ChangedC(PairsSource):
    """``PairsSource`` with other draws of task C (another seed for it alone)."""

    def load_task(self, participant: int, task: str) -> pd.DataFrame:
        if task == "C":
            return PairsSource(self.n_pairs, seed=99).load_task(participant, task)
        return super().load_task(participant, task)


def _run(tmp_path, calibration, source=None) -> pd.DataFrame:
    raw = {**LOTO, "interval_calibration": calibration, "selection": {"kind": "all"}}
    raw |= {"n_jobs": 1, "out": tmp_path / "out"}
    source = source or PairsSource(n_pairs=600)
    return run_study(
        build_config(raw), build_run_options(raw), dataset=source, registry=FakeRegistry()
    ).results


@pytest.fixture(scope="module")
def within_and_learned(tmp_path_factory):
    folder = tmp_path_factory.mktemp("cross")
    learned = {"kind": "cross_task", "scale": "learned"}
    return _run(folder / "within", "within_task"), _run(folder / "learned", learned)


def test_cross_task_changes_the_intervals_and_no_other_number(within_and_learned):
    within, learned = within_and_learned
    added = learned["metric"] == "difficulty_auroc"
    kept = learned[~added].reset_index(drop=True)
    intervals = kept["metric"].isin(INTERVALS).to_numpy()
    timing = kept["metric"].str.endswith("_seconds").to_numpy()
    pd.testing.assert_frame_equal(kept.drop(columns="value"), within.drop(columns="value"))
    same = ~intervals & ~timing
    np.testing.assert_array_equal(kept["value"][same], within["value"][same])
    assert not np.array_equal(kept["value"][intervals], within["value"][intervals])


def test_a_learned_scale_adds_its_auroc_per_output_and_averaged(within_and_learned):
    _, learned = within_and_learned
    auroc = learned[learned["metric"] == "difficulty_auroc"]
    outputs = set(learned.loc[learned["metric"] == "rmse", "output"])
    assert set(auroc["output"]) == outputs
    assert auroc["value"].between(0, 1).all()
    cells = auroc.groupby(["home_task", "fold", "test_task"]).size()
    assert len(cells) == 3 * 5 * 3 and (cells == len(outputs)).all()


def test_the_test_task_is_never_read_to_calibrate(tmp_path):
    """Set A+B's intervals on A and B are the same whatever task C holds; those of the
    sets that train on C are not (the change of C is seen where it may be)."""
    learned = {"kind": "cross_task", "scale": "learned"}
    plain = _run(tmp_path / "plain", learned, PairsSource(n_pairs=600))
    changed = _run(tmp_path / "changed", learned, ChangedC(n_pairs=600))
    intervals = plain["metric"].isin(INTERVALS)
    blind = intervals & (plain["home_task"] == "A+B") & plain["test_task"].isin(["A", "B"])
    np.testing.assert_array_equal(plain["value"][blind], changed["value"][blind])
    trained_on_c = intervals & (plain["home_task"] == "A+C") & (plain["test_task"] == "A")
    assert not np.array_equal(plain["value"][trained_on_c], changed["value"][trained_on_c])


def test_a_constant_scale_has_no_difficulty(tmp_path):
    results = _run(tmp_path, "cross_task")
    assert "coverage_0.9" in set(results["metric"])
    assert "difficulty_auroc" not in set(results["metric"])


def test_a_learned_scale_within_a_task_is_a_config_error_naming_the_field():
    with pytest.raises(ConfigError, match="field 'interval_calibration'"):
        build_config({**LOTO, "interval_calibration": {"kind": "within_task", "scale": "learned"}})
    with pytest.raises(ConfigError, match="interval_calibration"):
        build_config({**LOTO, "interval_calibration": "across"})
