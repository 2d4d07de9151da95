"""The paper's GPR: scikit-learn's ``GaussianProcessRegressor`` with a cheaper gradient.

The hyperparameters are learnt by maximizing the log marginal likelihood, and nearly all
of a fit's time goes into its gradient (Rasmussen & Williams 2006, eq. 5.9):
``0.5 * trace((alpha alpha^T - K^-1) dK/dtheta_j)``, summed over the outputs.
scikit-learn builds it from two ``n x n x outputs`` and ``n x n x parameters`` tensors
contracted by ``einsum``, and forms ``K^-1`` by solving against the identity. Summing
over the outputs first gives one ``n x n`` matrix ``W = alpha alpha^T - outputs * K^-1``,
so each parameter's gradient is one dot product with ``dK/dtheta_j``, and ``K^-1`` comes
from the Cholesky factor by LAPACK's ``potri``. The likelihood, its gradient (to rounding,
pinned against scikit-learn's own in the tests), the optimiser, the restarts and the
predictions are scikit-learn's; on the paper's 800-sample training sets a fit takes about
half the time (``benchmarks/gpr_bench.py``).
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import cho_solve, cholesky
from scipy.linalg.lapack import dpotri
from sklearn.gaussian_process import GaussianProcessRegressor


class GaussianProcess(GaussianProcessRegressor):
    """``sklearn.gaussian_process.GaussianProcessRegressor`` with the log marginal
    likelihood's gradient computed without three-index tensors (module docstring)."""

    def log_marginal_likelihood(self, theta=None, eval_gradient=False, clone_kernel=True):
        if theta is None or not eval_gradient:
            return super().log_marginal_likelihood(theta, eval_gradient, clone_kernel)
        kernel = self.kernel_.clone_with_theta(theta) if clone_kernel else self.kernel_
        if not clone_kernel:
            kernel.theta = theta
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
        return log_likelihood, _gradient(L, alpha, K_gradient)


def _gradient(L: np.ndarray, alpha: np.ndarray, K_gradient: np.ndarray) -> np.ndarray:
    """``0.5 * sum_ij W_ij dK_ij/dtheta`` with ``W = alpha alpha^T - outputs K^-1``
    (both symmetric, so the trace of the product is this elementwise sum)."""
    inverse, info = dpotri(L, lower=1)
    if info != 0:
        raise np.linalg.LinAlgError(f"LAPACK potri failed (info {info})")
    inverse = np.tril(inverse) + np.tril(inverse, -1).T
    W = alpha @ alpha.T - alpha.shape[1] * inverse
    n = len(W)
    return 0.5 * (W.reshape(n * n) @ K_gradient.reshape(n * n, -1))
