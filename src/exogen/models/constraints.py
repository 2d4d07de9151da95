"""What each parameter of a library regressor accepts, for a library that does not say.

scikit-learn estimators declare their parameters' valid values in
``_parameter_constraints`` (scikit-learn's own constraint language:
``sklearn.utils._param_validation``), and exogen's own estimators do the same. XGBoost's
scikit-learn wrapper declares nothing and checks its values only inside ``fit`` (minutes
into a study, in a worker), so its documented ranges are declared here, for the
parameters a study is likely to set; the registry hands them to the config check
(``exogen.config.model_params``). A parameter missing here is still passed on, and
XGBoost checks it when it fits.
"""

from __future__ import annotations

from numbers import Integral, Real
from typing import Any

from sklearn.utils._param_validation import Interval, StrOptions

_POSITIVE_INT = Interval(Integral, 1, None, closed="left")
_NON_NEGATIVE_INT = Interval(Integral, 0, None, closed="left")
_NON_NEGATIVE = Interval(Real, 0, None, closed="left")
_SHARE = Interval(Real, 0, 1, closed="right")  # (0, 1]: a share of rows or columns

#: XGBoost's documented ranges (https://xgboost.readthedocs.io/en/stable/parameter.html);
#: None means the library's own default
XGBOOST_CONSTRAINTS: dict[str, list[Any]] = {
    "n_estimators": [_POSITIVE_INT, None],
    "max_depth": [_NON_NEGATIVE_INT, None],
    "max_leaves": [_NON_NEGATIVE_INT, None],
    "max_bin": [Interval(Integral, 2, None, closed="left"), None],
    "learning_rate": [Interval(Real, 0, 1, closed="both"), None],
    "gamma": [_NON_NEGATIVE, None],
    "min_child_weight": [_NON_NEGATIVE, None],
    "max_delta_step": [_NON_NEGATIVE, None],
    "subsample": [_SHARE, None],
    "colsample_bytree": [_SHARE, None],
    "colsample_bylevel": [_SHARE, None],
    "colsample_bynode": [_SHARE, None],
    "reg_alpha": [_NON_NEGATIVE, None],
    "reg_lambda": [_NON_NEGATIVE, None],
    "num_parallel_tree": [_POSITIVE_INT, None],
    "booster": [StrOptions({"gbtree", "gblinear", "dart"}), None],
    "tree_method": [StrOptions({"auto", "exact", "approx", "hist"}), None],
    "n_jobs": [Integral, None],
    "random_state": ["random_state"],
}
