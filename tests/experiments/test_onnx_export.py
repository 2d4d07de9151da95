"""ONNX export of ridge and KNN (the ``onnx`` extra): onnxruntime's predictions of the
exported graph are the fitted pipeline's (scikit-learn's Ridge, exogen's KNN), on rows
unlike the training data, and other models are refused naming the valid ones."""

from __future__ import annotations

import numpy as np
import pytest

import exogen
from exogen.errors import ConfigError
from tests.conftest import require

SMALL = {"participants": 1, "blocks": 2, "block_rows": 60}


def fitted(name: str, **params):
    config = exogen.build_config({"dataset": {"name": "synthetic", "params": SMALL}, "history": 1})
    return exogen.fit_model(name, participant=1, tasks=["H", "V"], config=config, params=params)


@pytest.mark.parametrize(
    ("name", "params", "tolerance"),
    [
        ("ridge", {"alpha": 1.0}, 0.0),
        ("knn", {"n_neighbors": 5, "weight_power": 1.0}, 1e-12),
        ("knn", {"n_neighbors": 3, "weight_power": 40.0}, 1e-12),
    ],
)
def test_onnxruntime_predicts_what_the_pipeline_does(tmp_path, name, params, tolerance):
    require("skl2onnx", "ONNX export")
    ort = require("onnxruntime", "running the exported graph")
    model = fitted(name, **params)
    path = model.export_onnx(tmp_path / f"{name}.onnx")
    session = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    X = np.random.default_rng(0).normal(size=(40, len(model.metadata["features"])))
    X[0] = 0.0
    (got,) = session.run(["outputs"], {"features": X})
    expected = model.estimator.predict(X)
    assert got.shape == expected.shape == (40, len(model.outputs))
    np.testing.assert_allclose(got, expected, rtol=tolerance, atol=tolerance)


def test_a_model_without_an_export_is_refused_naming_the_valid_ones(tmp_path):
    model = fitted("same_step")
    with pytest.raises(ConfigError, match=r"'same_step' has no ONNX export; valid: ridge, knn"):
        model.export_onnx(tmp_path / "same_step.onnx")
    assert not (tmp_path / "same_step.onnx").exists()


def test_without_the_converter_the_error_says_what_to_install(tmp_path, monkeypatch):
    import importlib.util

    model = fitted("ridge", alpha=1.0)
    real = importlib.util.find_spec
    monkeypatch.setattr(
        importlib.util, "find_spec", lambda name, *a: None if name == "skl2onnx" else real(name)
    )
    with pytest.raises(ConfigError, match=r"needs skl2onnx: .*pip install 'exogen\[onnx\]'"):
        model.export_onnx(tmp_path / "ridge.onnx")
