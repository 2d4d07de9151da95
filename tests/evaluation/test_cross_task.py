"""Intervals calibrated across tasks (``exogen.evaluation.cross_task``) against answers
derived independently: hand-computed weighted ranks, the split-conformal rank they
reduce to, tasks drawn from one known distribution of tasks (coverage of tasks never
seen must be the level, within the replicates' sampling error), and heteroscedastic
noise of a known scale (the learned width must follow it)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import norm
from sklearn.linear_model import LinearRegression
from sklearn.metrics import roc_auc_score

from exogen.evaluation.conformal import conformal_quantile
from exogen.evaluation.cross_task import (
    CrossCalibration,
    CrossTask,
    DifficultyFlag,
    difficulty_auroc,
    equal_weight_quantile,
    guard_quantile,
)

#: z_0.95: the half-width of a central 90% interval of N(0, 1)
Z90 = norm.ppf(0.95)


def test_equal_groups_give_the_split_conformal_rank():
    """Groups of one size weigh every sample alike: the rank ceil((n + 1) * level)."""
    rng = np.random.default_rng(0)
    scores = rng.exponential(size=(120, 3))
    groups = np.repeat(np.arange(4), 30)
    for level in (0.5, 0.8, 0.9):
        np.testing.assert_array_equal(
            equal_weight_quantile(scores, groups, level), conformal_quantile(scores, level)
        )


def test_a_small_group_weighs_as_much_as_a_large_one():
    """By hand: A = {1, 2} weighs 1/4 a sample, B = {3..10} 1/16; at 0.5 the target is
    0.5 * 11 / 10 = 0.55, reached at 3 (0.25 + 0.25 + 1/16); unweighted, rank 6."""
    scores = np.arange(1.0, 11.0)
    groups = np.array([0, 0] + [1] * 8)
    assert equal_weight_quantile(scores, groups, 0.5)[0] == 3.0
    assert conformal_quantile(scores, 0.5)[0] == 6.0


def test_the_guard_is_the_largest_of_the_groups_own_quantiles():
    """By hand: 1..9 at 0.9 -> the 9th, 9; 10..28 (19 scores) -> the 18th, 27."""
    scores = np.concatenate([np.arange(1.0, 10.0), np.arange(10.0, 29.0)])
    groups = np.array([0] * 9 + [1] * 19)
    assert guard_quantile(scores, groups, 0.9)[0] == 27.0


def test_the_difficulty_auroc_ranks_the_rows_above_the_ninetieth_percentile():
    """Residuals 1..20: the 90th percentile is 18.1, so rows 19 and 20 are large; a
    score equal to the residual ranks them first (1), its negative last (0)."""
    residuals = np.arange(1.0, 21.0)[:, None]
    assert difficulty_auroc(residuals, residuals) == [1.0]
    assert difficulty_auroc(-residuals, -residuals) == [0.0]
    assert np.isnan(difficulty_auroc(np.ones((5, 1)), np.ones((5, 1)))[0])


def _task(rng: np.random.Generator) -> tuple[np.ndarray, float]:
    """One task of the known distribution: y = a . x + b + N(0, 0.3^2), its slope a
    ~ N((1, -1), 0.3^2 I) and offset b ~ N(0, 0.3^2) drawn per task."""
    return rng.normal([1.0, -1.0], 0.3), rng.normal(0.0, 0.3)


def _rows(rng: np.random.Generator, task: tuple[np.ndarray, float], n: int = 200):
    (a, b), X = task, rng.normal(size=(n, 2))
    return X, (X @ a + b + 0.3 * rng.standard_normal(n))[:, None]


def _fit(sets) -> LinearRegression:
    X, y = (np.concatenate(parts) for parts in zip(*sets, strict=True))
    return LinearRegression().fit(X, y)


def _replicate(seed: int, m: int = 8) -> tuple[float, float]:
    """One draw of m training tasks: the mean coverage over 20 new tasks of the 90%
    intervals calibrated across the training tasks (each task's residuals of the model
    fitted on the others, the definition) and of those calibrated within them (on fresh
    rows of the training tasks)."""
    rng = np.random.default_rng([7, seed])
    tasks = [_task(rng) for _ in range(m)]
    training = [_rows(rng, task) for task in tasks]
    model = _fit(training)
    inner = []
    for i, (X, y) in enumerate(training):
        without = _fit([rows for j, rows in enumerate(training) if j != i])
        inner.append((X, y - without.predict(X)))
    cross = CrossCalibration.of(inner, [0.9], CrossTask(), seed=0).multipliers["0.9"]
    fresh = [_rows(rng, task) for task in tasks]
    within = conformal_quantile(
        np.concatenate([np.abs(y - model.predict(X)) for X, y in fresh]), 0.9
    )
    errors = [np.abs(y - model.predict(X)) for X, y in (_rows(rng, _task(rng)) for _ in range(20))]
    return (
        float(np.mean([np.mean(e <= cross) for e in errors])),
        float(np.mean([np.mean(e <= within) for e in errors])),
    )


def test_cross_task_intervals_cover_new_tasks_at_the_level():
    """200 replicates of 8 training tasks from one distribution of tasks, each measured
    on 20 new tasks: the mean coverage is 0.9 within 3 standard errors of the
    replicates' spread (rows and tasks drawn); the within-task calibration, blind to how
    tasks differ, misses by more than 5 of its standard errors (the check can fail)."""
    coverage = np.array([_replicate(seed) for seed in range(200)])
    mean, error = coverage.mean(axis=0), coverage.std(axis=0, ddof=1) / np.sqrt(len(coverage))
    assert abs(mean[0] - 0.9) <= 3 * error[0], (mean, error)
    assert mean[1] < 0.9 - 5 * error[1], (mean, error)


def _scale(X: np.ndarray) -> np.ndarray:
    """The known noise scale: 0.1 at x1 = -1, rising linearly to 0.5 at x1 = 1."""
    return 0.1 + 0.2 * (X[:, 1] + 1)


def _noise(rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray]:
    X = rng.uniform(-1, 1, size=(n, 3))
    return X, (_scale(X) * rng.standard_normal(n))[:, None]


@pytest.fixture(scope="module")
def learned():
    """Six members of 2000 residuals of an exact model (residual = noise) calibrate a
    learned scale; 30000 fresh rows measure it."""
    rng = np.random.default_rng(12)
    calibration = CrossCalibration.of(
        [_noise(rng, 2000) for _ in range(6)], [0.9], CrossTask("learned"), seed=0
    )
    X, residuals = _noise(rng, 30_000)
    return calibration, X, residuals


def test_the_learned_width_follows_the_known_scale(learned):
    """The half-width q * sigma(x) against the exact z_0.95 * s(x): correlation above
    0.98 and mean ratio 1 within 3% (the quantile of 12000 scores is off by about 0.8%
    per standard error; the booster's steps add the rest)."""
    calibration, X, _ = learned
    half = calibration.multipliers["0.9"][0] * calibration.scale(X, 1)[:, 0]
    exact = Z90 * _scale(X)
    assert np.corrcoef(half, exact)[0, 1] > 0.98
    assert abs(half.mean() / exact.mean() - 1) <= 0.03


def test_the_learned_width_covers_every_noise_level_alike(learned):
    """Coverage in each third of the known scale is 0.9 within 3 binomial standard errors
    (10000 rows a third, 12000 calibrating); a constant width over-covers the quiet third
    and under-covers the noisy one by far more."""
    calibration, X, residuals = learned
    scale = calibration.scale(X, 1)
    inside = (np.abs(residuals) <= calibration.multipliers["0.9"] * scale)[:, 0]
    constant = CrossCalibration.of(
        [(X[:12_000], residuals[:12_000])], [0.9], CrossTask(), seed=0
    ).multipliers["0.9"]
    tolerance = 3 * np.sqrt(0.09 / 10_000 + 0.09 / 12_000)
    thirds = np.array_split(np.argsort(_scale(X)), 3)
    for rows in thirds:
        assert abs(inside[rows].mean() - 0.9) <= tolerance
    plain = (np.abs(residuals) <= constant)[:, 0]
    assert plain[thirds[0]].mean() > 0.9 + 5 * tolerance
    assert plain[thirds[2]].mean() < 0.9 - 5 * tolerance


def test_the_learned_difficulty_ranks_large_errors_as_the_known_scale_does(learned):
    """The AUROC of sigma(x) for the large errors is that of the exact scale within 0.02
    (the AUROC of 3000 large rows among 30000 has a standard error near 0.005)."""
    calibration, X, residuals = learned
    large = np.abs(residuals[:, 0]) > np.quantile(np.abs(residuals[:, 0]), 0.9)
    exact = roc_auc_score(large, _scale(X))
    ours = difficulty_auroc(calibration.scale(X, 1), residuals)[0]
    assert exact > 0.7
    assert abs(ours - exact) <= 0.02


@pytest.mark.parametrize("level", [0.7, 0.9])
def test_the_difficulty_flag_fires_at_its_level_on_rows_like_the_members(level):
    """Fresh rows of the members' distribution are flagged with probability 1 - level,
    within 4 binomial standard errors of the 30000 fresh and 12000 calibrating rows; the
    flagged rows' known scale is above the unflagged ones' at every flagged row's rank."""
    rng = np.random.default_rng(5)
    members = [_noise(rng, 2000) for _ in range(6)]
    calibration, sigma, groups = CrossCalibration.fitted(members, [0.9], CrossTask("learned"), 0)
    X, _ = _noise(rng, 30_000)
    flag = DifficultyFlag.of(sigma, groups, level)
    flagged = flag.scores(calibration.scale(X, 1)) > flag.threshold
    spread = level * (1 - level)
    assert abs(flagged.mean() - (1 - level)) <= 4 * np.sqrt(spread / 30_000 + spread / 12_000)
    assert np.median(_scale(X)[flagged]) > np.quantile(_scale(X), level)


def test_the_difficulty_score_weighs_outputs_in_different_units_alike():
    """By hand: references 1 and 100 (the medians), rows (2, 100) and (1, 300) score
    (2 + 1) / 2 = 1.5 and (1 + 3) / 2 = 2."""
    sigma = np.array([[1.0, 100.0], [1.0, 100.0], [3.0, 50.0]])
    flag = DifficultyFlag.of(sigma, np.array([0, 1, 2]), 0.5)
    np.testing.assert_array_equal(flag.reference, [1.0, 100.0])
    np.testing.assert_allclose(flag.scores(np.array([[2.0, 100.0], [1.0, 300.0]])), [1.5, 2.0])
