"""A fitted model as an ONNX graph, for a controller outside Python (the ``onnx`` extra).

The graph takes one input, ``features`` (float64, one row per query, the columns
``recipe.feature_names`` names, in that order: what ``FittedModel.predict`` builds from a
frame), and returns ``outputs`` (float64, one column per ``metadata["outputs"]``).

- **ridge**: the pipeline is converted by skl2onnx, with exogen's guarded scaler given as
  the scikit-learn ``StandardScaler`` it equals once fitted (the same mean and scale).
- **knn**: no converter knows the paper's weights ``(1 / (1 + d)) ** p``, so the graph is
  written here with standard ONNX operators: standardize, Euclidean distance to every
  training row, the k smallest (``TopK``), the normalised weights (in log space, as
  ``WeightedKNNRegressor`` computes them) and the weighted mean of the neighbours'
  targets.

Other models (and residual models) are refused with a ``ConfigError`` naming the valid
ones. ``tests/experiments/test_onnx_export.py`` checks that onnxruntime gives the
predictions of the fitted pipeline.
"""

from __future__ import annotations

import copy
from typing import Any

import numpy as np

from exogen.errors import ConfigError
from exogen.models.knn import WeightedKNNRegressor
from exogen.models.recipe import ModelRecipe
from exogen.models.scaling import GuardedStandardScaler

#: the algorithms a model file can be exported from
EXPORTABLE: tuple[str, ...] = ("ridge", "knn")
#: the ONNX operator set of the graphs
OPSET = 18


def to_onnx(estimator: Any, algorithm: str, recipe: ModelRecipe) -> bytes:
    """The serialized ONNX model of a fitted ridge or KNN pipeline (see the module) fed
    as ``recipe`` says."""
    steps = dict(getattr(estimator, "named_steps", {}))
    scaler, last = steps.get("scale"), steps.get("model")
    if algorithm not in EXPORTABLE or not isinstance(scaler, GuardedStandardScaler):
        raise ConfigError(
            f"field 'algorithm': {algorithm!r} has no ONNX export; valid: "
            f"{', '.join(EXPORTABLE)} (without residual_of)"
        )
    _check_installed("onnx" if isinstance(last, WeightedKNNRegressor) else "skl2onnx")
    n_features = recipe.n_features
    if isinstance(last, WeightedKNNRegressor):
        return _knn_graph(scaler, last, n_features)
    return _ridge_graph(scaler, last, n_features)


def _check_installed(module: str) -> None:
    """A missing converter is a one-line ``ConfigError`` saying what to install."""
    import importlib.util

    if importlib.util.find_spec(module) is None:
        raise ConfigError(
            f"ONNX export needs {module}: install the onnx extra (pip install 'exogen[onnx]')"
        )


def _as_standard_scaler(scaler: GuardedStandardScaler) -> Any:
    """scikit-learn's ``StandardScaler`` with the guarded scaler's fitted mean and scale."""
    from sklearn.preprocessing import StandardScaler

    standard = StandardScaler()
    standard.mean_ = scaler.mean_.copy()
    standard.scale_ = scaler.scale_.copy()
    standard.var_ = scaler.scale_**2
    standard.n_features_in_ = scaler.n_features_in_
    standard.n_samples_seen_ = 1
    return standard


def _ridge_graph(scaler: GuardedStandardScaler, ridge: Any, n_features: int) -> bytes:
    """skl2onnx's graph of the pipeline with a ``StandardScaler`` in the scaler's place."""
    from skl2onnx import to_onnx as convert
    from skl2onnx.common.data_types import DoubleTensorType
    from sklearn.linear_model import Ridge
    from sklearn.pipeline import Pipeline

    if not isinstance(ridge, Ridge):
        raise ConfigError("field 'algorithm': the ridge model file holds no Ridge")
    pipeline = Pipeline([("scale", _as_standard_scaler(scaler)), ("model", copy.deepcopy(ridge))])
    graph = convert(
        pipeline,
        initial_types=[("features", DoubleTensorType([None, n_features]))],
        final_types=[("outputs", DoubleTensorType([None, None]))],
        target_opset=OPSET,
    )
    return bytes(graph.SerializeToString())


def _knn_graph(scaler: GuardedStandardScaler, knn: WeightedKNNRegressor, n_features: int) -> bytes:
    """The weighted KNN as standard ONNX operators (see the module)."""
    from onnx import TensorProto, helper, numpy_helper

    train = np.asarray(knn.neighbors_._fit_X, dtype=np.float64)
    targets = np.asarray(knn.y_, dtype=np.float64).reshape(len(train), -1)
    constants = {
        "mean": scaler.mean_,
        "scale": scaler.scale_,
        "train": train,
        "targets": targets,
        "k": np.array([knn.n_neighbors], dtype=np.int64),
        "power": np.array(-float(knn.weight_power)),
        "one": np.array(1.0),
        "axis1": np.array([1], dtype=np.int64),
        "axis2": np.array([2], dtype=np.int64),
    }
    node = helper.make_node
    nodes = [
        node("Sub", ["features", "mean"], ["centred"]),
        node("Div", ["centred", "scale"], ["scaled"]),
        node("Unsqueeze", ["scaled", "axis1"], ["query"]),  # (n, 1, d)
        node("Sub", ["query", "train"], ["difference"]),  # (n, m, d)
        node("ReduceSumSquare", ["difference", "axis2"], ["squared"], keepdims=0),
        node("Sqrt", ["squared"], ["distance"]),  # (n, m)
        node("TopK", ["distance", "k"], ["nearest", "index"], axis=1, largest=0, sorted=1),
        node("Add", ["nearest", "one"], ["one_plus"]),
        node("Log", ["one_plus"], ["log_one_plus"]),
        node("Mul", ["log_one_plus", "power"], ["log_weight"]),
        node("ReduceMax", ["log_weight", "axis1"], ["top"], keepdims=1),
        node("Sub", ["log_weight", "top"], ["shifted"]),
        node("Exp", ["shifted"], ["weight"]),
        node("ReduceSum", ["weight", "axis1"], ["total"], keepdims=1),
        node("Div", ["weight", "total"], ["normalised"]),  # (n, k)
        node("Gather", ["targets", "index"], ["neighbour_y"], axis=0),  # (n, k, o)
        node("Unsqueeze", ["normalised", "axis2"], ["column"]),  # (n, k, 1)
        node("Mul", ["neighbour_y", "column"], ["weighted"]),
        node("ReduceSum", ["weighted", "axis1"], ["outputs"], keepdims=0),
    ]
    graph = helper.make_graph(
        nodes,
        "exogen_weighted_knn",
        [helper.make_tensor_value_info("features", TensorProto.DOUBLE, [None, n_features])],
        [helper.make_tensor_value_info("outputs", TensorProto.DOUBLE, [None, targets.shape[1]])],
        initializer=[numpy_helper.from_array(np.asarray(v), name) for name, v in constants.items()],
    )
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", OPSET)])
    return bytes(model.SerializeToString())
