"""A model's metadata cannot lie: in memory it is read-only and ``save`` derives the file's
from the model's recipe and training record; at load, a file whose metadata was edited
(and its checksum recomputed, as someone who knows the format would) is refused where
the metadata contradicts its own config or the estimator. Model files of format 2
written before the recipe existed (``tests/fixtures/format2_models``, by exogen 0.1.0 at
commit 228140a) still load, and predict what a model fitted now on the same data does.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import exogen
from exogen.data.schema import INPUTS
from exogen.errors import DataError
from exogen.experiments.model_file import METADATA_MEMBER
from tests.experiments.model_archives import SMALL, members_of, small_ridge_file, with_metadata

FORMAT2 = Path(__file__).parents[1] / "fixtures" / "format2_models"


@pytest.fixture(scope="module")
def model_bytes(tmp_path_factory: pytest.TempPathFactory) -> bytes:
    return small_ridge_file(tmp_path_factory.mktemp("model"))


def metadata_of(data: bytes) -> dict:
    return json.loads(members_of(data)[METADATA_MEMBER])


def test_the_metadata_in_memory_is_read_only(tmp_path, model_bytes):
    path = tmp_path / "model.skops"
    path.write_bytes(model_bytes)
    model = exogen.load_model(path)
    with pytest.raises(TypeError):
        model.metadata["algorithm"] = "knn"  # type: ignore[index]
    model.metadata["tasks"].append("E")  # a copy: it never reaches the model
    assert model.metadata["tasks"] == ["H"]
    again = exogen.load_model(model.save(tmp_path / "again.skops"))
    saved = dict(again.metadata)
    assert saved == dict(model.metadata) and saved["tasks"] == ["H"]


def with_config(**fields):
    """An edit of the metadata's config fields too, so that only the estimator can tell."""
    return lambda metadata: {"config": {**metadata["config"], **fields}}


EDITS = {
    "another algorithm": ({"algorithm": "knn"}, "field 'config.algorithms' is ['ridge']"),
    "another algorithm and its config": (
        {"algorithm": "knn", "_config": with_config(algorithms={"knn": {}})},
        "the estimator is a Ridge, not the 'knn' the metadata names",
    ),
    "another horizon": ({"horizon": 5}, "horizon 5 is not among the config's horizons [1]"),
    "another participant": ({"participant": 2}, "field 'config.participants' is [1]"),
    "another participant and its config": (
        {"participant": 2, "_config": with_config(participants=[2])},
        "field 'training_data' holds [(1, 'H')], not participant 2's tasks",
    ),
    "other tasks": ({"tasks": ["V"]}, "field 'config.tasks' is ['H']"),
    "another target": (
        {"target": "delta_all", "outputs": [f"{c}_delta" for c in INPUTS]},
        "field 'config.target' is 'forward_delta'",
    ),
    "another target and its config": (
        {
            "target": "delta_all",
            "outputs": [f"{c}_delta" for c in INPUTS],
            "_config": with_config(target="delta_all"),
        },
        "the estimator predicts 4 output(s); target 'delta_all' predicts 12",
    ),
    "another alpha": ({"resolved_params": {"alpha": 123.0}}, "the estimator's alpha is"),
    "a residual base": (
        {"residual_of": "ridge", "_config": with_config(residual_of="ridge")},
        "the estimator is no residual model of 'ridge'",
    ),
    "more samples than there were": ({"n_train": 10**6}, "n_train 1000000 is more than"),
}


@pytest.mark.parametrize(("changed", "words"), EDITS.values(), ids=EDITS.keys())
def test_metadata_edited_to_say_another_model_is_refused(tmp_path, model_bytes, changed, words):
    changed = dict(changed)
    config = changed.pop("_config", None)
    if config is not None:
        changed |= config(metadata_of(model_bytes))
    path = tmp_path / "edited.skops"
    path.write_bytes(with_metadata(model_bytes, **changed))
    with pytest.raises(DataError) as caught:
        exogen.load_model(path)
    assert words in str(caught.value) and caught.value.file == str(path), str(caught.value)


def test_an_edited_history_with_its_features_is_refused_by_the_estimators_width(
    tmp_path, model_bytes
):
    metadata = metadata_of(model_bytes)
    config = {**metadata["config"], "history": 1}
    features = [*INPUTS, *(f"{name}_diff1" for name in INPUTS)]
    path = tmp_path / "edited.skops"
    path.write_bytes(
        with_metadata(model_bytes, history=1, rows_before=1, features=features, config=config)
    )
    with pytest.raises(
        DataError, match=r"the estimator reads 12 feature\(s\), the metadata names 24"
    ):
        exogen.load_model(path)


@pytest.mark.parametrize("name", ["ridge", "knn_res_same_step", "same_step"])
def test_a_format_2_file_loads_and_predicts_as_a_model_fitted_now(name):
    old = exogen.load_model(FORMAT2 / f"{name}.skops")
    meta = old.metadata
    config = exogen.build_config(meta["config"])
    params = meta["params"]
    now = exogen.fit_model(
        meta["algorithm"], participant=1, tasks=meta["tasks"], config=config, params=params
    )
    assert now.recipe == old.recipe
    frame = exogen.get_dataset("synthetic", **SMALL).load_task(1, "E")
    np.testing.assert_array_equal(
        old.predict(frame)[list(old.outputs)].to_numpy(),
        now.predict(frame)[list(now.outputs)].to_numpy(),
    )
