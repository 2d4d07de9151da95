"""Selections: seeded subsample and the averaged-trials interpretation, by hand."""

from __future__ import annotations

import numpy as np
import pytest

from exogen.samples import Samples, averaged_trials, subsample, trial_curves


def ramp(n: int) -> Samples:
    X = np.column_stack([np.arange(n, dtype=float), np.arange(n, dtype=float) ** 2])
    return Samples(
        X=X,
        Y=X[:, :1] * 10,
        input_names=("a", "b"),
        output_names=("y",),
        segment=np.zeros(n, dtype=int),
        row=np.arange(n),
        participant=1,
        task="H",
    )


def test_trials_are_consecutive_equal_cuts_resampled():
    # 9 samples, 2 trials of 4 (the 9th is dropped), resampled onto 3 points
    X, Y = trial_curves(ramp(9), n_trials=2, length=3)
    assert X.shape == (2, 3, 2) and Y.shape == (2, 3, 1)
    np.testing.assert_allclose(X[0, :, 0], [0.0, 1.5, 3.0])  # trial 0 = rows 0..3
    np.testing.assert_allclose(X[1, :, 0], [4.0, 5.5, 7.0])  # trial 1 = rows 4..7
    np.testing.assert_allclose(X[1, :, 1], [16.0, (25 + 36) / 2, 49.0])


def test_averaged_trials_is_the_pointwise_mean():
    averaged = averaged_trials(ramp(9), n_trials=2, length=3)
    np.testing.assert_allclose(averaged.X[:, 0], [2.0, 3.5, 5.0])
    np.testing.assert_allclose(averaged.Y[:, 0], [20.0, 35.0, 50.0])
    assert len(averaged) == 3 and "our interpretation" in averaged.notes[-1]


def test_too_few_samples_for_trials():
    with pytest.raises(ValueError, match="too few"):
        trial_curves(ramp(5), n_trials=4, length=10)


def test_subsample_is_seeded_and_in_time_order():
    samples = ramp(100)
    a, b = subsample(samples, 10, seed=3), subsample(samples, 10, seed=3)
    np.testing.assert_array_equal(a.row, b.row)
    assert (np.diff(a.row) > 0).all() and len(a) == 10
    assert not np.array_equal(a.row, subsample(samples, 10, seed=4).row)
    assert subsample(samples, 1000, seed=0) is samples


def test_paper_selection_on_real_task(pearl):
    from exogen.samples import build_samples

    averaged = averaged_trials(build_samples(pearl.load_task(1, "H")))
    assert averaged.X.shape == (250, 12) and averaged.Y.shape == (250, 4)
    assert np.isfinite(averaged.X).all()
