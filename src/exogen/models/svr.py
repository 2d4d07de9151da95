"""epsilon-SVR with the paper's composite kernel, one SVR per output, one Gram matrix.

The paper fits one epsilon-SVR per output. All outputs share the inputs and the kernel, so
the training Gram matrix ``K(X_train, X_train)`` is the same for every output: we compute
it once per fit and hand it to ``sklearn.svm.SVR(kernel="precomputed")`` for each output,
and at predict time compute the cross-kernel ``K(X, X_train)`` once for all outputs. That
divides the kernel cost by the number of outputs (4 in the study).

Kernel convention (a decision, stated here once): the training Gram is ``k(X, X)``, not
``k(X)``. It is what ``SVR(kernel=<callable>)`` computes, i.e. what the paper's setup
computes, and it treats training and test points alike. With scikit-learn's
``WhiteKernel``, which adds its noise only in ``k(X)``, the White term of the paper's
kernel therefore has no effect on the SVR; it matters only for GPR.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
from sklearn.base import BaseEstimator, RegressorMixin, clone
from sklearn.gaussian_process.kernels import Kernel
from sklearn.svm import SVR
from sklearn.utils.validation import check_is_fitted, validate_data

from exogen.models.kernels import paper_kernel


class MultiOutputKernelSVR(RegressorMixin, BaseEstimator):
    """One epsilon-SVR per output sharing a precomputed Gram matrix.

    Parameters
    ----------
    kernel : sklearn.gaussian_process.kernels.Kernel or None, default=None
        Any scikit-learn kernel object; ``None`` means the paper's
        ``1^2 + Matern(length_scale=2, nu=1.5) + White(noise_level=1)``.
        Its hyperparameters are fixed (no optimisation).
    C, epsilon, tol, cache_size, max_iter
        As in ``sklearn.svm.SVR``; the same values for every output.

    Attributes
    ----------
    kernel_ : the kernel used (a clone of ``kernel``)
    estimators_ : list of fitted ``SVR(kernel="precomputed")``, one per output
    n_iter_ : ndarray of int, the solver iterations of each output
    X_fit_ : the training inputs, needed for the cross-kernel at predict time
    """

    #: what each parameter accepts: ``SVR``'s own declarations, and a kernel object
    _parameter_constraints: ClassVar[dict[str, list[Any]]] = {
        "kernel": [Kernel, None],
        **{
            name: SVR._parameter_constraints[name]
            for name in ("C", "epsilon", "tol", "cache_size", "max_iter")
        },
    }

    def __init__(
        self,
        kernel=None,
        C: float = 1.0,
        epsilon: float = 0.1,
        tol: float = 1e-3,
        cache_size: float = 200,
        max_iter: int = -1,
    ) -> None:
        self.kernel = kernel
        self.C = C
        self.epsilon = epsilon
        self.tol = tol
        self.cache_size = cache_size
        self.max_iter = max_iter

    def fit(self, X, y):
        X, y = validate_data(self, X, y, multi_output=True, y_numeric=True, dtype=np.float64)
        self.kernel_ = paper_kernel() if self.kernel is None else clone(self.kernel)
        Y = np.asarray(y, dtype=np.float64)
        self._single_output = Y.ndim == 1
        Y = Y.reshape(len(Y), -1)
        gram = self.kernel_(X, X)
        self.estimators_ = [
            SVR(
                kernel="precomputed",
                C=self.C,
                epsilon=self.epsilon,
                tol=self.tol,
                cache_size=self.cache_size,
                max_iter=self.max_iter,
            ).fit(gram, Y[:, j])
            for j in range(Y.shape[1])
        ]
        self.n_iter_ = np.concatenate([np.ravel(svr.n_iter_) for svr in self.estimators_])
        self.X_fit_ = X
        return self

    def predict(self, X):
        check_is_fitted(self)
        X = validate_data(self, X, reset=False, dtype=np.float64)
        cross = self.kernel_(X, self.X_fit_)
        predictions = np.column_stack([svr.predict(cross) for svr in self.estimators_])
        return predictions[:, 0] if self._single_output else predictions

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.target_tags.multi_output = True
        return tags
