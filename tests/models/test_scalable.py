"""The scalable twins of SVR and GPR: exact where the approximation is exact, close where
it is not, and never run in place of the exact model unless a study asks."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from sklearn.exceptions import ConvergenceWarning
from sklearn.gaussian_process import GaussianProcessRegressor
from sklearn.gaussian_process.kernels import RBF
from sklearn.metrics import r2_score

from exogen.config.study import build_config
from exogen.errors import ConfigError
from exogen.evaluation.resolved import DefaultRegistry, approximated, default_algorithms
from exogen.models.inducing import InducingKernelFeatures
from exogen.models.kernels import paper_kernel
from exogen.models.scalable import NystroemSVR, SparseGPR
from exogen.models.svr import MultiOutputKernelSVR


def _smooth(n: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A smooth 12-D, 4-output function with a little noise, and noiseless query points."""
    rng = np.random.default_rng(seed)
    W = rng.normal(size=(12, 4))
    X, Xq = rng.normal(size=(n, 12)), rng.normal(size=(300, 12))
    Y = np.sin(X @ W / 3) + 0.05 * rng.normal(size=(n, 4))
    return X, Y, Xq, np.sin(Xq @ W / 3)


@pytest.mark.parametrize("kernel", [paper_kernel(), RBF(length_scale=2.0)], ids=["paper", "rbf"])
def test_features_reproduce_the_kernel_when_every_row_is_an_inducing_point(kernel):
    # phi(x) . phi(z) = k(x, Z) K_ZZ^-1 k(Z, z) = k(x, z) for every inducing point z
    X, _, Xq, _ = _smooth(80, 0)
    features = InducingKernelFeatures(kernel, n_components=80, random_state=0).fit(X)
    approximate = features.transform(Xq) @ features.transform(X).T
    np.testing.assert_allclose(approximate, kernel(Xq, X), rtol=0, atol=1e-8)


def test_inducing_points_are_a_seeded_subset_of_the_training_rows():
    X, _, _, _ = _smooth(200, 1)
    first = InducingKernelFeatures(n_components=30, random_state=5).fit(X).components_
    again = InducingKernelFeatures(n_components=30, random_state=5).fit(X).components_
    np.testing.assert_array_equal(first, again)
    assert {tuple(row) for row in first} <= {tuple(row) for row in X}


def test_sparse_gpr_is_the_exact_gpr_when_nothing_is_approximated():
    # every row inducing and in the hyperparameter subset: the SoR mean is the GP mean
    X, Y, Xq, _ = _smooth(150, 2)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        exact = GaussianProcessRegressor(paper_kernel(), normalize_y=True, random_state=0)
        exact.fit(X, Y)
        sparse = SparseGPR(n_inducing=150, n_hyperparameter_samples=150, random_state=0)
        sparse.fit(X, Y)
    assert str(sparse.kernel_) == str(exact.kernel_)
    scale = np.abs(exact.predict(Xq)).max()
    np.testing.assert_allclose(sparse.predict(Xq), exact.predict(Xq), rtol=0, atol=1e-8 * scale)


def test_nystroem_svr_with_every_row_inducing_matches_the_kernel_svr():
    # the same epsilon-insensitive loss on an exact factorisation of the Gram; the two
    # solvers (libsvm's dual with a free bias, liblinear's with a penalised one) differ
    # by a few 1e-4 on outputs of size ~0.3 (measured: at most 9.4e-4 over 3 seeds)
    for seed in range(3):
        X, Y, Xq, truth = _smooth(400, seed)
        exact = MultiOutputKernelSVR().fit(X, Y).predict(Xq)
        twin = NystroemSVR(n_components=400, random_state=0).fit(X, Y).predict(Xq)
        np.testing.assert_allclose(twin, exact, rtol=0, atol=2e-3)
        assert abs(r2_score(truth, twin) - r2_score(truth, exact)) * 100 < 0.05


def test_single_output_predictions_are_one_dimensional():
    X, Y, Xq, _ = _smooth(60, 3)
    for model in (
        NystroemSVR(n_components=30),
        SparseGPR(n_inducing=30, n_hyperparameter_samples=30),
    ):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ConvergenceWarning)
            assert model.fit(X, Y[:, 0]).predict(Xq).shape == (300,)


def test_twins_run_only_when_named_or_put_in_place_by_approximations():
    registry = DefaultRegistry()
    paper = build_config({})
    assert "gpr" in default_algorithms(paper, registry)
    assert not {"gpr_sparse", "svr_nystroem"} & set(default_algorithms(paper, registry))
    full = build_config({"preset": "full"})
    requested = {name: {} for name in default_algorithms(full, registry)}
    replaced = list(approximated(requested, full, registry))
    assert replaced == ["lwpr", "knn", "svr_nystroem", "xgboost", "mlp", "gpr_sparse"]
    assert full.max_train_samples == {}


def test_an_approximation_of_another_model_is_refused_naming_the_field():
    config = build_config({"approximations": {"gpr": "svr_nystroem"}})
    with pytest.raises(ConfigError, match=r"approximations\.gpr.*valid: gpr_sparse"):
        approximated({"gpr": {}}, config, DefaultRegistry())
