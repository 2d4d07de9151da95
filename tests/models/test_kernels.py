"""The paper's composite kernel 1^2 + Matern(l=2, nu=1.5) + White(1), and its White term."""

from __future__ import annotations

import numpy as np
from scipy.spatial.distance import cdist
from sklearn.gaussian_process.kernels import ConstantKernel, Matern, WhiteKernel

from exogen.models import paper_kernel

RNG = np.random.default_rng(0)
X = RNG.normal(size=(30, 12))
Y = RNG.normal(size=(20, 12))


def test_has_the_papers_hyperparameters():
    params = paper_kernel().get_params()
    assert params["k1__k1__constant_value"] == 1.0
    assert params["k1__k2__length_scale"] == 2.0
    assert params["k1__k2__nu"] == 1.5
    assert params["k2__noise_level"] == 1.0


def test_matrix_is_the_sum_of_its_three_parts():
    parts = (ConstantKernel(1.0), Matern(length_scale=2.0, nu=1.5), WhiteKernel(1.0))
    kernel = paper_kernel()
    np.testing.assert_allclose(kernel(X, Y), sum(part(X, Y) for part in parts), rtol=1e-14)
    np.testing.assert_allclose(kernel(X), sum(part(X) for part in parts), rtol=1e-14)


def test_cross_kernel_by_hand():
    # Matern nu=3/2: (1 + sqrt(3) d / l) exp(-sqrt(3) d / l); White is 0 off the training
    # call; the constant adds 1.
    scaled = np.sqrt(3.0) * cdist(X, Y) / 2.0
    np.testing.assert_allclose(paper_kernel()(X, Y), 1.0 + (1.0 + scaled) * np.exp(-scaled))


def test_white_noise_only_in_the_single_argument_call():
    # scikit-learn's convention: k(X) = k(X, X) + noise_level * I.
    difference = paper_kernel(noise_level=0.7)(X) - paper_kernel(noise_level=0.7)(X, X)
    np.testing.assert_allclose(difference, 0.7 * np.eye(len(X)), atol=1e-14)
