"""The multi-output SVR: one shared Gram per fit, same answers as one SVR per output."""

from __future__ import annotations

from unittest import mock

import numpy as np
import pytest
from sklearn.gaussian_process.kernels import RBF, Matern
from sklearn.svm import SVR

from exogen.models import MultiOutputKernelSVR, paper_kernel


def _data(n: int, n_outputs: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    X = rng.normal(size=(n, 12))
    W = rng.normal(size=(12, n_outputs))
    Y = np.sin(X @ W / 3) + 0.05 * rng.normal(size=(n, n_outputs))
    return X, Y, rng.normal(size=(80, 12))


@pytest.mark.parametrize("kernel", [None, RBF(length_scale=3.0)], ids=["paper", "rbf"])
def test_shared_gram_equals_one_svr_per_output_with_the_kernel_callable(kernel):
    # SVR(kernel=<callable>) computes k(X, X) for training, the convention our shared
    # Gram uses, so both sides solve the same problems.
    X, Y, Xq = _data(300, 4)
    callable_kernel = paper_kernel() if kernel is None else kernel
    ours = MultiOutputKernelSVR(kernel=kernel, C=1.0, epsilon=0.1).fit(X, Y).predict(Xq)
    per_output = np.column_stack(
        [
            SVR(kernel=callable_kernel, C=1.0, epsilon=0.1).fit(X, Y[:, j]).predict(Xq)
            for j in range(Y.shape[1])
        ]
    )
    assert ours.shape == (80, 4)
    np.testing.assert_allclose(ours, per_output, rtol=0, atol=1e-8)


def test_gram_computed_once_per_fit_and_cross_kernel_once_per_predict():
    # The paper kernel evaluates its Matern term exactly once per kernel call.
    X, Y, Xq = _data(200, 4)
    with mock.patch.object(Matern, "__call__", autospec=True, side_effect=Matern.__call__) as call:
        model = MultiOutputKernelSVR().fit(X, Y)
        assert call.call_count == 1
        model.predict(Xq)
        assert call.call_count == 2
    shapes = [(args[1].shape, args[2].shape) for args, _ in call.call_args_list]
    assert shapes == [((200, 12), (200, 12)), ((80, 12), (200, 12))]
    assert len(model.estimators_) == 4


def test_one_dimensional_target_gives_one_dimensional_predictions():
    X, Y, Xq = _data(150, 1)
    y = Y[:, 0]
    ours = MultiOutputKernelSVR().fit(X, y).predict(Xq)
    assert ours.shape == (80,)
    np.testing.assert_allclose(ours, SVR(kernel=paper_kernel()).fit(X, y).predict(Xq), atol=1e-8)


def test_white_term_has_no_effect_under_the_kxx_convention():
    X, Y, Xq = _data(150, 2)
    with_noise_1 = MultiOutputKernelSVR(kernel=paper_kernel(noise_level=1.0)).fit(X, Y)
    with_noise_9 = MultiOutputKernelSVR(kernel=paper_kernel(noise_level=9.0)).fit(X, Y)
    np.testing.assert_array_equal(with_noise_1.predict(Xq), with_noise_9.predict(Xq))


def test_default_kernel_is_the_papers_and_the_parameter_is_not_mutated():
    X, Y, _ = _data(100, 2)
    kernel = RBF(length_scale=3.0)
    model = MultiOutputKernelSVR(kernel=kernel).fit(X, Y)
    assert model.kernel is kernel and model.kernel_ is not kernel
    assert repr(MultiOutputKernelSVR().fit(X, Y).kernel_) == repr(paper_kernel())
