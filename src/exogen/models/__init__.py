"""Regressors by name, as scikit-learn estimators (see ``exogen.models.registry``)."""

from exogen.models.kernels import paper_kernel
from exogen.models.knn import WeightedKNNRegressor
from exogen.models.registry import (
    MODELS,
    ModelSpec,
    build_model,
    display_name,
    get_spec,
    learned_names,
    model_names,
)
from exogen.models.scaling import GuardedStandardScaler
from exogen.models.svr import MultiOutputKernelSVR

__all__ = [
    "MODELS",
    "GuardedStandardScaler",
    "ModelSpec",
    "MultiOutputKernelSVR",
    "WeightedKNNRegressor",
    "build_model",
    "display_name",
    "get_spec",
    "learned_names",
    "model_names",
    "paper_kernel",
]
