"""The paper's GPR: scikit-learn's ``GaussianProcessRegressor`` with a cheaper gradient.

The hyperparameters are learnt by maximizing the log marginal likelihood, and nearly all
of a fit's time goes into its gradient (Rasmussen & Williams 2006, eq. 5.9):
``0.5 * trace((alpha alpha^T - K^-1) dK/dtheta_j)``, summed over the outputs.
scikit-learn builds it from two ``n x n x outputs`` and ``n x n x parameters`` tensors
contracted by ``einsum``, and forms ``K^-1`` by solving against the identity. Summing
over the outputs first gives one ``n x n`` matrix ``W = alpha alpha^T - outputs * K^-1``,
so each parameter's gradient is one elementwise product with ``dK/dtheta_j``, and
``K^-1`` comes from the Cholesky factor by LAPACK's ``potri``.

For the paper's kernel, ``ConstantKernel(c) + Matern(l, nu=1.5) + WhiteKernel(w)`` with
its three hyperparameters free (``exogen.models.kernels``), ``K`` and its gradient are
computed here from the training rows' distances, which do not change during the
optimisation (computed once per fit): ``r = sqrt(3) d / l``, the Matern term
``(1 + r) exp(-r)``, its derivative in ``log l`` ``r^2 exp(-r)``, and the constant's and
the noise's derivatives ``c`` everywhere and ``w`` on the diagonal, which need no matrix
at all. Any other kernel is evaluated by scikit-learn. The likelihood and its gradient
equal scikit-learn's to rounding, and so do the learnt kernel and the predictions (pinned
against scikit-learn's in ``tests/models/test_gpr.py``); the optimiser, the restarts and
the predictions are scikit-learn's (``benchmarks/gpr_bench.py`` measures the speed).
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import cho_solve, cholesky
from scipy.linalg.lapack import dpotri
from scipy.spatial.distance import pdist, squareform
from sklearn.gaussian_process import GaussianProcessRegressor
from sklearn.gaussian_process.kernels import ConstantKernel, Kernel, Matern, Sum, WhiteKernel


class GaussianProcess(GaussianProcessRegressor):
    """``sklearn.gaussian_process.GaussianProcessRegressor`` with the log marginal
    likelihood's gradient computed without three-index tensors (module docstring)."""

    def fit(self, X, y):
        # the distances of the rows being fitted, computed at the first step; only the
        # optimisation reads them, and a fitted model does not carry them
        self.__dict__.pop("_distances", None)
        try:
            return super().fit(X, y)
        finally:
            self.__dict__.pop("_distances", None)

    def log_marginal_likelihood(self, theta=None, eval_gradient=False, clone_kernel=True):
        if theta is None or not eval_gradient:
            return super().log_marginal_likelihood(theta, eval_gradient, clone_kernel)
        kernel = self.kernel_.clone_with_theta(theta) if clone_kernel else self.kernel_
        if not clone_kernel:
            kernel.theta = theta
        paper = is_paper_kernel(kernel)
        if paper:
            K, K_gradient = self._paper_kernel(np.exp(theta))
        else:
            K, K_gradient = kernel(self.X_train_, eval_gradient=True)
        K[np.diag_indices_from(K)] += self.alpha
        try:
            L = cholesky(K, lower=True, check_finite=False)
        except np.linalg.LinAlgError:
            return -np.inf, np.zeros_like(theta)
        y = self.y_train_.reshape(len(K), -1)
        alpha = cho_solve((L, True), y, check_finite=False)
        n, outputs = y.shape
        log_likelihood = (
            -0.5 * np.einsum("ik,ik->", y, alpha)
            - outputs * np.log(np.diag(L)).sum()
            - outputs * n / 2 * np.log(2 * np.pi)
        )
        W = _gradient_weights(L, alpha)
        if paper:
            constant, _, noise = np.exp(theta)
            gradient = [constant * W.sum(), np.vdot(W, K_gradient), noise * np.trace(W)]
            return log_likelihood, 0.5 * np.array(gradient)
        return log_likelihood, 0.5 * (W.reshape(n * n) @ K_gradient.reshape(n * n, -1))

    def _paper_kernel(self, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The paper kernel's ``K`` on the training rows (noise included) and its
        derivative in ``log l``, at ``values = (c, l, w)``."""
        distances: np.ndarray | None = self.__dict__.get("_distances")
        if distances is None:  # fit drops them, so they are always the rows being fitted
            distances = self._distances = squareform(pdist(self.X_train_))
        constant, length_scale, noise = values
        r = distances * (np.sqrt(3.0) / length_scale)
        decay = np.exp(-r)
        K = r + 1.0
        K *= decay
        K += constant
        K[np.diag_indices_from(K)] += noise
        r *= r
        r *= decay
        return K, r


def is_paper_kernel(kernel: Kernel) -> bool:
    """Whether ``kernel`` is ``ConstantKernel + Matern(nu=1.5, one length scale) +
    WhiteKernel`` with its three hyperparameters free (the order of ``theta``: log c,
    log l, log w)."""
    if not (type(kernel) is Sum and type(kernel.k1) is Sum and type(kernel.k2) is WhiteKernel):
        return False
    constant, matern = kernel.k1.k1, kernel.k1.k2
    return (
        type(constant) is ConstantKernel
        and type(matern) is Matern
        and matern.nu == 1.5
        and not matern.anisotropic
        and len(kernel.theta) == 3
    )


def _gradient_weights(L: np.ndarray, alpha: np.ndarray) -> np.ndarray:
    """``W = alpha alpha^T - outputs K^-1``: the likelihood's gradient in a parameter is
    ``0.5 * sum_ij W_ij dK_ij`` (both symmetric, so the trace of the product is this
    elementwise sum)."""
    inverse, info = dpotri(L, lower=1)
    if info != 0:
        raise np.linalg.LinAlgError(f"LAPACK potri failed (info {info})")
    inverse = np.tril(inverse) + np.tril(inverse, -1).T
    return alpha @ alpha.T - alpha.shape[1] * inverse
