"""Regressors by name, as scikit-learn estimators (see ``exogen.models.registry``)."""

from exogen.models.kernels import paper_kernel
from exogen.models.knn import WeightedKNNRegressor
from exogen.models.scaling import GuardedStandardScaler
from exogen.models.svr import MultiOutputKernelSVR

# isort: split
# The registry imports exogen.models.lwpr, which may import the estimators above from here.
from exogen.models.registry import (
    MODELS,
    ModelSpec,
    build_model,
    get_spec,
    model_names,
)

__all__ = [
    "MODELS",
    "GuardedStandardScaler",
    "ModelSpec",
    "MultiOutputKernelSVR",
    "WeightedKNNRegressor",
    "build_model",
    "get_spec",
    "model_names",
    "paper_kernel",
]
