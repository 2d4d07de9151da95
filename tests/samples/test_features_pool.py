"""``build_features`` (what a fitted model is fed) and ``pool`` (several tasks as one
training set), against values written out by hand."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from exogen.data.schema import INPUTS, STATE
from exogen.samples import Samples, build_features, pool


def hand_frame() -> pd.DataFrame:
    """Five rows: one recording, a threshold block change before row 3; input c of row t
    is 10 * c + t, so every step of every input is 1."""
    values = {name: [10.0 * c + t for t in range(5)] for c, name in enumerate(INPUTS)}
    return pd.DataFrame(
        {**values, "recording": [0] * 5, "block": [0, 0, 0, 1, 1], "row": np.arange(5)}
    )


def test_features_with_lagged_history_skip_rows_without_it():
    built = build_features(hand_frame(), history=1, history_form="lagged")
    # block 0 is rows 0-2 and block 1 rows 3-4: the first row of each has no history
    assert built.row.tolist() == [1, 2, 4]
    elbow = INPUTS.index("elbow_angle")
    assert built.X[:, elbow].tolist() == [1.0, 2.0, 4.0]
    assert built.X[:, len(INPUTS) + elbow].tolist() == [0.0, 1.0, 3.0]
    assert built.input_names[len(INPUTS)] == "elbow_angle_lag1"
    assert built.last_step.shape == (3, len(STATE))
    assert (built.last_step == 1.0).all()


def test_features_without_history_take_every_row_and_no_last_step_before_the_first():
    built = build_features(hand_frame(), target="delta_all")
    assert built.row.tolist() == [0, 1, 2, 3, 4]
    assert built.X.shape == (5, len(INPUTS))
    assert np.isnan(built.last_step[0]).all()
    assert built.last_step.shape == (5, len(INPUTS))
    assert (built.last_step[1:] == 1.0).all()


def samples(task: str, segment: list[int], last_step: bool = True) -> Samples:
    n = len(segment)
    X = np.arange(n * 2, dtype=float).reshape(n, 2)
    return Samples(
        X=X,
        Y=X[:, :1] * 10,
        input_names=("a", "b"),
        output_names=("y",),
        segment=np.array(segment),
        row=np.arange(n),
        participant=1,
        task=task,
        last_step=X[:, :1] if last_step else None,
    )


def test_pooled_tasks_keep_their_own_segments_and_rows():
    pooled = pool([samples("H", [0, 0, 1]), samples("V", [0, 1])])
    assert pooled.segment.tolist() == [0, 0, 1, 2, 3]
    assert pooled.row.tolist() == [0, 1, 2, 0, 1]
    assert pooled.X[:, 0].tolist() == [0.0, 2.0, 4.0, 0.0, 2.0]
    assert pooled.Y[:, 0].tolist() == [0.0, 20.0, 40.0, 0.0, 20.0]
    assert pooled.task == "H+V"
    assert pooled.last_step is not None and len(pooled.last_step) == 5


def test_pooling_drops_a_last_step_that_one_task_lacks_and_refuses_other_names():
    assert pool([samples("H", [0]), samples("V", [0], last_step=False)]).last_step is None
    other = samples("V", [0])
    renamed = Samples(**{**other.__dict__, "input_names": ("a", "c")})
    with pytest.raises(ValueError, match="same inputs and outputs"):
        pool([samples("H", [0]), renamed])
