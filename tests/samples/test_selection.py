"""Selections: seeded subsample and the averaged-trials interpretation, by hand."""

from __future__ import annotations

import numpy as np
import pandas as pd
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


def hand_averaged_trials(values: np.ndarray, n_trials: int, length: int) -> np.ndarray:
    """Cut ``values`` (1-d, time order) into equal consecutive trials, interpolate each over
    [0, 1] onto ``length`` points with numpy.interp, and average them: the paper's selection
    done by hand, one column at a time."""
    per_trial = len(values) // n_trials
    own_time, grid = np.linspace(0.0, 1.0, per_trial), np.linspace(0.0, 1.0, length)
    trials = [values[k * per_trial : (k + 1) * per_trial] for k in range(n_trials)]
    return np.mean([np.interp(grid, own_time, trial) for trial in trials], axis=0)


def test_paper_selection_on_real_task(pearl, pearl_root):
    from exogen.samples import build_samples

    averaged = averaged_trials(build_samples(pearl.load_task(1, "LR")))  # two recordings
    assert averaged.X.shape == (250, 12) and averaged.Y.shape == (250, 4)

    # The same from the raw file with plain pandas: a sample is a row whose next row lies in
    # the same recording (no NaN delta there) and the same threshold block; its input is the
    # elbow angle psi_gyro_E, its target the angle's forward difference.
    raw = pd.read_csv(pearl_root / "participant1/Processed_data_LR.csv", index_col=0)
    angle = raw["psi_gyro_E"].to_numpy()
    thresholds = raw[["Bi_cl_E_T", "Tr_op_E_T", "Cl_cl_E_T", "Op_op_E_T"]].to_numpy()
    starts = raw[["del_psi_gyro_E", "del_gyro_z_deg_E"]].isna().all(axis=1).to_numpy()
    same_block = (thresholds[1:] == thresholds[:-1]).all(axis=1) & ~starts[1:]
    rows = np.flatnonzero(same_block)
    elbow = averaged.input_names.index("elbow_angle")
    delta = averaged.output_names.index("elbow_angle_delta")
    np.testing.assert_allclose(
        averaged.X[:, elbow], hand_averaged_trials(angle[rows], 4, 250), rtol=0, atol=1e-12
    )
    np.testing.assert_allclose(
        averaged.Y[:, delta],
        hand_averaged_trials(angle[rows + 1] - angle[rows], 4, 250),
        rtol=0,
        atol=1e-12,
    )
