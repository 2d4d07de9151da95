"""Input standardization that does not blow up near-constant columns.

The study standardizes inputs on the training split only (``docs/protocol.md``). A plain
``StandardScaler`` divides every column by its training standard deviation, which is
harmful when a column is almost constant in the training task but not in the others: on
the real recordings, participant 3's biceps effort has a standard deviation of 0.01 to
0.08 (in effort units, whose quantum is 1) in four of the six tasks. Divided by that, a
row of another task with an ordinary effort of 20 lands thousands of standard deviations
away, and linear, MLP and local-linear models extrapolate to absurd predictions there.

``GuardedStandardScaler`` therefore only *centres* a column whose training standard
deviation is below ``min_std`` (given in input units; the default 0.5 is half the sEMG
effort quantum), and standardizes the others as usual. The columns left unscaled are
listed in ``unscaled_columns_`` (and ``unscaled_feature_names_`` when fitted on a
DataFrame) so a study can report them.
"""

from __future__ import annotations

import numpy as np
from sklearn.base import BaseEstimator, OneToOneFeatureMixin, TransformerMixin
from sklearn.utils.validation import check_is_fitted, validate_data

#: the default floor, in input units: half the sEMG effort quantum
DEFAULT_MIN_STD = 0.5
# A standard deviation this small relative to the column's magnitude is rounding noise of
# a constant column; such a column is never divided, whatever min_std says.
_CONSTANT_RTOL = 10 * np.finfo(np.float64).eps


class GuardedStandardScaler(OneToOneFeatureMixin, TransformerMixin, BaseEstimator):
    """Centre every column; divide by the training standard deviation only where it is at
    least ``min_std``.

    Parameters
    ----------
    min_std : float, default=0.5
        Columns whose training standard deviation (population, ``ddof=0``) is below this
        value, in input units, are centred but not scaled. ``0`` gives a plain
        ``StandardScaler`` (constant columns are still only centred).
    column_min_std : tuple of float, default=None
        One such value per column instead (inputs in different units: a history
        difference per 50 ms step is 20 times smaller than the rate it measures).

    Attributes
    ----------
    mean_ : ndarray of shape (n_features,)
    scale_ : ndarray of shape (n_features,)
        The divisor of each column: its standard deviation, or 1 where it was left unscaled.
    unscaled_columns_ : ndarray of int
        Indices of the columns that were only centred.
    unscaled_feature_names_ : ndarray of str
        Their names; only set when fitted on data with column names (``feature_names_in_``).
    """

    def __init__(
        self, min_std: float = DEFAULT_MIN_STD, column_min_std: tuple[float, ...] | None = None
    ):
        self.min_std = min_std
        self.column_min_std = column_min_std

    def fit(self, X, y=None):
        X = validate_data(self, X, dtype=np.float64, reset=True)
        floor = self._floor(X.shape[1])
        self.mean_ = X.mean(axis=0)
        std = X.std(axis=0)
        constant = std <= _CONSTANT_RTOL * np.maximum(1.0, np.abs(self.mean_))
        unscaled = constant | (std < floor)
        self.scale_ = np.where(unscaled, 1.0, std)
        self.unscaled_columns_ = np.flatnonzero(unscaled)
        if hasattr(self, "feature_names_in_"):
            self.unscaled_feature_names_ = self.feature_names_in_[self.unscaled_columns_]
        elif hasattr(self, "unscaled_feature_names_"):
            del self.unscaled_feature_names_
        return self

    def _floor(self, n_features: int) -> np.ndarray:
        """The smallest standard deviation that is scaled, per column."""
        values: float | tuple[float, ...] = self.min_std
        if self.column_min_std is not None:
            values = tuple(self.column_min_std)
            if len(values) != n_features:
                raise ValueError(
                    f"column_min_std has {len(values)} values for {n_features} columns"
                )
        floor = np.broadcast_to(np.asarray(values, dtype=np.float64), (n_features,))
        if not np.all(np.isfinite(floor)) or np.any(floor < 0):
            raise ValueError(f"min_std must be a finite number >= 0 per column, got {values!r}")
        return floor

    def transform(self, X):
        check_is_fitted(self)
        X = validate_data(self, X, dtype=np.float64, reset=False)
        return (X - self.mean_) / self.scale_

    def inverse_transform(self, X):
        check_is_fitted(self)
        X = validate_data(self, X, dtype=np.float64, reset=False)
        return X * self.scale_ + self.mean_
