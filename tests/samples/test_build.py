"""Samples: forward deltas only within a segment, on the real files and a tiny frame."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from exogen.data.processed import canonical_from_processed
from exogen.data.schema import INPUTS, STATE, TASK_CODES
from exogen.errors import UnknownNameError
from exogen.samples import TARGETS, RowMargin, build_samples
from tests.data.folder_helpers import crafted


@pytest.fixture
def tiny() -> pd.DataFrame:
    # 6 rows; threshold change at row 2, recording join at row 3 -> segments [0,1], [2], [3,4,5]
    return canonical_from_processed(crafted(), source="tiny", participant=1, task="H")


def test_forward_deltas_by_hand(tiny):
    samples = build_samples(tiny)
    assert samples.row.tolist() == [0, 3, 4]  # rows 1, 2 and 5 end their segment
    state = tiny.loc[:, list(STATE)].to_numpy()
    expected = np.vstack([state[1] - state[0], state[4] - state[3], state[5] - state[4]])
    np.testing.assert_array_equal(samples.Y, expected)
    np.testing.assert_array_equal(samples.X, tiny.loc[[0, 3, 4], list(INPUTS)].to_numpy())
    assert samples.input_names == INPUTS
    assert samples.output_names == tuple(f"{s}_delta" for s in STATE)


def test_other_targets_by_hand(tiny):
    state = tiny.loc[:, list(STATE)].to_numpy()
    nxt = build_samples(tiny, target="next_state")
    np.testing.assert_array_equal(nxt.Y, state[[1, 4, 5]])
    backward = build_samples(tiny, target="backward_delta")
    assert backward.row.tolist() == [1, 4, 5]  # a segment's first row has no backward step
    published = tiny.loc[[1, 4, 5], [f"{s}_backward_delta" for s in STATE]].to_numpy()
    np.testing.assert_array_equal(backward.Y, published)
    all12 = build_samples(tiny, target="delta_all")
    values = tiny.loc[:, list(INPUTS)].to_numpy()
    np.testing.assert_array_equal(all12.Y, values[[1, 4, 5]] - values[[0, 3, 4]])
    assert build_samples(tiny, target="next_all").Y.shape == (3, 12)


def test_input_subset_and_unknown_names(tiny):
    samples = build_samples(tiny, inputs="no_integrated_angles")
    assert samples.X.shape[1] == 10 and "elbow_angle" not in samples.input_names
    with pytest.raises(UnknownNameError, match="valid: " + ", ".join(TARGETS)):
        build_samples(tiny, target="sideways")
    with pytest.raises(UnknownNameError, match="input set"):
        build_samples(tiny, inputs="most")


@pytest.mark.parametrize("participant", [1, 2, 3])
@pytest.mark.parametrize("task", TASK_CODES)
def test_real_samples_never_cross_a_segment(pearl, participant, task):
    frame = pearl.load_task(participant, task)
    samples = build_samples(frame)
    assert samples.X.shape[1] == 12 and samples.Y.shape[1] == 4
    assert np.isfinite(samples.X).all() and np.isfinite(samples.Y).all()
    rec = frame["recording"].to_numpy()
    block = frame["block"].to_numpy()
    rows = samples.row
    assert (rec[rows] == rec[rows + 1]).all() and (block[rows] == block[rows + 1]).all()
    # every row but the last of each segment is a sample
    assert len(samples) == len(frame) - frame["block"].nunique()
    state = frame.loc[:, list(STATE)].to_numpy()
    np.testing.assert_allclose(samples.Y, state[rows + 1] - state[rows])
    assert (np.diff(rows) > 0).all()  # time order kept


def test_participant1_lr_join_is_excluded(pearl):
    samples = build_samples(pearl.load_task(1, "LR"))
    assert 14027 not in samples.row  # its forward delta would cross the join
    assert 14028 in samples.row


def test_a_step_at_rest_is_zero_at_a_segments_first_row_and_the_samples_stay(tiny):
    state = tiny.loc[:, list(STATE)].to_numpy()
    plain = build_samples(tiny)
    at_rest = build_samples(tiny, step_at_rest=True)
    assert plain.last_step is None  # no row of margin before: no step without at_rest
    assert at_rest.row.tolist() == plain.row.tolist() == [0, 3, 4]
    np.testing.assert_array_equal(at_rest.X, plain.X)
    np.testing.assert_array_equal(at_rest.Y, plain.Y)
    # rows 0 and 3 start their segments (at rest); row 4 follows row 3
    expected = np.vstack([np.zeros(4), np.zeros(4), state[4] - state[3]])
    np.testing.assert_array_equal(at_rest.last_step, expected)
    skip = build_samples(tiny, margin=RowMargin(before=1, after=1), step_at_rest=True)
    assert skip.row.tolist() == [4]  # with a row back, every sample has a real step
    np.testing.assert_array_equal(skip.last_step, [state[4] - state[3]])
