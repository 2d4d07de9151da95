"""Model parameters are checked against what each estimator declares it accepts, before
any fit: the declarations match the estimators, the study's own defaults and grids pass,
and a value outside is a one-line ConfigError naming the field."""

from __future__ import annotations

import numpy as np
import pytest
from sklearn.linear_model import Ridge

from exogen.config.model_params import check_model_params, declared_constraints
from exogen.errors import ConfigError
from exogen.models import registry
from exogen.models.knn import WeightedKNNRegressor
from exogen.models.lwpr import LWPR
from exogen.models.references import SameStepRegressor, ZeroDeltaRegressor
from exogen.models.scalable import NystroemSVR, SparseGPR
from exogen.models.svr import MultiOutputKernelSVR
from tests.evaluation.study_fakes import SPECS


@pytest.mark.parametrize(
    "estimator",
    [
        LWPR,
        WeightedKNNRegressor,
        MultiOutputKernelSVR,
        SameStepRegressor,
        ZeroDeltaRegressor,
        NystroemSVR,
        SparseGPR,
    ],
)
def test_our_estimators_declare_exactly_their_parameters(estimator):
    assert set(estimator._parameter_constraints) == set(estimator().get_params(deep=False))


@pytest.mark.parametrize("name", registry.model_names())
def test_every_registered_default_and_tuning_candidate_is_valid(name):
    spec = registry.get_spec(name)
    model = registry.build_model(name)[-1]
    declared = declared_constraints(spec, model)
    # every parameter a config may set is declared (zero_delta has none)
    assert set(declared) == set(model.get_params(deep=False)) or name == "xgboost"
    assert set(declared) <= set(model.get_params(deep=False))
    check_model_params(name, spec, model, dict(spec.defaults), spec.tune_grid)


def test_xgboost_is_checked_with_the_ranges_its_spec_declares():
    spec = registry.get_spec("xgboost")
    model = registry.build_model("xgboost")[-1]
    assert not hasattr(type(model), "_parameter_constraints")
    assert declared_constraints(spec, model) is spec.constraints
    with pytest.raises(ConfigError, match=r"^field 'algorithms.xgboost.n_estimators': must be"):
        check_model_params("xgboost", spec, model, {"n_estimators": 0}, {})


@pytest.mark.parametrize(
    ("given", "valid"),
    [
        ({"shuffle": False}, True),  # a boolean parameter takes booleans
        ({"n_passes": True}, False),  # an int parameter does not
        ({"random_state": True}, False),
        ({"init_D": [[2.0, 0.0], [0.0, 3.0]]}, True),  # an array is valid for init_D
        ({"init_D": "wide"}, False),
        ({"norm_in": "std"}, True),
        ({"norm_in": "max"}, False),
        ({"cutoff": 1.0}, False),  # [0, 1): a cutoff of 1 would silence every field
    ],
)
def test_booleans_count_only_where_declared(given, valid):
    spec, model = registry.get_spec("lwpr"), LWPR()
    if valid:
        check_model_params("lwpr", spec, model, given, {})
        return
    with pytest.raises(ConfigError) as refused:
        check_model_params("lwpr", spec, model, given, {})
    (param,) = given
    assert str(refused.value).startswith(f"field 'algorithms.lwpr.{param}': must be")
    assert "\n" not in str(refused.value)


@pytest.mark.parametrize(
    "given",
    [{"w_gen": 1.0}, {"init_lambda": 0.0}, {"penalty": -1e-6}, {"kernel": "box"}],
)
def test_lwpr_declares_the_ranges_its_fit_enforces(given):
    spec, model = registry.get_spec("lwpr"), LWPR()
    with pytest.raises(ConfigError):
        check_model_params("lwpr", spec, model, given, {})
    with pytest.raises(ConfigError, match=f"LWPR parameter {next(iter(given))}"):
        LWPR(**given).fit(np.zeros((4, 2)), np.zeros(4))


def test_a_tuning_candidate_names_the_grid_field():
    spec, model = registry.get_spec("knn"), WeightedKNNRegressor()
    with pytest.raises(ConfigError) as refused:
        check_model_params("knn", spec, model, {}, {"n_neighbors": [1, 5, 0]})
    assert str(refused.value) == (
        "field 'tuning.grids.knn.n_neighbors': must be an int in the range [1, inf) (got 0)"
    )


def test_an_estimator_that_declares_nothing_is_left_to_its_fit():
    class Undeclared(Ridge):
        _parameter_constraints = None  # type: ignore[assignment]

    check_model_params("x", SPECS["ridge"], Undeclared(), {"alpha": -5}, {})
