"""Our own estimator classes follow the scikit-learn estimator contract."""

from __future__ import annotations

from sklearn.utils.estimator_checks import parametrize_with_checks

from exogen.models import GuardedStandardScaler, MultiOutputKernelSVR, WeightedKNNRegressor
from exogen.models.references import SameStepRegressor, ZeroDeltaRegressor


@parametrize_with_checks(
    [
        GuardedStandardScaler(),
        WeightedKNNRegressor(),
        MultiOutputKernelSVR(),
        ZeroDeltaRegressor(),
        SameStepRegressor(),
    ],
)
def test_sklearn_compatible(estimator, check):
    check(estimator)
