"""Our own estimator classes follow the scikit-learn estimator contract."""

from __future__ import annotations

from sklearn.linear_model import Ridge
from sklearn.utils.estimator_checks import parametrize_with_checks

from exogen.models import GuardedStandardScaler, MultiOutputKernelSVR, WeightedKNNRegressor
from exogen.models.gpr import GaussianProcess
from exogen.models.inducing import InducingKernelFeatures
from exogen.models.references import SameStepRegressor, ZeroDeltaRegressor
from exogen.models.residual import ResidualRegressor
from exogen.models.scalable import NystroemSVR, SparseGPR


@parametrize_with_checks(
    [
        GuardedStandardScaler(),
        WeightedKNNRegressor(),
        MultiOutputKernelSVR(),
        ZeroDeltaRegressor(),
        SameStepRegressor(),
        InducingKernelFeatures(n_components=20),
        NystroemSVR(),
        SparseGPR(n_inducing=20, n_hyperparameter_samples=20),
        GaussianProcess(),
        ResidualRegressor(WeightedKNNRegressor(), SameStepRegressor(), reference_columns=None),
        ResidualRegressor(Ridge(), Ridge()),
    ],
)
def test_sklearn_compatible(estimator, check):
    check(estimator)
