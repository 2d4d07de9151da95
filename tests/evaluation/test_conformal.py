"""Split-conformal intervals and the OOD flag against independent answers: MAPIE's
quantile, hand-computed ranks, and two systems whose noise is known exactly (a linear
map with Gaussian noise of standard deviation ``NOISE``, and the synthetic MyoPro with
its true dynamics as the model, whose residuals are the gyro noise, ``delta_noise``).

The known-noise checks read the diagonal cells of a study (the second half of each
held-out fold, calibrated on the first half): 90% intervals must cover 90% +- 1.5 points
and be ``2 * z_0.95 * sigma`` wide within 5%."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy.stats import norm
from sklearn.base import BaseEstimator, RegressorMixin
from sklearn.linear_model import LinearRegression
from sklearn.pipeline import Pipeline

from exogen.config.study import build_config, build_run_options
from exogen.data.synthetic import SyntheticDataset, delta_noise, true_dynamics
from exogen.errors import ConfigError
from exogen.evaluation.conformal import (
    Calibration,
    conformal_quantile,
    level_name,
    min_calibration,
)
from exogen.experiments.study import run_study
from tests.evaluation.study_fakes import NOISE, FakeRegistry, FakeSpec, PairsSource

#: the width of a central 90% interval of N(0, sigma^2), in units of sigma
Z90_WIDTH = 2 * norm.ppf(0.95)


def study(tmp_path: Path, raw: dict, **injected) -> pd.DataFrame:
    raw = {"selection": {"kind": "all"}, "n_jobs": 1, "out": tmp_path / "out", **raw}
    return run_study(build_config(raw), build_run_options(raw), **injected).results


def diagonal(results: pd.DataFrame, metric: str, seen: bool = True) -> pd.Series:
    """Per output, the fold mean of ``metric`` on the held-out (or the other) tasks."""
    rows = results[results["metric"] == metric]
    rows = rows[(rows["home_task"] == rows["test_task"]) == seen]
    return rows.groupby("output")["value"].mean()


def test_the_quantile_is_mapies_split_conformal_half_width():
    """MAPIE's ``SplitConformalRegressor`` (prefit, absolute residuals) on one output
    gives intervals of the same half-width."""
    mapie = pytest.importorskip("mapie.regression")
    rng = np.random.default_rng(3)
    X = rng.normal(size=(600, 2))
    y = X @ [1.0, -2.0] + rng.standard_t(3, size=600)
    model = LinearRegression().fit(X[:200], y[:200])
    for level in (0.5, 0.8, 0.9):
        theirs = mapie.SplitConformalRegressor(model, confidence_level=level, prefit=True)
        theirs.conformalize(X[200:413], y[200:413])
        predicted, bounds = theirs.predict_interval(X[413:])
        ours = conformal_quantile(np.abs(y[200:413] - model.predict(X[200:413])), level)
        np.testing.assert_allclose(bounds[:, 1, 0] - predicted, ours[0], rtol=1e-12)


def test_the_quantile_is_the_rank_ceil_n_plus_one_times_level():
    """By hand: 9 scores 1..9 at 0.9 give the 9th (ceil(10 * 0.9) = 9); 19 at 0.9 the
    18th; at 0.5, 4 scores give the 3rd (ceil(2.5))."""
    assert conformal_quantile(np.arange(1.0, 10.0), 0.9)[0] == 9.0
    assert conformal_quantile(np.arange(1.0, 20.0)[::-1], 0.9)[0] == 18.0
    assert conformal_quantile(np.array([4.0, 1.0, 3.0, 2.0]), 0.5)[0] == 3.0
    assert [min_calibration(v) for v in (0.5, 0.9, 0.95)] == [1, 9, 19]


def test_too_few_calibration_samples_is_a_one_line_config_error():
    with pytest.raises(ConfigError, match=r"field 'intervals': level 0.9 needs at least 9 .*got 8"):
        Calibration.of(np.zeros((8, 2)), np.ones((8, 2)), [0.9])


def test_linear_system_intervals_cover_their_level_at_the_noise_width(tmp_path):
    """20000 samples per task, 5 folds: 2000 calibrate and 2000 are scored per fold; the
    linear model is exact up to the noise, on its home task A and on the far task C."""
    results = study(
        tmp_path,
        {"tasks": ["A", "C"], "algorithms": ["ridge"], "intervals": [0.9]},
        dataset=PairsSource(n_pairs=20_000),
        registry=FakeRegistry(),
    )
    for seen in (True, False):
        coverage = diagonal(results, "coverage_0.9", seen)
        assert len(coverage) == 5  # four outputs and their mean
        assert np.all(np.abs(coverage - 0.9) <= 0.015), coverage
        width = diagonal(results, "interval_width_0.9", seen) / (Z90_WIDTH * NOISE)
        assert np.all(np.abs(width - 1) <= 0.05), width


def test_the_ood_flag_is_rare_on_the_home_task_and_certain_far_from_it(tmp_path):
    """Task C's inputs lie in [4, 6], A's in [-1, 1]: every C sample is far; of A's
    held-out samples about 1 - 0.95 are flagged (2000 per fold, 5 folds)."""
    results = study(
        tmp_path,
        {"tasks": ["A", "C"], "algorithms": ["ridge"], "intervals": [0.9]},
        dataset=PairsSource(n_pairs=10_000),
        registry=FakeRegistry(),
    )
    share = results[results["metric"] == "ood_share"]
    home = share[share["home_task"] == share["test_task"]].groupby("home_task")["value"].mean()
    away = share[share["home_task"] != share["test_task"]]
    assert len(home) == 2 and len(away) == 10
    assert np.all(np.abs(home - 0.05) <= 0.015), home
    assert np.all(away["value"] == 1.0)


class TrueDynamics(RegressorMixin, BaseEstimator):
    """The synthetic MyoPro's expected delta as a model: its residuals are the noise."""

    def __init__(self, participant: int = 1, blocks: int = 9):
        self.participant = participant
        self.blocks = blocks

    def fit(self, X, y):
        self.f_ = true_dynamics(SyntheticDataset(participants=1, blocks=self.blocks), 1)
        return self

    def predict(self, X):
        return self.f_(np.asarray(X))


class TruthRegistry(FakeRegistry):
    """``truth``: the true dynamics, fed the raw inputs (no scaler)."""

    SPEC = FakeSpec("truth", "the synthetic MyoPro's true dynamics", {}, TrueDynamics)

    def model_names(self) -> tuple[str, ...]:
        return ("truth",)

    def get_spec(self, name: str) -> FakeSpec:
        return self.SPEC

    def build_model(self, name, params=None, *, n_threads=1, random_state=None) -> Pipeline:
        return Pipeline([("model", TrueDynamics())])


def test_synthetic_myopro_intervals_of_the_true_dynamics_match_its_noise(tmp_path):
    """Participant 1, 9 blocks, tasks H and V (about 3900 samples each, 5 folds: about
    390 calibrate and 390 are scored per fold, 3900 in all per output)."""
    results = study(
        tmp_path,
        {
            "dataset": {"name": "synthetic", "params": {"participants": 1, "blocks": 9}},
            "tasks": ["H", "V"],
            "algorithms": ["truth"],
            "intervals": [0.9],
        },
        registry=TruthRegistry(),
    )
    sigma = delta_noise(SyntheticDataset(participants=1, blocks=9), 1)
    outputs = ["elbow_angle_delta", "elbow_velocity_delta", "wrist_angle_delta"]
    outputs.append("wrist_velocity_delta")
    for seen in (True, False):
        coverage = diagonal(results, "coverage_0.9", seen)[outputs]
        assert np.all(np.abs(coverage - 0.9) <= 0.015), coverage
        width = diagonal(results, "interval_width_0.9", seen)[outputs] / (Z90_WIDTH * sigma)
        assert np.all(np.abs(width - 1) <= 0.05), width


def test_intervals_leave_every_other_number_of_a_study_as_it_was(tmp_path):
    raw = {"tasks": ["A", "C"], "algorithms": ["ridge", "knn"]}
    source, registry = PairsSource(n_pairs=300), FakeRegistry()
    plain = study(tmp_path / "plain", raw, dataset=source, registry=registry)
    both = study(
        tmp_path / "both", {**raw, "intervals": [0.5, 0.9]}, dataset=source, registry=registry
    )
    added = both["metric"].str.startswith(("coverage_", "interval_width_", "ood_"))
    kept = both[~added].drop(columns="value").reset_index(drop=True)
    timing = plain["metric"].str.endswith("_seconds").to_numpy()
    pd.testing.assert_frame_equal(kept, plain.drop(columns="value"))
    np.testing.assert_array_equal(both[~added]["value"][~timing], plain["value"][~timing])
    assert set(both[added]["metric"]) == {
        "coverage_0.5",
        "coverage_0.9",
        "interval_width_0.5",
        "interval_width_0.9",
        "ood_share",
        "ood_auroc",
    }


def test_a_level_the_held_out_folds_cannot_calibrate_is_refused_before_anything_runs(tmp_path):
    """300 samples, 5 folds: 60 per held-out fold, 30 calibrate; 0.99 needs 99."""
    with pytest.raises(ConfigError, match=r"field 'intervals': level 0.99 needs at least 99 .* 30"):
        study(
            tmp_path,
            {"tasks": ["A"], "algorithms": ["ridge"], "intervals": [0.99]},
            dataset=PairsSource(n_pairs=300),
            registry=FakeRegistry(),
        )
    assert not (tmp_path / "out").exists()


def test_the_ood_flag_needs_its_own_calibration_samples_even_for_a_low_level(tmp_path):
    """30 samples, 5 folds: 6 per held-out fold, 3 calibrate; 0.5 needs 1, the flag's
    0.95 needs 19."""
    with pytest.raises(ConfigError, match=r"the OOD flag \(level 0.95\) needs at least 19 .* 3 "):
        study(
            tmp_path,
            {"tasks": ["A"], "algorithms": ["ridge"], "intervals": [0.5]},
            dataset=PairsSource(n_pairs=30),
            registry=FakeRegistry(),
        )


def test_a_level_is_named_in_positional_notation():
    assert [level_name(v) for v in (0.9, 0.5, 0.00001)] == ["0.9", "0.5", "0.00001"]


@pytest.mark.parametrize("levels", [[1.2], [0.0], [0.9, 0.9]])
def test_a_bad_level_is_a_config_error_naming_the_field(levels):
    with pytest.raises(ConfigError, match=r"field 'intervals'") as caught:
        build_config({"intervals": levels})
    assert "\n" not in str(caught.value)


def test_rollout_intervals_of_the_true_dynamics_match_the_noise_at_one_step(tmp_path):
    """A rollout's first step is the one-step prediction: with a window at every row
    (``rollout_stride`` 1; about 390 calibrate per fold), its 90% intervals at horizon 1
    cover 90% +- 1.5 points at the noise width +- 5%, seen and unseen."""
    results = study(
        tmp_path,
        {
            "dataset": {"name": "synthetic", "params": {"participants": 1, "blocks": 9}},
            "tasks": ["H", "V"],
            "algorithms": ["truth"],
            "intervals": [0.9],
            "prediction": ["rollout"],
            "horizons": [1, 2],
            "rollout_stride": 1,
        },
        registry=TruthRegistry(),
    )
    one_step = results[(results["horizon"] == 1) & (results["prediction"] == "rollout")]
    sigma = delta_noise(SyntheticDataset(participants=1, blocks=9), 1)
    for seen in (True, False):
        coverage = diagonal(one_step, "coverage_0.9", seen)
        assert len(coverage) == 5 and np.all(np.abs(coverage - 0.9) <= 0.015), coverage
        width = diagonal(one_step, "interval_width_0.9", seen).drop("all") / (Z90_WIDTH * sigma)
        assert np.all(np.abs(width - 1) <= 0.05), width
    assert {"coverage_0.9"} <= set(results.loc[results["horizon"] == 2, "metric"])


def test_too_few_rollout_windows_to_calibrate_are_refused_before_anything_runs(tmp_path):
    """Synthetic participant 1, 2 blocks: a window every 200 rows leaves fewer than 9 in
    half a held-out fold."""
    raw = {
        "dataset": {"name": "synthetic", "params": {"participants": 1, "blocks": 2}},
        "tasks": ["H"],
        "algorithms": ["truth"],
        "intervals": [0.9],
        "prediction": ["rollout"],
        "rollout_stride": 200,
    }
    with pytest.raises(ConfigError, match=r"field 'intervals': level 0.9 of the rollouts needs"):
        study(tmp_path, raw, registry=TruthRegistry())
    assert not (tmp_path / "out").exists()
