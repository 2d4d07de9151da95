"""Residual models against systems whose answer is known without the code under test.

- A linear system ``y = X @ B + c`` exactly: a linear reference is exact, its residual is
  zero up to rounding, and a correction that can output 0 (KNN on zero targets, boosted
  trees on them) leaves the reference's prediction unchanged: the residual model predicts
  the truth ``X @ B + c``, computed here, to 1e-9.
- With the registry's ridge reference (alpha chosen by ``RidgeCV`` from the registry's
  grid), the residual is the shrinkage bias; a weighted KNN predicts a convex combination
  of its neighbours' targets, so the residual model stays within the largest training
  residual of the reference's own prediction.
- Constant velocity exact (``y = h * last_step``): the residual of ``same_step`` is zero,
  and the residual model extrapolates steps far outside the training range, which KNN
  alone cannot (it predicts at most the largest training target).
"""

from __future__ import annotations

import numpy as np
import pytest
from sklearn.base import clone
from sklearn.linear_model import Ridge
from sklearn.pipeline import make_pipeline
from xgboost import XGBRegressor

from exogen.models.knn import WeightedKNNRegressor
from exogen.models.recipe import ModelRecipe
from exogen.models.references import SameStepRegressor
from exogen.models.registry import MODELS, display_name
from exogen.models.residual import RESIDUAL_BASES, ResidualRegressor, residual_base
from exogen.models.scaling import GuardedStandardScaler

TOL = 1e-9
CORRECTIONS = {
    "knn": make_pipeline(GuardedStandardScaler(), WeightedKNNRegressor(n_neighbors=5)),
    "xgboost": XGBRegressor(n_estimators=20, n_jobs=1, random_state=0),
}


def linear_system(n: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """Inputs of very different scales, coefficients and the offset of y = X @ B + c."""
    rng = np.random.default_rng(seed)
    X = rng.normal(size=(n, 6)) * np.array([1, 10, 0.1, 5, 2, 50])
    B = rng.normal(size=(6, 3))
    return X, B, X @ B + 3.0, 3.0


@pytest.mark.parametrize("correction", sorted(CORRECTIONS))
def test_over_an_exact_linear_reference_the_correction_changes_nothing(correction):
    X, B, y, c = linear_system(400)
    exact = make_pipeline(GuardedStandardScaler(), Ridge(alpha=1e-10))
    model = ResidualRegressor(CORRECTIONS[correction], exact).fit(X, y)
    X_new, _, _, _ = linear_system(300, seed=1)
    np.testing.assert_allclose(model.predict(X_new), X_new @ B + c, rtol=0, atol=TOL)


def test_over_the_registry_ridge_a_knn_stays_within_its_largest_training_residual():
    X, _, y, _ = linear_system(600)
    ridge = residual_base("ridge").reference(horizon=1, column_min_std=None)
    model = ResidualRegressor(CORRECTIONS["knn"], ridge).fit(X, y)
    ridge = model.reference_
    assert ridge[-1].alpha_ == min(MODELS["ridge"].tune_grid["alpha"])  # no noise: least shrinkage
    largest = np.abs(y - ridge.predict(X)).max()
    assert 0 < largest < 1e-3 * np.abs(y).max()  # the shrinkage bias: ~zero, not zero
    X_new, _, _, _ = linear_system(300, seed=1)
    gap = np.abs(model.predict(X_new) - ridge.predict(X_new))
    assert gap.max() <= largest * (1 + 1e-12)


def constant_velocity(n: int, horizon: int, seed: int, scale: float = 1.0):
    """[last step | 5 unrelated inputs] and the change ``horizon`` steps ahead at constant
    velocity: ``horizon`` times the last step."""
    rng = np.random.default_rng(seed)
    last = rng.normal(size=(n, 4)) * scale
    inputs = rng.normal(size=(n, 5))
    return np.hstack([last, inputs]), horizon * last


def test_over_exact_constant_velocity_the_residual_model_extrapolates_it():
    X, y = constant_velocity(500, horizon=5, seed=0)
    knn = CORRECTIONS["knn"]
    model = residual_base("same_step").wrap(clone(knn), horizon=5).fit(X, y)
    X_far, y_far = constant_velocity(200, horizon=5, seed=1, scale=20.0)  # steps 20x larger
    np.testing.assert_allclose(model.predict(X_far), y_far, rtol=0, atol=TOL)
    alone = clone(knn).fit(X[:, 4:], y).predict(X_far[:, 4:])
    assert np.abs(alone).max() <= np.abs(y).max()  # KNN alone cannot extrapolate
    assert np.abs(y_far).max() > 10 * np.abs(y).max()


def test_the_correction_reads_the_columns_after_the_last_step():
    """The estimator is fitted on the inputs only: its ``n_features_in_`` says so, and a
    change of the last step moves the prediction by exactly ``horizon`` times it."""
    X, y = constant_velocity(100, horizon=3, seed=2)
    y = y + X[:, 4:5]  # a part constant velocity misses, read from the first input
    model = ResidualRegressor(Ridge(alpha=1e-12), SameStepRegressor(horizon=3), "outputs")
    model.fit(X, y)
    assert model.estimator_.n_features_in_ == 5 and model.reference_.n_features_in_ == 4
    moved = X.copy()
    moved[:, :4] += 1.0
    np.testing.assert_allclose(model.predict(moved) - model.predict(X), 3.0, rtol=0, atol=TOL)
    np.testing.assert_allclose(model.predict(X), y, rtol=0, atol=1e-8)


def test_reference_columns_must_leave_the_estimator_a_column():
    X, y = constant_velocity(20, horizon=1, seed=3)
    with pytest.raises(ValueError, match="leaves no column"):
        ResidualRegressor(Ridge(), SameStepRegressor(), "outputs").fit(X[:, :4], y)


def test_a_base_that_reads_the_last_step_gives_it_the_leading_columns():
    same_step, ridge = residual_base("same_step"), residual_base("ridge")
    assert same_step.wrap(Ridge(), 3).reference_columns == "outputs"
    assert same_step.wrap(Ridge(), 3).reference[-1].horizon == 3
    assert ridge.wrap(Ridge(), 3).reference_columns is None
    floors = (0.5, 0.025)
    assert ridge.reference(1, floors).named_steps["scale"].column_min_std == floors
    assert sorted(RESIDUAL_BASES) == ["ridge", "same_step"]


def test_an_unknown_base_is_refused_naming_the_valid_ones():
    with pytest.raises(KeyError, match="unknown residual base 'lasso'; valid: same_step, ridge"):
        residual_base("lasso")


def test_residual_models_are_named_with_their_reference():
    recipe = ModelRecipe(inputs=("elbow_angle",))
    assert recipe.result_name("xgboost") == "xgboost"
    residual = ModelRecipe(
        inputs=("elbow_angle",), reads_last_step=True, residual_of=residual_base("same_step")
    )
    assert residual.result_name("xgboost") == "xgboost_res_same_step"
    assert display_name("xgboost_res_same_step") == "XGBoost (residual of same_step)"
    assert display_name("knn_res_ridge") == "KNN (residual of Ridge)"
    assert display_name("svr_nystroem") == "SVR (Nystroem)"
    assert display_name("mine_res_other") == "mine_res_other"  # not registered: as it is
