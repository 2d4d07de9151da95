"""Nystroem features for any scikit-learn kernel object: ``phi(x) = k(x, Z) K_ZZ^{-1/2}``.

``phi(a) . phi(b)`` approximates ``k(a, b)`` through ``m`` inducing points ``Z`` (a seeded
random subset of the training rows, as in ``sklearn.kernel_approximation.Nystroem``), and
equals it exactly when every training row is an inducing point. The scalable twins of
SVR and GPR (``exogen.models.scalable``) fit linear models on these features, so their
cost grows as ``n m^2`` instead of ``n^2`` to ``n^3``.

Why not ``sklearn.kernel_approximation.Nystroem`` itself: it accepts a kernel only as a
name of ``pairwise_kernels`` or as a callable evaluated once per *pair* of rows in Python,
while the paper's kernel (constant + Matern(nu=1.5) + White) is a
``sklearn.gaussian_process.kernels`` object, evaluated on whole matrices. This class is
that one missing piece; the linear algebra is scikit-learn's recipe (eigen-decomposition
of ``K_ZZ``, eigenvalues below a relative floor dropped).

Every kernel evaluation here passes both arguments (``k(A, B)``), so a ``WhiteKernel``
term contributes nothing, the convention ``exogen.models.svr`` states for the SVR.
"""

from __future__ import annotations

import numpy as np
from sklearn.base import BaseEstimator, TransformerMixin, clone
from sklearn.utils import check_random_state
from sklearn.utils.validation import check_is_fitted, validate_data

from exogen.models.kernels import paper_kernel

#: eigenvalues of K_ZZ below this fraction of the largest are dropped (scikit-learn's
#: Nystroem uses the same floor)
EIGEN_FLOOR = 1e-12
#: rows per block when the features of many rows are computed (bounds the memory of the
#: kernel's temporaries to about ROWS_PER_BLOCK x m x 8 bytes each)
ROWS_PER_BLOCK = 8192


class InducingKernelFeatures(TransformerMixin, BaseEstimator):
    """Nystroem features of a scikit-learn kernel object over ``n_components`` inducing
    points drawn from the training rows.

    Parameters
    ----------
    kernel : sklearn.gaussian_process.kernels.Kernel or None, default=None
        ``None`` means the paper's kernel. Its hyperparameters are used as they are.
    n_components : int, default=1000
        Number of inducing points (all rows when the training set is smaller).
    random_state : int, RandomState or None
        Seed of the choice of inducing points.

    Attributes
    ----------
    kernel_ : the kernel used
    components_ : the inducing points, shape (m, n_features)
    normalization_ : ``K_ZZ^{-1/2}`` restricted to the kept eigenvectors, shape (m, r)
    """

    def __init__(self, kernel=None, n_components: int = 1000, random_state=None) -> None:
        self.kernel = kernel
        self.n_components = n_components
        self.random_state = random_state

    def fit(self, X, y=None):
        X = validate_data(self, X, dtype=np.float64)
        if int(self.n_components) < 1:
            raise ValueError(f"n_components must be >= 1, got {self.n_components!r}")
        self.kernel_ = paper_kernel() if self.kernel is None else clone(self.kernel)
        m = min(int(self.n_components), len(X))
        rows = check_random_state(self.random_state).choice(len(X), size=m, replace=False)
        self.components_ = X[np.sort(rows)]
        gram = self.kernel_(self.components_, self.components_)
        values, vectors = np.linalg.eigh((gram + gram.T) / 2)
        keep = values > EIGEN_FLOOR * max(values.max(), 0.0)
        self.normalization_ = vectors[:, keep] / np.sqrt(values[keep])
        return self

    def transform(self, X):
        check_is_fitted(self)
        return self.kernel_times(X, self.normalization_)

    def kernel_times(self, X, weights: np.ndarray) -> np.ndarray:
        """``k(X, Z) @ weights``, block by block. A linear model on the features predicts
        ``phi(X) @ w = k(X, Z) @ (normalization_ @ w)``: passing the folded weights costs
        ``m`` per row instead of the ``m^2`` of the features themselves."""
        X = validate_data(self, X, reset=False, dtype=np.float64)
        blocks = [
            self.kernel_(X[start : start + ROWS_PER_BLOCK], self.components_) @ weights
            for start in range(0, len(X), ROWS_PER_BLOCK)
        ]
        return np.vstack(blocks) if blocks else np.empty((0, *weights.shape[1:]))
