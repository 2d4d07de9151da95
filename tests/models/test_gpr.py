"""The GPR's faster gradient is scikit-learn's log marginal likelihood and gradient, so a
fit learns scikit-learn's kernel and predicts what scikit-learn's GPR predicts."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from sklearn.exceptions import ConvergenceWarning
from sklearn.gaussian_process import GaussianProcessRegressor
from sklearn.gaussian_process.kernels import RBF, ConstantKernel, Matern, WhiteKernel

from exogen.models.gpr import GaussianProcess, is_paper_kernel
from exogen.models.kernels import paper_kernel


def _smooth(n: int, outputs: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Noisy samples of smooth functions of 3 inputs, on scales that differ by 30x."""
    rng = np.random.default_rng(seed)
    X = rng.uniform(-2, 2, size=(n, 3))
    clean = np.column_stack([np.sin(X[:, 0]) * X[:, 1], 30 * np.cos(X[:, 2]), X.sum(axis=1)])
    return X, clean[:, :outputs] + 0.1 * rng.normal(size=(n, outputs))


def _both(X, Y, **params):
    """scikit-learn's GPR and ours on the same data, kernels left at their start."""
    reference = GaussianProcessRegressor(optimizer=None, **params).fit(X, Y)
    ours = GaussianProcess(optimizer=None, **params).fit(X, Y)
    return reference, ours


@pytest.mark.parametrize("outputs", [1, 3])
@pytest.mark.parametrize("normalize_y", [True, False])
def test_likelihood_and_gradient_are_scikit_learns(outputs, normalize_y):
    X, Y = _smooth(120, outputs)
    reference, ours = _both(
        X, Y[:, 0] if outputs == 1 else Y, kernel=paper_kernel(), normalize_y=normalize_y
    )
    for theta in np.random.default_rng(1).normal(scale=1.5, size=(5, 3)):
        value, gradient = reference.log_marginal_likelihood(theta, eval_gradient=True)
        got_value, got_gradient = ours.log_marginal_likelihood(theta, eval_gradient=True)
        # measured: within 2e-12 relative over 20 draws
        assert got_value == pytest.approx(value, rel=1e-11)
        np.testing.assert_allclose(got_gradient, gradient, rtol=1e-10, atol=1e-12 * abs(value))


def test_gradient_matches_finite_differences_with_per_sample_noise():
    # independent of scikit-learn's formula: central differences of the likelihood itself
    X, Y = _smooth(60, 2)
    alpha = np.linspace(1e-3, 1e-1, len(X))
    kernel = ConstantKernel(2.0) * RBF(length_scale=1.0)
    _, ours = _both(X, Y, kernel=kernel, alpha=alpha, normalize_y=True)
    theta = np.log([1.5, 0.7])
    _, gradient = ours.log_marginal_likelihood(theta, eval_gradient=True)
    step = 1e-6
    numeric = [
        (
            ours.log_marginal_likelihood(theta + step * e)
            - ours.log_marginal_likelihood(theta - step * e)
        )
        / (2 * step)
        for e in np.eye(len(theta))
    ]
    np.testing.assert_allclose(gradient, numeric, rtol=1e-6)


def test_a_kernel_matrix_that_is_not_positive_definite_scores_minus_infinity():
    X = np.arange(10.0)[:, None]
    kernel = ConstantKernel(1.0) * RBF(1.0)
    reference, ours = _both(X, X[:, 0], kernel=kernel)
    reference.alpha = ours.alpha = 0.0  # no noise: a huge length scale makes K all ones
    theta = np.log([1.0, 1e9])
    expected = reference.log_marginal_likelihood(theta, eval_gradient=True)
    assert expected[0] == -np.inf  # the case is the one intended
    value, gradient = ours.log_marginal_likelihood(theta, eval_gradient=True)
    assert value == -np.inf and np.array_equal(gradient, np.zeros(2))


def test_a_fit_learns_scikit_learns_kernel_and_predictions():
    X, Y = _smooth(200, 3, seed=2)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        reference = GaussianProcessRegressor(paper_kernel(), normalize_y=True, random_state=0)
        ours = GaussianProcess(paper_kernel(), normalize_y=True, random_state=0)
        reference.fit(X, Y), ours.fit(X, Y)
    # measured over 4 seeds: theta within 7.7e-11 relative, predictions within 3.8e-13
    np.testing.assert_allclose(ours.kernel_.theta, reference.kernel_.theta, rtol=1e-9)
    Xq, _ = _smooth(50, 3, seed=3)
    scale = np.abs(reference.predict(Xq)).max()
    np.testing.assert_allclose(ours.predict(Xq), reference.predict(Xq), atol=1e-11 * scale)


VARIANTS = {
    "nu 2.5": ConstantKernel() + Matern(2.0, nu=2.5) + WhiteKernel(),
    "fixed constant": ConstantKernel(1.0, "fixed") + Matern(2.0, nu=1.5) + WhiteKernel(),
    "one length scale per input": ConstantKernel() + Matern([2.0] * 3, nu=1.5) + WhiteKernel(),
    "product": ConstantKernel() * Matern(2.0, nu=1.5) + WhiteKernel(),
}


def test_only_the_paper_kernel_takes_the_direct_path():
    assert is_paper_kernel(paper_kernel())
    assert not any(is_paper_kernel(kernel) for kernel in VARIANTS.values())


@pytest.mark.parametrize("name", VARIANTS)
def test_any_other_kernel_gets_scikit_learns_likelihood_and_gradient(name):
    X, Y = _smooth(80, 2)
    reference, ours = _both(X, Y, kernel=VARIANTS[name], normalize_y=True)
    theta = reference.kernel_.theta + 0.3
    value, gradient = reference.log_marginal_likelihood(theta, eval_gradient=True)
    got_value, got_gradient = ours.log_marginal_likelihood(theta, eval_gradient=True)
    assert got_value == pytest.approx(value, rel=1e-11)
    np.testing.assert_allclose(got_gradient, gradient, rtol=1e-10, atol=1e-12 * abs(value))


def test_a_refit_on_other_rows_of_the_same_count_reads_its_own_distances():
    X, Y = _smooth(100, 2, seed=4)
    other_X, other_Y = _smooth(100, 2, seed=5)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        reused = GaussianProcess(paper_kernel(), normalize_y=True).fit(X, Y)
        reused.log_marginal_likelihood(reused.kernel_.theta, eval_gradient=True)
        reused.fit(other_X, other_Y)
        fresh = GaussianProcessRegressor(paper_kernel(), normalize_y=True).fit(other_X, other_Y)
    np.testing.assert_allclose(reused.kernel_.theta, fresh.kernel_.theta, rtol=1e-9)
