"""Few-shot curves and the smallest n reaching a target, on hand-made tables."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from exogen.analysis.few_shot import (
    few_shot_curve,
    fold_bootstrap,
    shots_to_reach,
    smallest_shots,
)
from exogen.analysis.uncertainty import Resampling
from exogen.errors import ConfigError
from exogen.results import validate_results

#: (prediction, shots) -> R^2 of folds 0 and 1 for the pair H -> V
SCORES = {
    ("direct", 0): (10.0, 20.0),
    ("direct", 50): (50.0, 66.0),
    ("direct", 200): (80.0, 90.0),
    ("adapted", 50): (30.0, 40.0),
    ("adapted", 200): (58.0, 64.0),
}


def table() -> pd.DataFrame:
    rows = []
    for (prediction, shots), values in SCORES.items():
        for fold, value in enumerate(values):
            rows.append(("H", "V", shots, prediction, fold, "r2", value))
            rows.append(("H", "V", shots, prediction, fold, "rmse", -value))
    for fold in range(2):  # the diagonal: not a transfer cell
        rows.append(("H", "H", 0, "direct", fold, "r2", 99.0))
    frame = pd.DataFrame(
        rows, columns=["home_task", "test_task", "shots", "prediction", "fold", "metric", "value"]
    )
    return validate_results(frame.assign(participant=1, algorithm="lwpr", output="all"))


def test_curve_is_the_fold_mean_per_shot_count_and_adapted_starts_at_the_direct_zero():
    curve = few_shot_curve(table()).set_index(["prediction", "shots"])["value"]
    assert curve.to_dict() == {
        ("adapted", 0): 15.0,
        ("adapted", 50): 35.0,
        ("adapted", 200): 61.0,
        ("direct", 0): 15.0,
        ("direct", 50): 58.0,
        ("direct", 200): 85.0,
    }


def test_smallest_shots_reaching_the_target():
    reached = shots_to_reach(table(), target=58.0).set_index("prediction")
    assert reached.loc["direct", "shots"] == 50  # 58 reaches 58
    assert reached.loc["adapted", "shots"] == 200
    none = shots_to_reach(table(), target=90.0).set_index("prediction")
    assert math.isnan(none.loc["direct", "shots"]) and not none.loc["direct", "reached"]
    assert smallest_shots(np.array([[1.0, 5.0], [3.0, 7.0]]), [0, 10], 2.0) == 0


def test_interval_is_computed_by_the_given_function_from_the_fold_scores():
    def per_fold_range(scores, statistic):
        """The statistic of each fold alone: its smallest and largest."""
        values = [statistic(scores[[i]]) for i in range(len(scores))]
        return min(values), max(values)

    reached = shots_to_reach(table(), target=60.0, interval=per_fold_range)
    direct = reached.set_index("prediction").loc["direct"]
    # fold 0 reaches 60 at 200 (50 < 60), fold 1 at 50 (66); the mean (58) at 200
    assert (direct["shots"], direct["low"], direct["high"]) == (200, 50, 200)


def test_a_metric_that_cannot_be_reached_is_refused():
    with pytest.raises(ConfigError, match=r"'rmse'.*valid: r2"):
        shots_to_reach(table(), target=1.0, metric="rmse")


def test_fold_bootstrap_interval_of_the_smallest_n():
    """Two folds: a resample is {0, 0}, {1, 1} (a quarter each) or one of each (a half).
    Target 60: fold 0 reaches it at 200, fold 1 at 50, their mean (58) at 200, so only
    {1, 1} gives 50: the 95% interval is [50, 200]. Target 88: only {1, 1} reaches it
    (at 200, score 90), the other three quarters never do (inf)."""
    interval = fold_bootstrap(Resampling(resamples=2000, confidence=0.95, seed=0))
    direct = shots_to_reach(table(), 60.0, interval=interval).set_index("prediction").loc["direct"]
    assert (direct["shots"], direct["low"], direct["high"]) == (200, 50, 200)
    never = shots_to_reach(table(), 88.0, interval=interval).set_index("prediction").loc["direct"]
    assert math.isnan(never["shots"])
    assert (never["low"], never["high"]) == (200, math.inf)
