"""Bootstrap intervals: coverage on simulations with a known mean, the resampling scheme
checked draw by draw, the headline and skill intervals, and the config's bad values."""

from __future__ import annotations

import re

import numpy as np
import pandas as pd
import pytest
import yaml
from scipy import stats
from typer.testing import CliRunner

from exogen.analysis.forecast import INTERVAL_COLUMNS, SKILL_TABLE_COLUMNS, skill_table
from exogen.analysis.scores import headline_scores
from exogen.analysis.summary import build_summary, summary_lines
from exogen.analysis.uncertainty import (
    Resampling,
    cell_bootstrap,
    participant_averaged_mean,
    percentile_interval,
    pooled_mean,
    pooled_median,
)
from exogen.cli.main import app
from exogen.config.study import build_config
from exogen.errors import ConfigError
from tests.analysis.forecast_skills import skill_results
from tests.analysis.synthetic_study import ALGORITHMS, NEGATIVE_CELL, results_table

KEYS = ["home_task", "test_task"]


def observations(values: np.ndarray, home: str = "A", test: str = "A") -> pd.DataFrame:
    """(participants, folds) scores of one cell as observation rows."""
    participant, fold = np.indices(values.shape)
    return pd.DataFrame(
        {
            "participant": participant.ravel(),
            "fold": fold.ravel(),
            "home_task": home,
            "test_task": test,
            "value": values.ravel(),
        }
    )


def test_hierarchical_intervals_cover_the_known_mean_in_about_the_nominal_share():
    """200 simulated studies of 20 participants (a person effect, sd 1) x 5 folds (noise,
    sd 0.5) around a known mean 2: the 95% interval must cover 2 in a share inside the
    99% binomial band of 200 trials at 0.95 (about 0.91-0.99)."""
    rng = np.random.default_rng(17)
    simulations, truth = 200, 2.0
    covered = 0
    for run in range(simulations):
        person = rng.normal(0.0, 1.0, size=(20, 1))
        values = truth + person + rng.normal(0.0, 0.5, size=(20, 5))
        boot = cell_bootstrap(observations(values), KEYS, ["home_task"], Resampling(400, seed=run))
        interval = boot.interval(participant_averaged_mean)
        covered += interval.low <= truth <= interval.high
    low, high = stats.binom.interval(0.99, simulations, 0.95)
    assert low <= covered <= high, covered


def test_fold_resampling_of_one_participant_has_the_plug_in_standard_error():
    """One participant, folds only: the bootstrap mean has variance sigma_hat^2 / n, with
    sigma_hat^2 the mean squared deviation of the n fold scores (the plug-in variance)."""
    scores = np.array([[1.0, 4.0, 2.0, 8.0, 5.0]])
    boot = cell_bootstrap(
        observations(scores), KEYS, ["home_task"], Resampling(20000, scheme="folds")
    )
    replicates = participant_averaged_mean(boot.draws)
    expected = np.sqrt(np.mean((scores - scores.mean()) ** 2) / scores.size)  # sqrt(5.2 / 5)
    assert replicates.std() == pytest.approx(expected, rel=0.03)
    assert replicates.mean() == pytest.approx(4.0, abs=0.03)


def test_a_participant_drawn_twice_counts_twice():
    """Participants only, two people scoring 0 and 10 on every fold: a resample's mean is
    0, 5 or 10 with probabilities 1/4, 1/2, 1/4."""
    scores = np.array([[0.0] * 5, [10.0] * 5])
    boot = cell_bootstrap(
        observations(scores), KEYS, ["home_task"], Resampling(8000, scheme="participants")
    )
    replicates = participant_averaged_mean(boot.draws)
    shares = [np.mean(replicates == value) for value in (0.0, 5.0, 10.0)]
    assert shares == pytest.approx([0.25, 0.5, 0.25], abs=0.02)


def test_a_drawn_fold_counts_in_every_cell_of_its_group_and_groups_draw_apart():
    """Home task A's fold models score k on A and k + 100 on B: every resample keeps the
    gap at exactly 100; home task B's folds are drawn independently of A's."""
    folds = np.arange(5.0)[None, :]
    table = pd.concat(
        [
            observations(folds, "A", "A"),
            observations(folds + 100, "A", "B"),
            observations(folds, "B", "B"),
        ]
    )
    boot = cell_bootstrap(table, KEYS, ["home_task"], Resampling(3000, scheme="folds"))
    cells = list(boot.cells.itertuples(index=False, name=None))
    aa, ab, bb = (boot.draws[:, 0, cells.index(c)] for c in [("A", "A"), ("A", "B"), ("B", "B")])
    np.testing.assert_allclose(ab - aa, 100.0)
    assert abs(np.corrcoef(aa, bb)[0, 1]) < 0.06  # independent: |r| ~ 1/sqrt(3000) = 0.018
    assert boot.point[0].tolist() == [2.0, 102.0, 2.0]


def test_the_same_seed_draws_the_same_resamples_and_another_seed_others():
    values = np.random.default_rng(3).normal(size=(6, 5))
    first, again, other = (
        cell_bootstrap(observations(values), KEYS, ["home_task"], Resampling(200, seed=seed))
        for seed in (5, 5, 6)
    )
    np.testing.assert_array_equal(first.draws, again.draws)
    assert not np.array_equal(first.draws, other.draws)


def test_one_resample_gives_an_interval_of_that_resample():
    values = np.arange(10.0).reshape(2, 5)
    boot = cell_bootstrap(observations(values), KEYS, ["home_task"], Resampling(1))
    interval = boot.interval(pooled_median)
    assert interval.estimate == 4.5
    assert interval.low == interval.high == pooled_median(boot.draws)[0]


@pytest.fixture(scope="module")
def results() -> pd.DataFrame:
    return results_table()


def test_headline_intervals_leave_the_scores_unchanged_and_pair_the_algorithms(results):
    """The synthetic study adds participant offsets (-3, 0, 3) and fold offsets (-2..2)
    to a known matrix; its diagonal is 95 for every algorithm. On shared resamples every
    algorithm's within-task interval is the same, and, since each home task's off-diagonal
    cells share its folds, the cross-task interval is the within-task one shifted by the
    known gap (cross 90 - 8a - 2 * mean home index = 85 - 8a), except for GPR's outlier."""
    plain = headline_scores(results)
    scores = headline_scores(results, Resampling(500))
    pd.testing.assert_frame_equal(scores[plain.columns], plain)
    within = scores[["within_task_r2_low", "within_task_r2_high"]].to_numpy()
    np.testing.assert_allclose(within, np.broadcast_to(within[0], within.shape))
    assert within[0, 0] < 95.0 < within[0, 1] and within[0, 1] - within[0, 0] > 1.0
    for a, row in enumerate(scores.itertuples()):
        if row.algorithm == NEGATIVE_CELL[0]:
            continue
        gap = 95.0 - (85.0 - 8.0 * ALGORITHMS.index(row.algorithm))
        assert row.cross_task_r2_low == pytest.approx(row.within_task_r2_low - gap)
        assert row.cross_task_r2_high == pytest.approx(row.within_task_r2_high - gap)
        low, high = row.cross_task_median_r2_low, row.cross_task_median_r2_high
        assert low <= row.cross_task_median_r2 <= high, a


def test_skill_intervals_surround_the_skill_table_and_keep_its_columns():
    table = skill_results()
    plain = skill_table(table)
    with_intervals = skill_table(table, Resampling(300))
    assert list(with_intervals.columns) == [*SKILL_TABLE_COLUMNS, *INTERVAL_COLUMNS]
    pd.testing.assert_frame_equal(with_intervals[SKILL_TABLE_COLUMNS], plain)
    for name in ("within_mean", "within_median", "cross_mean", "cross_median"):
        inside = (with_intervals[f"{name}_low"] <= with_intervals[name] + 1e-12) & (
            with_intervals[name] <= with_intervals[f"{name}_high"] + 1e-12
        )
        assert inside.all(), name
    empty = skill_table(table[~table["metric"].str.startswith("skill")], Resampling())
    assert empty.empty and list(empty.columns) == [*SKILL_TABLE_COLUMNS, *INTERVAL_COLUMNS]


def test_pooled_statistics_count_every_participant_cell():
    draws = np.array([[[1.0, 2.0], [3.0, np.nan]]])  # 1 resample, 2 participants, 2 cells
    assert pooled_mean(draws)[0] == 2.0
    assert pooled_median(draws)[0] == 2.0
    assert participant_averaged_mean(draws)[0] == pytest.approx((2.0 + 2.0) / 2)


def test_the_summary_gains_intervals_and_keeps_every_key(results):
    common = {
        "results": results,
        "label": "x",
        "choices": {},
        "restrictions": [],
        "tuning": pd.DataFrame(),
        "not_requested": [],
        "warnings": {},
        "quality": {"counts": {"error": 0, "warning": 0, "info": 0}, "path": "q"},
        "unscaled": [],
        "paths": {},
        "units": {"computed": 1, "reused": 0},
        "wall_seconds": 1.0,
    }
    plain = build_summary(**common)
    summary = build_summary(**common, resampling=Resampling(100, seed=4))
    assert set(plain) | {"statistics"} == set(summary)
    assert set(plain["algorithms"][0]) < set(summary["algorithms"][0])
    assert summary["statistics"]["bootstrap"] == 100 and summary["statistics"]["seed"] == 4
    lines = summary_lines(summary)
    assert any(line.startswith("Intervals: 95% percentile bootstrap") for line in lines)
    assert summary["rank_test"]["blocks"] == 90
    assert any(line.startswith("Mean ranks over 90 cross-task cells (r2") for line in lines)
    knn = next(line for line in lines if line.startswith("R² % of knn"))
    assert "within-task 95.00 [" in knn and "cross-task mean 77.00 [" in knn


@pytest.mark.parametrize("value", [0, -3, 1.5, "many"])
def test_a_bootstrap_count_below_one_is_a_one_line_config_error(value):
    with pytest.raises(ConfigError, match=re.escape("field 'statistics.bootstrap'")):
        build_config({"statistics": {"bootstrap": value}})


def test_config_statistics_defaults_and_the_study_seed():
    config = build_config({"seed": 7, "statistics": {"bootstrap": 50}})
    assert Resampling.of(config) == Resampling(50, 0.95, "participants_then_folds", 7)
    with pytest.raises(ConfigError, match=re.escape("field 'statistics.confidence'")):
        build_config({"statistics": {"confidence": 1.0}})


def test_cli_refuses_a_bootstrap_count_of_zero_before_writing_anything(tmp_path):
    config = tmp_path / "study.yaml"
    config.write_text(yaml.safe_dump({"statistics": {"bootstrap": 0}}))
    out = tmp_path / "out"
    result = CliRunner().invoke(app, ["study", "--config", str(config), "--out", str(out)])
    assert result.exit_code == 2
    assert "field 'statistics.bootstrap'" in result.output and "Traceback" not in result.output
    assert len(result.output.strip().splitlines()) == 1
    assert not out.exists()


def test_the_interval_is_made_of_order_statistics_and_keeps_infinities():
    """Of 1..1000 the central 95% runs from the 25th to the 975th value (the smallest
    values with at least 2.5% and 97.5% of the resamples at or below them);
    a minus-infinite resample stays one; NaN resamples are left out."""
    values = np.arange(1.0, 1001.0)
    assert percentile_interval(values, 0.95) == (25.0, 975.0)
    with_infinity = np.concatenate([[-np.inf] * 30, values[30:]])
    assert percentile_interval(with_infinity, 0.95)[0] == -np.inf
    assert percentile_interval(np.concatenate([values, [np.nan] * 5]), 0.95) == (25.0, 975.0)
    assert np.isnan(percentile_interval(np.array([np.nan]), 0.95)).all()
