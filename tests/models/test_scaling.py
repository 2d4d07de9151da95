"""GuardedStandardScaler: standardize, but only centre near-constant training columns."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from sklearn.preprocessing import StandardScaler

from exogen.models import GuardedStandardScaler
from exogen.samples import build_samples

RNG = np.random.default_rng(0)
# Column stds 10, 1, 0.2 and 0 (a constant 7).
X = np.column_stack(
    [RNG.normal(5, 10, 500), RNG.normal(-3, 1, 500), RNG.normal(2, 0.2, 500), np.full(500, 7.0)]
)


def test_columns_below_min_std_are_centred_only():
    scaler = GuardedStandardScaler(min_std=0.5).fit(X)
    Z = scaler.transform(X)
    np.testing.assert_allclose(Z.mean(axis=0), 0, atol=1e-12)
    np.testing.assert_allclose(Z.std(axis=0), [1, 1, X[:, 2].std(), 0], rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(scaler.unscaled_columns_, [2, 3])
    np.testing.assert_allclose(scaler.inverse_transform(Z), X, rtol=1e-12)
    assert not hasattr(scaler, "unscaled_feature_names_")


def test_min_std_zero_is_a_standard_scaler():
    ours = GuardedStandardScaler(min_std=0.0).fit(X)
    np.testing.assert_allclose(ours.transform(X), StandardScaler().fit_transform(X), atol=1e-12)
    np.testing.assert_array_equal(ours.unscaled_columns_, [3])


def test_names_of_unscaled_columns_when_fitted_on_a_frame():
    frame = pd.DataFrame(X, columns=["a", "b", "c", "d"])
    scaler = GuardedStandardScaler().fit(frame)
    assert list(scaler.unscaled_feature_names_) == ["c", "d"]
    assert list(scaler.get_feature_names_out()) == ["a", "b", "c", "d"]
    assert not hasattr(scaler.fit(X), "unscaled_feature_names_")  # refit without names


def test_negative_min_std_is_rejected():
    with pytest.raises(ValueError, match="min_std must be a finite number >= 0"):
        GuardedStandardScaler(min_std=-1).fit(X)


def test_participant_3_near_constant_biceps_effort(pearl):
    # Participant 3's biceps effort barely moves in the pushing task (std about 0.01) and
    # varies over the whole range in the horizontal task. A plain StandardScaler fitted on
    # P puts H's rows thousands of standard deviations away; the guard keeps them within
    # the effort range (0..100) of the training mean.
    home = build_samples(pearl.load_task(3, "P"))
    other = build_samples(pearl.load_task(3, "H"))
    column = home.input_names.index("biceps_effort")
    assert home.X[:, column].std() < 0.1 < 10 < other.X[:, column].std()

    guarded = GuardedStandardScaler().fit(pd.DataFrame(home.X, columns=home.input_names))
    assert list(guarded.unscaled_feature_names_) == ["biceps_effort"]
    plain = GuardedStandardScaler(min_std=0.0).fit(home.X)
    assert np.abs(plain.transform(other.X)[:, column]).max() > 1000
    other_frame = pd.DataFrame(other.X, columns=other.input_names)
    assert np.abs(guarded.transform(other_frame)[:, column]).max() <= 100


def test_a_floor_per_column_decides_each_column_alone():
    rng = np.random.default_rng(3)
    small = np.column_stack([rng.normal(0, 0.1, 200), rng.normal(0, 0.1, 200)])
    scaler = GuardedStandardScaler(column_min_std=(0.5, 0.025)).fit(small)
    assert scaler.unscaled_columns_.tolist() == [0]  # 0.1 < 0.5, but 0.1 >= 0.025
    np.testing.assert_allclose(scaler.scale_[1], small[:, 1].std())
    with pytest.raises(ValueError, match="2 values for 3 columns"):
        GuardedStandardScaler(column_min_std=(0.5, 0.5)).fit(np.ones((4, 3)))
