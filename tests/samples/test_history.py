"""History features, horizons and the last step: exogen's arrays against loops by hand."""

from __future__ import annotations

import numpy as np
import pytest

from exogen.data.processed import canonical_from_processed
from exogen.data.schema import INPUTS, STATE
from exogen.samples import RowMargin, build_samples, model_inputs
from tests.data.folder_helpers import crafted


@pytest.fixture
def frame():
    # 14 rows: a threshold change at row 6 -> segments rows 0-5 and 6-13
    raw = crafted(n_rows=14, join_at=None, threshold_change_at=6)
    return canonical_from_processed(raw, source="hand", participant=1, task="H")


def by_hand(frame, history, horizon, form):
    """Samples with a loop over rows: every row whose history and horizon stay inside
    its own segment, its inputs and steps back, its delta h steps ahead."""
    segments = [range(0, 6), range(6, 14)]
    values = frame.loc[:, list(INPUTS)].to_numpy()
    state = frame.loc[:, list(STATE)].to_numpy()
    rows, X, Y, last = [], [], [], []
    for segment in segments:
        for t in segment:
            if t - history < segment.start or t + horizon >= segment.stop:
                continue
            features = list(values[t])
            for j in range(1, history + 1):
                step = values[t - j] if form == "lagged" else values[t - j + 1] - values[t - j]
                features += list(step)
            rows.append(t)
            X.append(features)
            Y.append(state[t + horizon] - state[t])
            last.append(state[t] - state[t - 1] if t - 1 >= segment.start else [np.nan] * 4)
    return np.array(rows), np.array(X), np.array(Y), np.array(last)


@pytest.mark.parametrize("form", ["differences", "lagged"])
@pytest.mark.parametrize(("history", "horizon"), [(0, 1), (1, 1), (2, 3), (3, 2)])
def test_lag_matrix_and_horizon_targets_equal_a_hand_loop(frame, history, horizon, form):
    samples = build_samples(frame, history=history, horizon=horizon, history_form=form)
    rows, X, Y, last = by_hand(frame, history, horizon, form)
    np.testing.assert_array_equal(samples.row, rows)
    np.testing.assert_allclose(samples.X, X, rtol=0, atol=1e-15)
    np.testing.assert_allclose(samples.Y, Y, rtol=0, atol=1e-15)
    assert len(samples.input_names) == 12 * (history + 1)
    if history >= 1:
        np.testing.assert_allclose(samples.last_step, last, rtol=0, atol=1e-15)
    else:
        assert samples.last_step is None


def test_one_reach_gives_every_horizon_the_same_rows(frame):
    margin = RowMargin(before=2, after=3)  # segments 0-5 and 6-13: t in [2, 2] and [8, 10]
    rows = {h: build_samples(frame, horizon=h, margin=margin).row.tolist() for h in (1, 2, 3)}
    assert rows[1] == rows[2] == rows[3] == [2, 8, 9, 10]
    with pytest.raises(ValueError, match="shorter than"):
        build_samples(frame, horizon=4, margin=margin)


def test_a_reach_of_one_gives_the_last_step_without_history(frame):
    samples = build_samples(frame, margin=RowMargin(before=1, after=1))
    state = frame.loc[:, list(STATE)].to_numpy()
    np.testing.assert_array_equal(samples.last_step, state[samples.row] - state[samples.row - 1])
    assert samples.X.shape[1] == 12


def test_model_inputs_of_trajectories_equal_those_of_a_frame(frame):
    values = frame.loc[:, list(INPUTS)].to_numpy()
    stack = np.stack([values[0:6], values[6:12]])  # two trajectories of 6 steps
    for form in ("differences", "lagged"):
        at_step = model_inputs(stack, 4, 2, form)
        np.testing.assert_array_equal(at_step, model_inputs(values, np.array([4, 10]), 2, form))
