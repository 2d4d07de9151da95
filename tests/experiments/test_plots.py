"""``exogen plot``'s figures of a fitted model on the synthetic MyoPro, against answers
computed without its code: the coverage it plots is the share of recorded changes (read
from the frame) within the predicted change +- the half-width the model file carries;
a rollout of constant velocity continues the last recorded step, as by hand; a
rollout's band is that half-width around each simulated state."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from exogen.config.study import build_config
from exogen.data.schema import STATE
from exogen.datasets import resolve_dataset
from exogen.errors import ConfigError, DataError
from exogen.experiments.fitted import FittedModel, fit_model
from exogen.experiments.plots import model_figures
from exogen.experiments.recorded_rollout import recorded_rollout

#: 2 threshold blocks of 250 rows per task (the OOD flag's level needs 19 calibration
#: samples in half a held-out fold)
SMALL = {"participants": 1, "blocks": 2, "block_rows": 250}
LEVELS = [0.5, 0.8, 0.9]


def config(**fields):
    raw = {"dataset": {"name": "synthetic", "params": SMALL}, "selection": {"kind": "all"}}
    return build_config({**raw, **fields})


@pytest.fixture(scope="module")
def calibrated() -> FittedModel:
    return fit_model(
        "ridge", participant=1, tasks=["H", "V"], config=config(intervals=LEVELS, history=1)
    )


@pytest.fixture(scope="module")
def frame() -> pd.DataFrame:
    return resolve_dataset("synthetic", SMALL).load_task(1, "E")


def recorded_changes(frame: pd.DataFrame) -> np.ndarray:
    """Each row's state one row later in its (recording, block), minus its own."""
    later = frame.groupby(["recording", "block"], sort=False)[list(STATE)].shift(-1)
    return later.to_numpy() - frame[list(STATE)].to_numpy()


def test_the_plotted_coverage_is_the_share_of_recorded_changes_within_the_half_width(
    calibrated, frame
):
    figures = model_figures(calibrated, frame, "t")
    assert set(figures.drawn) == {"trajectories", "rollout", "reliability"}
    predicted = calibrated.predict(frame)[list(calibrated.outputs)].to_numpy()
    truth = recorded_changes(frame)
    counted = np.isfinite(predicted).all(axis=1) & np.isfinite(truth).all(axis=1)
    widths = calibrated.metadata["calibration"]["half_widths"]
    _, *lines = figures.drawn["reliability"].axes[0].get_lines()
    assert len(lines) == len(STATE)
    for j, line in enumerate(lines):
        assert line.get_label().startswith(STATE[j])
        assert list(line.get_xdata()) == LEVELS
        inside = [
            np.abs(truth[counted, j] - predicted[counted, j]) <= widths[str(level)][j]
            for level in LEVELS
        ]
        np.testing.assert_allclose(line.get_ydata(), [share.mean() for share in inside])
    # 496 rows have a prediction and a recorded change: 2 blocks of 250, less a row of
    # history and a row ahead in each
    assert counted.sum() == 496 and f"(n = {496:,})" in lines[0].get_label()


def test_the_trajectories_are_the_recorded_and_predicted_states(calibrated, frame):
    figures = model_figures(calibrated, frame, "t")
    table = calibrated.predict(frame)
    changes = recorded_changes(frame)
    for j, axis in enumerate(figures.drawn["trajectories"].axes):
        recorded, predicted = axis.get_lines()
        np.testing.assert_array_equal(recorded.get_xdata(), frame["row"].to_numpy() / 20)
        # the state one row later, read from the frame
        expected = frame[STATE[j]].to_numpy() + changes[:, j]
        np.testing.assert_allclose(recorded.get_ydata(), expected, rtol=1e-12)
        output = table[calibrated.outputs[j]].to_numpy()
        np.testing.assert_allclose(
            predicted.get_ydata(), frame[STATE[j]].to_numpy() + output, rtol=1e-12
        )


def test_the_rollout_band_is_the_carried_half_width_around_each_simulated_state(calibrated, frame):
    figures = model_figures(calibrated, frame, "t", start=60, steps=10)
    rollout = recorded_rollout(calibrated, frame, 60, 10)
    widths = calibrated.metadata["calibration"]["half_widths"]
    ahead = rollout["simulated"].to_numpy()
    for j, axis in enumerate(figures.drawn["rollout"].axes):
        bands = axis.collections
        assert len(bands) == len(LEVELS)
        centre = rollout[f"simulated_{STATE[j]}"].to_numpy()[ahead]
        for band, level in zip(bands, sorted(LEVELS, reverse=True), strict=True):
            vertices = band.get_paths()[0].vertices
            top = [
                vertices[np.isclose(vertices[:, 0], t), 1].max() for t in rollout["time_s"][ahead]
            ]
            np.testing.assert_allclose(top, centre + widths[str(level)][j], rtol=1e-12)


def test_a_constant_velocity_rollout_continues_the_last_recorded_step(frame):
    """From row 60 (x0: rows 59 and 60, the history constant velocity reads), 12 steps
    of x[60] + k (x[60] - x[59]); beside them the states recorded at rows 59 to 72."""
    velocity = fit_model("same_step", participant=1, tasks=["H"], config=config())
    rollout = recorded_rollout(velocity, frame, 60, 12)
    states = frame.set_index("row")[list(STATE)]
    assert rollout["row"].tolist() == list(range(59, 73))
    assert rollout["simulated"].tolist() == [False, False] + [True] * 12
    step = states.loc[60].to_numpy() - states.loc[59].to_numpy()
    expected = states.loc[60].to_numpy() + np.arange(-1, 13)[:, None] * step
    simulated = rollout[[f"simulated_{s}" for s in STATE]].to_numpy()
    np.testing.assert_allclose(simulated, expected, rtol=1e-12, atol=1e-9)
    recorded = rollout[[f"recorded_{s}" for s in STATE]].to_numpy()
    np.testing.assert_array_equal(recorded, states.loc[59:72].to_numpy())


def test_the_default_start_is_the_first_row_with_history(calibrated, frame):
    rollout = recorded_rollout(calibrated, frame, None, 5)
    assert rollout["row"].tolist() == list(range(0, 7))  # history 1: rows 0, 1 given


@pytest.mark.parametrize(
    ("start", "steps", "kind", "words"),
    [
        (5000, 10, ConfigError, "--start: row 5000 is not in the recording; its rows run from 0"),
        (0, 10, ConfigError, "--start: row 0 lacks the 1 row(s) before it"),
        (245, 10, ConfigError, "or the 10 after it in its threshold block"),
        (None, 0, ConfigError, "--steps: a rollout takes at least 1 step; got 0"),
        (None, 400, DataError, "no threshold block holds the 402 rows a rollout of 400 steps"),
    ],
)
def test_a_rollout_that_does_not_fit_in_a_block_is_one_line(
    calibrated, frame, start, steps, kind, words
):
    with pytest.raises(kind, match=words.replace("(", r"\(").replace(")", r"\)")):
        recorded_rollout(calibrated, frame, start, steps)


def test_a_model_without_intervals_or_of_another_horizon_draws_what_it_can(frame):
    plain = fit_model("ridge", participant=1, tasks=["H"], config=config(horizons=[5]))
    figures = model_figures(plain, frame, "t")
    assert set(figures.drawn) == {"trajectories"}
    assert figures.notes == (
        "no rollout: the model predicts forward_delta at horizon 5; a rollout feeds a model "
        "of the one-step state changes (forward_delta, horizon 1) its own states",
        "no reliability diagram: the model carries no intervals (fit it with --intervals, "
        "e.g. 0.5,0.8,0.9)",
    )
    with pytest.raises(ConfigError, match="--start, --steps: no rollout"):
        model_figures(plain, frame, "t", start=60)


def test_a_width_learned_per_row_draws_no_band_around_the_rollout_and_says_why(frame):
    """One width per state is what a band draws; a learned width has one per row, so the
    rollout has none (and the note says so), while the reliability diagram still reads
    the per-row intervals."""
    learned = fit_model(
        "ridge",
        participant=1,
        tasks=["H", "V"],
        config=config(
            intervals=[0.9],
            history=1,
            interval_calibration={"kind": "cross_task", "scale": "learned"},
        ),
    )
    figures = model_figures(learned, frame, "t", start=60, steps=10)
    assert all(not axis.collections for axis in figures.drawn["rollout"].axes)
    assert any("learned per row" in note for note in figures.notes)
    assert "reliability" in figures.drawn
