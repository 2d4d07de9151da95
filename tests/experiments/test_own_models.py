"""One's own regressor, registered (``exogen.register_model``) and run in a study.

The answer is scikit-learn's: a toy ridge regression written here with numpy, registered
under a new name, must score in a study exactly as the built-in ridge (scikit-learn's
``Ridge``) with the same alpha, fold by fold, in this process and in loky workers."""

from __future__ import annotations

import numpy as np
import pytest
from sklearn.base import BaseEstimator, RegressorMixin

import exogen
from exogen.errors import ConfigError
from exogen.models.registry import unregister_model


class ToyRidge(RegressorMixin, BaseEstimator):
    """Ridge regression with an intercept, by its normal equations."""

    def __init__(self, alpha=1.0):
        self.alpha = alpha

    def fit(self, X, y):
        X, y = np.asarray(X, float), np.asarray(y, float)
        self.x_mean_, self.y_mean_ = X.mean(axis=0), y.mean(axis=0)
        Xc = X - self.x_mean_
        gram = Xc.T @ Xc + self.alpha * np.eye(X.shape[1])
        self.coef_ = np.linalg.solve(gram, Xc.T @ (y - self.y_mean_))
        return self

    def predict(self, X):
        return (np.asarray(X, float) - self.x_mean_) @ self.coef_ + self.y_mean_


@pytest.fixture
def toy():
    yield exogen.register_model(
        "toy_ridge", ToyRidge, defaults={"alpha": 1.0}, display_name="Toy ridge"
    )
    unregister_model("toy_ridge")


def small_study(tmp_path, n_jobs):
    config = exogen.build_config(
        {
            "dataset": {"name": "synthetic", "params": {"participants": 1, "blocks": 2}},
            "algorithms": {"ridge": {"alpha": 1.0}, "toy_ridge": {}},
            "tasks": ["H", "V"],
        }
    )
    options = exogen.RunOptions(
        out=str(tmp_path / "study"), n_jobs=n_jobs, unit_store=str(tmp_path / "units")
    )
    return exogen.run_study(config, options).results


@pytest.mark.parametrize("n_jobs", [1, 2])
def test_a_registered_model_scores_as_the_same_model_built_in(tmp_path, toy, n_jobs):
    results = small_study(tmp_path, n_jobs)
    keys = ["home_task", "fold", "test_task", "output", "metric"]
    ours = results[results["algorithm"] == "toy_ridge"].set_index(keys)["value"].sort_index()
    builtin = results[results["algorithm"] == "ridge"].set_index(keys)["value"].sort_index()
    r2 = ours.index.get_level_values("metric") == "r2"
    assert r2.sum() > 0 and ours.index.equals(builtin.index)
    np.testing.assert_allclose(ours[r2], builtin[r2], rtol=1e-9)


def test_a_registered_model_is_a_model_like_the_others(toy):
    assert "toy_ridge" in exogen.model_names()
    model = exogen.build_model("toy_ridge", {"alpha": 2.0})
    assert list(model.named_steps) == ["scale", "model"] and model[-1].alpha == 2.0
    unregister_model("toy_ridge")
    assert "toy_ridge" not in exogen.model_names()


def test_a_built_in_name_is_refused(toy):
    with pytest.raises(ConfigError, match="'knn' is a built-in model's"):
        exogen.register_model("knn", ToyRidge)


@pytest.mark.parametrize("name", ["Toy", "toy-ridge", "knn_res_same_step", ""])
def test_a_name_the_results_cannot_carry_is_refused(name):
    with pytest.raises(ConfigError, match="use lower case letters"):
        exogen.register_model(name, ToyRidge)


def test_a_grid_over_a_parameter_the_model_lacks_names_the_valid_ones():
    with pytest.raises(ConfigError, match=r"unknown parameter\(s\) beta; valid: alpha"):
        exogen.register_model("toy_ridge", ToyRidge, tune_grid={"beta": [1, 2]})
    assert "toy_ridge" not in exogen.model_names()
