"""The progress a study reports and the console draws: every step announced before its
first unit (so a display moves from the first second), units reused counted apart, and
one line per step with the time since the start when there is no terminal."""

from __future__ import annotations

import io

from rich.console import Console

import exogen
from exogen.cli.progress import ProgressBars
from exogen.execution.execute import STEPS, Progress

SMALL = {
    "dataset": {"name": "synthetic", "params": {"participants": 1, "blocks": 2}},
    "algorithms": ["knn", "ridge"],
    "tasks": ["H", "V"],
}


def events_of(out):
    seen: list[Progress] = []
    config = exogen.build_config(SMALL)
    exogen.run_study(config, exogen.RunOptions(out=out, n_jobs=1), progress=seen.append)
    return seen


def test_a_study_announces_each_step_before_its_units_and_counts_reused_ones(tmp_path):
    first = events_of(tmp_path / "study")
    steps = list(dict.fromkeys(event.step for event in first))
    assert steps == list(STEPS)  # loading, tuning (ridge's alpha), fitting, analysing, writing
    assert first[0] == Progress("study", 0, 0, 0, "loading")
    fitting = [event for event in first if event.step == "fitting"]
    assert fitting[0].done == 0 and fitting[0].total == 2 * 2 * 5  # announced, then counted
    assert [event.done for event in fitting] == list(range(21))
    assert fitting[-1].reused == 0
    again = [event for event in events_of(tmp_path / "study") if event.step == "fitting"]
    assert again[-1] == Progress("study", 20, 20, 20, "fitting")  # every unit reused


class Clock:
    """A fake clock: 1.5 s pass at every reading."""

    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        self.now += 1.5
        return self.now


def test_without_a_terminal_each_step_is_one_line_with_the_time_since_the_start():
    stream = io.StringIO()
    console = Console(file=stream, force_terminal=False, width=80)
    with ProgressBars(console, show=True, clock=Clock()) as bars:
        bars(Progress("study", 0, 0, 0, "loading"))
        bars(Progress("study", 0, 4, 0, "fitting"))
        for done in range(1, 5):
            bars(Progress("study", done, 4, 1, "fitting"))
        bars(Progress("study", 0, 0, 0, "writing"))
    assert stream.getvalue().splitlines() == [
        "study: loading and checking the data (done at 1.5 s)",
        "study: fitting and scoring, 4 units (at 3.0 s)",
        "study: writing (at 4.5 s)",
        "study: done after 6.0 s",
    ]


def test_bad_input_found_while_loading_leaves_no_progress_line():
    for terminal in (False, True):
        stream = io.StringIO()
        console = Console(file=stream, force_terminal=terminal, width=80)
        try:
            with ProgressBars(console, show=True) as bars:
                bars(Progress("study", 0, 0, 0, "loading"))
                raise ValueError("bad input")
        except ValueError:
            pass
        # a terminal's live bar is drawn, then erased: nothing of it stays on the screen
        shown = stream.getvalue().rsplit("\x1b[2K", 1)[-1]
        assert "loading" not in shown


def test_on_a_terminal_the_bar_counts_the_units_left_to_compute():
    console = Console(file=io.StringIO(), force_terminal=True, width=100)
    with ProgressBars(console, show=True) as bars:
        bars(Progress("study", 0, 10, 0, "fitting"))
        bars(Progress("study", 3, 10, 3, "fitting"))  # three reused from the store
        bars(Progress("study", 5, 10, 3, "fitting"))  # then two computed
        (task,) = bars._bars.tasks
        assert (task.completed, task.total) == (2, 7)
        assert task.description == "study: fitting and scoring, 3 reused"
