"""The registry: names, defaults, errors, LWPR's pending state, building and fitting."""

from __future__ import annotations

import importlib
import types

import numpy as np
import pytest
from sklearn.base import BaseEstimator, RegressorMixin
from sklearn.metrics import r2_score
from sklearn.model_selection import ParameterGrid
from threadpoolctl import threadpool_limits
from typer.testing import CliRunner

from exogen.cli import models_cmd
from exogen.cli.main import app
from exogen.errors import ConfigError, ExogenError, UnknownNameError
from exogen.models import (
    MODELS,
    GuardedStandardScaler,
    build_model,
    get_spec,
    model_names,
    paper_kernel,
    registry,
)
from exogen.samples import averaged_trials, build_samples

STUDY_ORDER = ("lwpr", "knn", "svr", "xgboost", "mlp", "gpr")


def _lwpr_module_exists() -> bool:
    try:
        importlib.import_module("exogen.models.lwpr")
    except ModuleNotFoundError as exc:
        if exc.name == "exogen.models.lwpr":
            return False
        raise
    return True


@pytest.fixture(autouse=True)
def _one_blas_thread():
    """Fits here are small: BLAS threads only contend (MLP fits run about 5x slower on 2
    shared cores with them)."""
    with threadpool_limits(1):
        yield


def test_names_in_the_studys_order():
    assert tuple(MODELS) == STUDY_ORDER == model_names()
    available = model_names(available_only=True)
    assert available == tuple(n for n in STUDY_ORDER if n != "lwpr" or _lwpr_module_exists())


def test_unknown_name_lists_the_valid_ones():
    with pytest.raises(UnknownNameError, match="unknown algorithm 'svm'; valid: lwpr, knn, svr"):
        get_spec("svm")
    with pytest.raises(UnknownNameError, match="valid: lwpr, knn, svr, xgboost, mlp, gpr"):
        build_model("svm")


def test_unknown_parameter_lists_the_valid_ones():
    with pytest.raises(ConfigError) as error:
        build_model("knn", {"k": 3, "n_neighbors": 3})
    message = str(error.value)
    assert "unknown parameter(s) 'k' for algorithm 'knn'" in message
    assert "valid: n_jobs, n_neighbors, weight_power" in message


def test_paper_settings_are_the_defaults():
    knn = build_model("knn")["model"]
    assert (knn.n_neighbors, knn.weight_power) == (5, 1.0)
    svr = build_model("svr")["model"]
    assert (svr.C, svr.epsilon, repr(svr.kernel)) == (1.0, 0.1, repr(paper_kernel()))
    mlp = build_model("mlp")["model"].get_params()
    assert (mlp["hidden_layer_sizes"], mlp["activation"], mlp["solver"], mlp["max_iter"]) == (
        (100,),
        "relu",
        "lbfgs",
        500,
    )
    gpr = build_model("gpr")["model"]
    assert repr(gpr.kernel) == repr(paper_kernel()) and gpr.optimizer == "fmin_l_bfgs_b"
    xgb = build_model("xgboost")["model"].get_params()
    assert xgb["n_estimators"] is None and xgb["max_depth"] is None  # library defaults


def test_pipeline_scales_on_the_training_data_only():
    model = build_model("knn", scaler_min_std=0.25)
    assert [name for name, _ in model.steps] == ["scale", "model"]
    assert isinstance(model["scale"], GuardedStandardScaler) and model["scale"].min_std == 0.25
    rng = np.random.default_rng(0)
    X_train, X_test = rng.normal(3, 2, size=(100, 12)), rng.normal(-5, 9, size=(50, 12))
    model.fit(X_train, rng.normal(size=(100, 4))).predict(X_test)
    np.testing.assert_allclose(model["scale"].mean_, X_train.mean(axis=0))


def test_params_threads_and_seed():
    knn = build_model("knn", {"n_neighbors": 3}, n_threads=2)["model"]
    assert (knn.n_neighbors, knn.n_jobs) == (3, 2)
    xgb = build_model("xgboost", n_threads=1, random_state=7)["model"]
    assert (xgb.n_jobs, xgb.random_state) == (1, 7)
    explicit = build_model("xgboost", {"n_jobs": 4, "random_state": 1}, random_state=7)["model"]
    assert (explicit.n_jobs, explicit.random_state) == (4, 1)
    assert build_model("mlp", random_state=3)["model"].random_state == 3


def test_builds_do_not_share_mutable_defaults():
    first, second = build_model("svr")["model"], build_model("svr")["model"]
    assert first.kernel is not second.kernel
    assert first.kernel is not MODELS["svr"].defaults["kernel"]


def test_lwpr_is_pending_or_builds_whichever_is_true():
    spec = get_spec("lwpr")
    assert spec.tune_grid == {"init_D": [0.1, 0.5, 2.0, 10.0, 25.0]}
    if not _lwpr_module_exists():
        assert not spec.available and spec.factory is None
        with pytest.raises(ExogenError, match="algorithm 'lwpr' is not available yet: "):
            build_model("lwpr")
        return
    from exogen.models.lwpr import LWPR

    assert spec.available and spec.factory is LWPR
    model = build_model("lwpr", {"init_D": 2.0}, random_state=0)
    assert isinstance(model["model"], LWPR) and model["model"].init_D == 2.0


class _FakeLWPR(RegressorMixin, BaseEstimator):
    def __init__(self, init_D=25.0, random_state=None):
        self.init_D = init_D
        self.random_state = random_state


def test_lwpr_spec_follows_the_module(monkeypatch):
    # Missing module -> pending; module present -> its class and its own defaults; a
    # missing dependency *inside* the module is a bug and must not look like "pending".
    def importer(outcome):
        def import_module(name):
            assert name == "exogen.models.lwpr"
            if isinstance(outcome, Exception):
                raise outcome
            return outcome

        return import_module

    missing = ModuleNotFoundError("no module", name="exogen.models.lwpr")
    monkeypatch.setattr(registry.importlib, "import_module", importer(missing))
    assert registry._lwpr_spec().pending_reason is not None

    module = types.SimpleNamespace(LWPR=_FakeLWPR)
    monkeypatch.setattr(registry.importlib, "import_module", importer(module))
    spec = registry._lwpr_spec()
    assert spec.factory is _FakeLWPR and spec.seed_param == "random_state"
    assert dict(spec.defaults) == {"init_D": 25.0, "random_state": None}

    broken = ModuleNotFoundError("no module named 'numbax'", name="numbax")
    monkeypatch.setattr(registry.importlib, "import_module", importer(broken))
    with pytest.raises(ModuleNotFoundError, match="numbax"):
        registry._lwpr_spec()


@pytest.fixture(scope="module")
def horizontal_task(pearl):
    """Participant 1, horizontal task, averaged trials: 250 samples of 12 -> 4."""
    return averaged_trials(build_samples(pearl.load_task(1, "H")))


@pytest.mark.parametrize("name", model_names(available_only=True))
def test_each_available_model_fits_real_samples(name, horizontal_task):
    X, Y = horizontal_task.X, horizontal_task.Y
    assert X.shape == (250, 12) and Y.shape == (250, 4)
    predicted = build_model(name, random_state=0).fit(X, Y).predict(X)
    assert predicted.shape == (250, 4) and np.isfinite(predicted).all()
    # A model with a tune grid is used at its best grid setting, not at its defaults: fit
    # each setting (LWPR at its default init_D = 25 predicts 0 for every sample here).
    candidates = list(ParameterGrid(dict(get_spec(name).tune_grid))) or [{}]
    best = max(
        r2_score(Y, build_model(name, params, random_state=0).fit(X, Y).predict(X))
        for params in candidates
    )
    # Measured in-sample R^2 (uniform over the 4 outputs): KNN 0.74, SVR 0.45, XGBoost and
    # MLP 1.00, GPR 0.54, LWPR 0.66 (init_D = 0.5); well above the mean's 0.
    assert best > 0.3


# With normalize_y the constant term is not needed and its value runs to the lower bound.
@pytest.mark.filterwarnings("ignore::sklearn.exceptions.ConvergenceWarning")
def test_gpr_returns_its_predictive_std_through_the_pipeline(horizontal_task):
    X, Y = horizontal_task.X, horizontal_task.Y
    model = build_model("gpr", random_state=0).fit(X[:200], Y[:200])
    mean, std = model.predict(X[200:], return_std=True)
    assert mean.shape == std.shape == (50, 4) and (std > 0).all()
    # Far from every training point the posterior is the prior: the mean is the training
    # mean (up to the fitted constant term's tiny share, c of about 1e-5 here) and the std
    # is sqrt(k(x, x)) = sqrt(c + 1 + noise) times each output's training std
    # (normalize_y), i.e. in the output's own units.
    far = X[200:] + 1e4
    far_mean, far_std = model.predict(far, return_std=True)
    kernel = model["model"].kernel_
    prior_std = np.sqrt(kernel.diag(model["scale"].transform(far)))[:, None]
    np.testing.assert_allclose(
        far_mean, np.broadcast_to(Y[:200].mean(axis=0), (50, 4)), atol=1e-3 * Y.std()
    )
    np.testing.assert_allclose(far_std, prior_std * Y[:200].std(axis=0), rtol=1e-6)
    assert (std < far_std).all()


def test_cli_lists_every_name_with_defaults(monkeypatch):
    monkeypatch.setattr(models_cmd.console, "width", 200)
    result = CliRunner().invoke(app, ["models"])
    assert result.exit_code == 0, result.output
    for name in STUDY_ORDER:
        assert f"{name} " in result.output
    assert "n_neighbors=5" in result.output and "epsilon=0.1" in result.output
    assert "init_D=[0.1, 0.5, 2.0, 10.0, 25.0]" in result.output
    if not _lwpr_module_exists():
        assert "pending: module exogen.models.lwpr" in result.output
