"""The registry: names, display names, defaults, errors, building and fitting."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from sklearn.exceptions import ConvergenceWarning
from sklearn.model_selection import ParameterGrid
from threadpoolctl import threadpool_limits
from typer.testing import CliRunner

from exogen.cli import models_cmd
from exogen.cli.main import app
from exogen.errors import ConfigError, UnknownNameError
from exogen.models import (
    MODELS,
    GuardedStandardScaler,
    build_model,
    display_name,
    get_spec,
    learned_names,
    model_names,
    paper_kernel,
)
from exogen.models.lwpr import LWPR
from exogen.samples import averaged_trials, build_samples, subsample

STUDY_ORDER = ("lwpr", "knn", "svr", "xgboost", "mlp", "gpr")
#: the paper's spelling, in its order (its sections and tables)
PAPER_NAMES = ("LWPR", "KNN", "SVR", "XGBoost", "MLP", "GPR")


@pytest.fixture(autouse=True)
def _one_blas_thread():
    """Fits here are small: BLAS threads only contend (MLP fits run about 5x slower on 2
    shared cores with them)."""
    with threadpool_limits(1):
        yield


def test_names_in_the_studys_order():
    references = ("zero_delta", "same_step", "ridge")
    twins = ("svr_nystroem", "gpr_sparse")
    assert tuple(MODELS) == (*STUDY_ORDER, *references, *twins) == model_names()
    exact = [n for n, spec in MODELS.items() if spec.kind == "regressor" and not spec.approximates]
    assert tuple(exact) == STUDY_ORDER
    assert [MODELS[name].approximates for name in twins] == ["svr", "gpr"]


def test_display_names_are_the_papers_spelling():
    assert tuple(display_name(name) for name in STUDY_ORDER) == PAPER_NAMES
    assert tuple(MODELS[name].display_name for name in STUDY_ORDER) == PAPER_NAMES
    assert display_name("my_model") == "my_model"  # another registry's name, as it is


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


def test_lwpr_builds_with_its_own_defaults():
    spec = get_spec("lwpr")
    assert spec.factory is LWPR and spec.seed_param == "random_state"
    assert dict(spec.defaults) == LWPR().get_params(deep=False)
    assert spec.tune_grid == {"init_D": [0.01, 0.03, 0.1, 0.5, 2.0]}  # protocol.md section 10
    model = build_model("lwpr", {"init_D": 2.0}, random_state=3)
    assert isinstance(model["model"], LWPR)
    assert (model["model"].init_D, model["model"].random_state) == (2.0, 3)


@pytest.fixture(scope="module")
def horizontal_task(pearl):
    """Participant 1, horizontal task: 600 of its 15686 samples (seeded), in time order."""
    return subsample(build_samples(pearl.load_task(1, "H")), 600, seed=0)


def _later_mse(name, params, X, Y, cut):
    """Per-output MSE on the samples after ``cut`` of a model fitted on those before it."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)  # lbfgs / kernel bounds
        model = build_model(name, params, random_state=0).fit(X[:cut], Y[:cut])
        predicted = model.predict(X[cut:])
    assert predicted.shape == Y[cut:].shape and np.isfinite(predicted).all()
    return ((Y[cut:] - predicted) ** 2).mean(axis=0)


def _tuned_params(name, X, Y, cut, angles):
    """The tune grid's setting that does best on the last fifth before ``cut``."""
    grid = list(ParameterGrid(dict(get_spec(name).tune_grid))) or [{}]
    if len(grid) == 1:
        return grid[0]
    validation = cut * 4 // 5
    scores = [_later_mse(name, p, X[:cut], Y[:cut], validation)[angles].mean() for p in grid]
    return grid[int(np.argmin(scores))]


@pytest.mark.parametrize("name", learned_names())
def test_each_model_predicts_later_samples_better_than_the_training_mean(name, horizontal_task):
    # Contiguous split: train on the first 80% in time, test on the last 20%. A model with
    # a tune grid is used at the setting that does best on a validation block cut from the
    # training part (LWPR at its default init_D = 25 predicts 0 for every sample here).
    # Scored on the angle deltas, which follow from the input velocities; the one-step
    # velocity deltas are close to noise on later samples (held-out MSE 1.05 to 11 times
    # the training mean's for every model, measured; docs/lwpr.md finds R^2 ~ 0 there).
    X, Y = horizontal_task.X, horizontal_task.Y
    assert X.shape == (600, 12) and Y.shape == (600, 4)
    angles = [
        horizontal_task.output_names.index(f"{joint}_angle_delta") for joint in ("elbow", "wrist")
    ]
    cut = 480
    params = _tuned_params(name, X, Y, cut, angles)
    ratio = _later_mse(name, params, X, Y, cut)[angles] / np.mean(
        (Y[cut:, angles] - Y[:cut, angles].mean(axis=0)) ** 2, axis=0
    )
    # Measured held-out MSE / training mean's MSE (elbow, wrist): LWPR 0.36, 0.25; KNN
    # 0.32, 0.40; SVR 0.47, 0.63; XGBoost 0.09, 0.23; MLP 0.18, 0.64; GPR 0.08, 0.24.
    # The MLP at the paper's settings is the least stable: on the subsample of seed 1 its
    # wrist ratio is 1.13, and on participant 3's of seed 0 it is worse than the mean on
    # every output.
    assert (ratio < 0.8).all(), ratio


# With normalize_y the constant term is not needed and its value runs to the lower bound.
@pytest.mark.filterwarnings("ignore::sklearn.exceptions.ConvergenceWarning")
def test_gpr_returns_its_predictive_std_through_the_pipeline(pearl):
    averaged = averaged_trials(build_samples(pearl.load_task(1, "H")))  # 250 samples
    X, Y = averaged.X, averaged.Y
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
    assert "init_D=[0.01, 0.03, 0.1, 0.5, 2.0]" in result.output
    text = " ".join(result.output.split())
    assert "6 regressors, 2 scalable approximations" in text and "and 3 references" in text
    assert "approximation of gpr" in text
    assert "x[t+h]" in result.output  # not swallowed as console markup
    for name, shown in zip(STUDY_ORDER, PAPER_NAMES, strict=True):
        assert f"{name} ({shown})" in result.output
