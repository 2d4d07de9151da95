"""Each regressor learns a smooth 12 -> 4 function and cannot learn pure noise.

The smooth inputs lie near a 3-D manifold in 12-D, as the exoskeleton's do (a few joint
motions drive every channel), with columns of very different scales and offsets so that
the pipeline's standardization matters. The targets are smooth functions of the inputs
plus a little noise (std 0.05); the score is R^2 on a separate hold-out set. Every
registered model also learns at any input and output width.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from sklearn.exceptions import ConvergenceWarning
from sklearn.metrics import r2_score
from threadpoolctl import threadpool_limits

from exogen.models import build_model
from exogen.models.registry import MODELS

#: the paper's six nonlinear regressors (ridge, a linear reference, is tested on its own)
REGRESSORS = tuple(name for name, spec in MODELS.items() if spec.kind == "regressor")

STUDY_REGRESSORS = ("knn", "svr", "xgboost", "mlp", "gpr")
KERNEL_MODELS = ("svr", "gpr")  # O(n^2) memory, O(n^3) time: trained on fewer samples
SCALES = np.array([1, 3, 10, 30, 100, 1, 3, 10, 30, 100, 2, 20.0])


@pytest.fixture(autouse=True)
def _one_blas_thread():
    """Fits here are small: BLAS threads only contend (MLP fits run about 5x slower on 2
    shared cores with them)."""
    with threadpool_limits(1):
        yield


def smooth_task(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    fixed = np.random.default_rng(0)
    mixing, offsets = fixed.normal(size=(3, 12)), fixed.normal(size=12)
    unit = np.tanh(rng.uniform(-1, 1, size=(n, 3)) @ mixing) + offsets
    Y = np.column_stack(
        [
            np.sin(2 * unit[:, 0]) + unit[:, 1] * unit[:, 2],
            np.cos(unit[:, 3] + unit[:, 4]),
            unit[:, 5] ** 2 - unit[:, 6],
            np.exp(-(unit[:, 7] ** 2)) + 0.5 * unit[:, 11],
        ]
    )
    return unit * SCALES, Y + 0.05 * rng.normal(size=Y.shape)


def noise_task(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    return rng.normal(size=(n, 12)) * SCALES, rng.normal(size=(n, 4))


def _holdout_r2(name: str, task) -> float:
    n_train = 500 if name in KERNEL_MODELS else 2000
    X, Y = task(n_train, seed=1)
    X_test, Y_test = task(500, seed=2)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)  # lbfgs / kernel bounds
        model = build_model(name, random_state=0).fit(X, Y)
    return r2_score(Y_test, model.predict(X_test))


@pytest.mark.parametrize("name", STUDY_REGRESSORS)
def test_learns_a_smooth_function_but_not_noise(name):
    smooth = _holdout_r2(name, smooth_task)
    noise = _holdout_r2(name, noise_task)
    assert smooth >= 0.9, f"{name}: hold-out R^2 {smooth:.3f} on the smooth function"
    assert noise < 0.05, f"{name}: hold-out R^2 {noise:.3f} on pure noise"


def plane_task(n: int, n_inputs: int, n_outputs: int, seed: int) -> tuple[np.ndarray, ...]:
    """Inputs on a random 2-D plane in ``n_inputs`` dimensions, smooth targets of the plane's
    coordinates: the same problem at every width, so every model can learn it."""
    plane = np.random.default_rng(n_inputs).normal(size=(2, n_inputs))
    u = np.random.default_rng(seed).uniform(-1, 1, size=(n, 2))
    Y = np.column_stack([np.sin(2 * u[:, 0] + j) + u[:, 1] ** 2 for j in range(n_outputs)])
    return u @ plane, Y[:, 0] if n_outputs == 1 else Y  # k = 1 as a 1-D target


@pytest.mark.parametrize("name", REGRESSORS)
@pytest.mark.parametrize(("n_inputs", "n_outputs"), [(3, 1), (5, 2), (12, 4)])
def test_any_input_and_output_width(name, n_inputs, n_outputs):
    X, y = plane_task(500, n_inputs, n_outputs, seed=3)
    X_test, y_test = plane_task(200, n_inputs, n_outputs, seed=4)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        predicted = build_model(name, random_state=0).fit(X, y).predict(X_test)
    assert predicted.shape == y_test.shape
    # Measured hold-out R^2: 0.986 (SVR, 3 -> 1) to 1.000 (GPR).
    assert r2_score(y_test, predicted) > 0.95
