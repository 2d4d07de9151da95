"""The naive references predict what they say, through the registry's pipelines."""

from __future__ import annotations

import numpy as np
import pytest

from exogen.models import build_model
from exogen.models.references import SameStepRegressor, ZeroDeltaRegressor


def test_zero_delta_predicts_no_change_of_any_output():
    rng = np.random.default_rng(0)
    X, Y = rng.normal(size=(50, 12)), rng.normal(size=(50, 4))
    model = build_model("zero_delta").fit(X, Y)
    np.testing.assert_array_equal(model.predict(X[:7]), np.zeros((7, 4)))


@pytest.mark.parametrize("horizon", [1, 5, 20])
def test_same_step_repeats_the_last_step_horizon_times(horizon):
    # a constant-velocity signal: x[t] = 3 + 0.4 t; the change h steps ahead is 0.4 h
    t = np.arange(100.0)
    x = 3 + 0.4 * t
    last_step = (x[1:-horizon] - x[: -horizon - 1])[:, None]
    ahead = (x[1 + horizon :] - x[1:-horizon])[:, None]
    model = build_model("same_step", {"horizon": horizon}).fit(last_step, ahead)
    np.testing.assert_allclose(model.predict(last_step), ahead, rtol=1e-12)
    assert "scale" not in model.named_steps  # the last step is read as it is


def test_same_step_needs_a_last_step_per_output():
    with pytest.raises(ValueError, match="last step of each of the 4 outputs"):
        SameStepRegressor().fit(np.zeros((5, 2)), np.zeros((5, 4)))


def test_single_output_shapes_follow_y():
    X, y = np.ones((6, 1)), np.arange(6.0)
    assert ZeroDeltaRegressor().fit(X, y).predict(X).shape == (6,)
    assert SameStepRegressor(horizon=2).fit(X, y).predict(X).tolist() == [2.0] * 6
