"""The model recipe lays the features out as hand-built arrays say, reads back what it
writes, refuses what contradicts itself, and keeps the unit keys' names.

Answers come from outside the recipe: feature names and floors written out here, a
frame's inputs and steps computed with numpy, and the key fields as units described
them before the recipe existed (``tests/evaluation/test_unit_keys.py`` holds the keys)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from exogen.data.schema import INPUTS, STATE
from exogen.models.recipe import RECIPE_FIELDS, ModelRecipe
from exogen.models.residual import residual_base
from exogen.samples import RowMargin, build_samples
from tests.evaluation.forecast_fakes import blocks_of, canonical_frame

TWO = ("elbow_angle", "biceps_effort")
SAME_STEP = residual_base("same_step")


def residual(**fields) -> ModelRecipe:
    return ModelRecipe(TWO, reads_last_step=True, residual_of=SAME_STEP, **fields)


def test_the_features_are_the_last_step_then_the_inputs_and_their_history():
    recipe = residual(history=2)
    assert recipe.feature_names == (
        "last_step",
        "elbow_angle",
        "biceps_effort",
        "elbow_angle_diff1",
        "biceps_effort_diff1",
        "elbow_angle_diff2",
        "biceps_effort_diff2",
    )
    assert recipe.n_features == 4 + 6  # one last step per state, then 6 inputs
    assert (recipe.layout, recipe.rows_before) == ("last_step+inputs", 2)
    assert ModelRecipe(TWO, reads_inputs=False, reads_last_step=True).rows_before == 1
    assert ModelRecipe(TWO).feature_names == TWO


def test_the_scaler_floor_is_a_unit_per_second_for_a_difference():
    floors = ModelRecipe(TWO, history=1).scale_floor
    assert floors == (0.5, 0.5, 0.5 / 20, 0.5 / 20)
    assert ModelRecipe(TWO, history=1, history_form="lagged").scale_floor is None
    assert ModelRecipe(TWO).scale_floor is None


def frame_of(n: int = 30) -> pd.DataFrame:
    rng = np.random.default_rng(0)
    values = np.cumsum(rng.normal(size=(n, len(INPUTS))), axis=0)
    return canonical_frame(values[:, :4], values[:, 4:], blocks_of([n]))


def test_the_features_of_samples_and_of_trajectories_agree_with_numpy():
    frame, recipe = frame_of(), residual(history=1)
    samples = build_samples(frame, inputs=TWO, history=1, margin=RowMargin(before=1, after=1))
    values = frame.loc[:, list(INPUTS)].to_numpy()
    t = samples.row  # rows with one row of history and one ahead
    states = values[:, [INPUTS.index(s) for s in STATE]]
    columns = values[:, [INPUTS.index(c) for c in TWO]]
    expected = np.hstack([states[t] - states[t - 1], columns[t], columns[t] - columns[t - 1]])
    np.testing.assert_array_equal(recipe.sample_features(samples), expected)
    for k, now in enumerate(t[:5]):
        at = recipe.features_at(values[None, :, :], int(now))
        np.testing.assert_array_equal(at, expected[k : k + 1])


def test_the_features_of_a_frame_need_only_the_rows_before():
    frame, recipe = frame_of(), residual(history=2)
    rows, values = recipe.frame_features(frame)
    assert rows.tolist() == list(range(2, 30))  # the last row too: no row ahead needed
    assert values.shape == (28, recipe.n_features)


@pytest.mark.parametrize(
    "recipe",
    [
        ModelRecipe(TWO),
        ModelRecipe(INPUTS, history=3, history_form="lagged", horizon=5),
        ModelRecipe(TWO, reads_inputs=False, reads_last_step=True),
        residual(history=1),
        ModelRecipe(TWO, residual_of=residual_base("ridge"), target="delta_all"),
    ],
)
def test_a_recipe_reads_back_what_it_writes(recipe):
    written = recipe.to_dict()
    assert tuple(written) == RECIPE_FIELDS
    assert ModelRecipe.from_dict(written) == recipe


@pytest.mark.parametrize(
    ("changed", "words"),
    [
        ({"reads": "everything"}, "field 'reads': 'everything'; valid: inputs, last_step"),
        ({"residual_of": "lasso"}, "field 'residual_of': 'lasso'; valid: same_step, ridge"),
        ({"horizon": True}, "field 'horizon'"),
        ({"horizon": "5"}, "field 'horizon'"),
        ({"features": ["x"]}, "field 'features' does not follow from the inputs"),
        ({"outputs": ["elbow_angle_delta"]}, "1 output(s) for target 'forward_delta'"),
        ({"rows_before": 0}, "rows_before 0 does not follow"),
        ({"reads": "inputs"}, "a residual model of 'same_step' reads the last step"),
        ({"target": "ahead"}, "unknown target 'ahead'"),
        ({"inputs": ["nowhere"]}, "field 'inputs'"),
    ],
)
def test_a_recipe_that_contradicts_itself_is_refused_naming_the_field(changed, words):
    written = {**residual(history=1).to_dict(), **changed}
    with pytest.raises(ValueError) as caught:
        ModelRecipe.from_dict(written)
    assert words in str(caught.value)


def test_the_key_fields_are_the_names_units_were_described_with():
    assert residual(history=1, horizon=5).key_fields() == {
        "horizon": 5,
        "features": "last_step+inputs",
        "history": 1,
        "history_form": "differences",
        "input_columns": ["elbow_angle", "biceps_effort"],
        "scale_floor": [0.5, 0.5, 0.025, 0.025],
        "residual_of": "same_step",
    }
    assert "residual_of" not in ModelRecipe(TWO).key_fields()  # described only when set


def test_a_residual_model_is_named_with_its_base():
    assert residual().result_name("knn") == "knn_res_same_step"
    assert ModelRecipe(TWO).result_name("knn") == "knn"
