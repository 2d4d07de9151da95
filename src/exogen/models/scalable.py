"""Scalable twins of the paper's SVR and GPR for studies on every valid sample.

The exact SVR costs O(n^2) memory and O(n^2)-O(n^3) time in the training samples and its
predictions O(n) per query; the exact GPR's marginal-likelihood optimisation costs O(n^3)
per step. On the full recordings (about 12,500 training samples per fold) neither fits a
study's budget, so the ``full`` preset used to cut their training sets. These twins keep
every sample and approximate the kernel instead, through Nystroem features over ``m``
inducing points (``exogen.models.inducing``). They are registered under their own names
(``svr_nystroem``, ``gpr_sparse``) so that no result of an approximation is reported as
the exact model's.

- ``NystroemSVR``: one ``sklearn.svm.LinearSVR`` (the same epsilon-insensitive loss and
  C as the exact SVR) per output on the shared features: the primal of the kernel SVR with
  the kernel replaced by its Nystroem approximation.
- ``SparseGPR``: the subset-of-regressors (SoR) Gaussian process. The kernel's
  hyperparameters are learnt as the exact GPR learns them (``exogen.models.gpr``, marginal
  likelihood) on a seeded subset of ``n_hyperparameter_samples`` rows; the predictive mean
  is then ``k(x, Z) (K_ZX K_XZ + s^2 K_ZZ)^{-1} K_ZX y`` over every row, which is exactly
  ``sklearn.linear_model.Ridge(alpha=s^2)`` on the Nystroem features (s^2: the learnt
  White noise). With every row an inducing point and in the hyperparameter subset it is
  the exact GPR's mean.
"""

from __future__ import annotations

from numbers import Integral
from typing import Any, ClassVar

import numpy as np
from sklearn.base import BaseEstimator, RegressorMixin, clone
from sklearn.gaussian_process.kernels import Kernel
from sklearn.linear_model import Ridge
from sklearn.svm import SVR, LinearSVR
from sklearn.utils import check_random_state
from sklearn.utils._param_validation import Interval
from sklearn.utils.validation import check_is_fitted, validate_data

from exogen.models.gpr import GaussianProcess
from exogen.models.inducing import InducingKernelFeatures
from exogen.models.kernels import paper_kernel

_AT_LEAST_ONE = Interval(Integral, 1, None, closed="left")


class _MultiOutputTags:
    """Both twins predict several outputs at once, like the exact models."""

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.target_tags.multi_output = True
        return tags


def _as_matrix(y) -> tuple[np.ndarray, bool]:
    """The targets as a 2-D float matrix, and whether they were one column."""
    Y = np.asarray(y, dtype=np.float64)
    return Y.reshape(len(Y), -1), Y.ndim == 1


class NystroemSVR(_MultiOutputTags, RegressorMixin, BaseEstimator):
    """epsilon-SVR per output on Nystroem features of the paper's kernel.

    Parameters
    ----------
    kernel : Kernel or None, default=None (the paper's kernel, hyperparameters fixed)
    C, epsilon : as in ``sklearn.svm.SVR``
    n_components : int, default=1000, the number of inducing points
    tol, max_iter : of ``sklearn.svm.LinearSVR``
    random_state : seed of the inducing points and of LinearSVR's coordinate order

    Attributes
    ----------
    features_ : the fitted ``InducingKernelFeatures``
    estimators_ : one fitted ``LinearSVR`` per output;  n_iter_ : their iterations
    """

    #: what each parameter accepts (``SVR``'s and ``LinearSVR``'s own declarations),
    #: checked when a study config is read
    _parameter_constraints: ClassVar[dict[str, list[Any]]] = {
        "kernel": [Kernel, None],
        "C": SVR._parameter_constraints["C"],
        "epsilon": SVR._parameter_constraints["epsilon"],
        "n_components": [_AT_LEAST_ONE],
        "tol": LinearSVR._parameter_constraints["tol"],
        "max_iter": LinearSVR._parameter_constraints["max_iter"],
        "random_state": ["random_state"],
    }

    def __init__(
        self,
        kernel=None,
        C: float = 1.0,
        epsilon: float = 0.1,
        n_components: int = 1000,
        tol: float = 1e-4,
        max_iter: int = 5000,
        random_state=None,
    ) -> None:
        self.kernel = kernel
        self.C = C
        self.epsilon = epsilon
        self.n_components = n_components
        self.tol = tol
        self.max_iter = max_iter
        self.random_state = random_state

    def fit(self, X, y):
        X, y = validate_data(self, X, y, multi_output=True, y_numeric=True, dtype=np.float64)
        Y, self._single_output = _as_matrix(y)
        seed = check_random_state(self.random_state).randint(np.iinfo(np.int32).max)
        self.features_ = InducingKernelFeatures(
            self.kernel, self.n_components, random_state=seed
        ).fit(X)
        phi = self.features_.transform(X)
        self.estimators_ = [
            LinearSVR(
                C=self.C,
                epsilon=self.epsilon,
                loss="epsilon_insensitive",
                dual=True,
                tol=self.tol,
                max_iter=self.max_iter,
                random_state=seed,
            ).fit(phi, Y[:, j])
            for j in range(Y.shape[1])
        ]
        self.n_iter_ = np.array([svr.n_iter_ for svr in self.estimators_])
        return self

    def predict(self, X):
        check_is_fitted(self)
        X = validate_data(self, X, reset=False, dtype=np.float64)
        coef = np.column_stack([svr.coef_ for svr in self.estimators_])
        intercept = np.array([svr.intercept_[0] for svr in self.estimators_])
        weights = self.features_.normalization_ @ coef
        predictions = self.features_.kernel_times(X, weights) + intercept
        return predictions[:, 0] if self._single_output else predictions


class SparseGPR(_MultiOutputTags, RegressorMixin, BaseEstimator):
    """Subset-of-regressors Gaussian process with hyperparameters learnt on a subset.

    Parameters
    ----------
    kernel : Kernel or None, default=None (the paper's kernel, optimised like GPR's)
    n_inducing : int, default=1000, inducing points of the predictive mean
    n_hyperparameter_samples : int, default=1000, rows the marginal likelihood is
        optimised on
    normalize_y : bool, default=True, as in ``GaussianProcessRegressor``
    random_state : seed of both subsets and of the optimiser's restarts

    Attributes
    ----------
    kernel_ : the learnt kernel;  noise_ : its White noise level s^2 (in normalized units)
    """

    #: what each parameter accepts, checked when a study config is read
    _parameter_constraints: ClassVar[dict[str, list[Any]]] = {
        "kernel": [Kernel, None],
        "n_inducing": [_AT_LEAST_ONE],
        "n_hyperparameter_samples": [_AT_LEAST_ONE],
        "normalize_y": ["boolean"],
        "random_state": ["random_state"],
    }

    def __init__(
        self,
        kernel=None,
        n_inducing: int = 1000,
        n_hyperparameter_samples: int = 1000,
        normalize_y: bool = True,
        random_state=None,
    ) -> None:
        self.kernel = kernel
        self.n_inducing = n_inducing
        self.n_hyperparameter_samples = n_hyperparameter_samples
        self.normalize_y = normalize_y
        self.random_state = random_state

    def fit(self, X, y):
        X, y = validate_data(self, X, y, multi_output=True, y_numeric=True, dtype=np.float64)
        Y, self._single_output = _as_matrix(y)
        rng = check_random_state(self.random_state)
        self.kernel_ = self._learn_kernel(X, Y, rng)
        # k(x) adds the White noise on the diagonal, k(x, x) does not: their difference is
        # the learnt observation noise, whatever the kernel's structure.
        probe = X[:1]
        self.noise_ = float(self.kernel_.diag(probe)[0] - self.kernel_(probe, probe)[0, 0])
        self._y_mean = Y.mean(axis=0) if self.normalize_y else np.zeros(Y.shape[1])
        self._y_std = _safe_std(Y) if self.normalize_y else np.ones(Y.shape[1])
        seed = rng.randint(np.iinfo(np.int32).max)
        self.features_ = InducingKernelFeatures(self.kernel_, self.n_inducing, seed).fit(X)
        self.ridge_ = Ridge(alpha=max(self.noise_, 1e-10), fit_intercept=False).fit(
            self.features_.transform(X), (Y - self._y_mean) / self._y_std
        )
        return self

    def _learn_kernel(self, X: np.ndarray, Y: np.ndarray, rng: np.random.RandomState):
        """The kernel optimised by marginal likelihood on a seeded subset of the rows."""
        size = min(int(self.n_hyperparameter_samples), len(X))
        rows = np.sort(rng.choice(len(X), size=size, replace=False))
        kernel = paper_kernel() if self.kernel is None else clone(self.kernel)
        targets = Y[rows, 0] if Y.shape[1] == 1 else Y[rows]
        gpr = GaussianProcess(
            kernel, normalize_y=self.normalize_y, random_state=rng.randint(2**31 - 1)
        )
        return gpr.fit(X[rows], targets).kernel_

    def predict(self, X):
        check_is_fitted(self)
        X = validate_data(self, X, reset=False, dtype=np.float64)
        coef = self.ridge_.coef_.reshape(-1, self.features_.normalization_.shape[1])
        weights = self.features_.normalization_ @ coef.T
        predictions = self.features_.kernel_times(X, weights) * self._y_std + self._y_mean
        return predictions[:, 0] if self._single_output else predictions


def _safe_std(Y: np.ndarray) -> np.ndarray:
    """Each column's standard deviation, 1 where a column is constant (as scikit-learn's
    GPR does)."""
    std = Y.std(axis=0)
    return np.where(std > 0, std, 1.0)
