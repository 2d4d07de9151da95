"""Progress of a study on the console, from the ``Progress`` events the experiments
report when a step starts (loading and checking the data, tuning, fitting, analysing,
writing) and after every unit.

On a terminal: one rich bar per step of each stage (a study, a grid's variant, a choice's
candidate), shown from the step's first second. The bar counts the units computed against
those left to compute: units reused from the store are counted apart (in its label), so
that the estimate of the time left, which rich takes from the measured pace of the bar,
is not thrown by a burst of reused units at the start. Without a terminal (a log, a pipe)
or with ``--no-progress``: one line per step as it starts, with the time since the
first, and a last line with the total; with ``-q``, nothing. The step that loads and
checks the data is where bad input is found, and bad input gets one line: its line is
written only once it is done, and its bar is taken away if it fails.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from types import TracebackType
from typing import TYPE_CHECKING

import typer
from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    TaskID,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)
from rich.progress import Progress as RichProgress

from exogen.cli.common import err_console, is_quiet

if TYPE_CHECKING:  # the execution layer (and scikit-learn) only when a study runs
    from exogen.execution.execute import Progress

#: one flag, not the ``--progress/--no-progress`` pair: the bar is the default, and a pair
#: takes a column of its own in every help table
NO_PROGRESS_FLAG = typer.Option(
    False,
    "--no-progress",
    help="No progress bar: one line per step as it starts instead (for logs).",
)
#: the words of each step on the console
STEP_WORDS = {
    "loading": "loading and checking the data",
    "tuning": "tuning",
    "fitting": "fitting and scoring",
    "analysing": "analysing",
    "writing": "writing",
}


class ProgressBars:
    """A callable for ``progress=`` (see the module). ``clock`` gives the seconds the
    lines print (a test passes a fake one)."""

    def __init__(
        self, console: Console, show: bool, clock: Callable[[], float] = time.perf_counter
    ) -> None:
        self.console, self.clock = console, clock
        quiet = is_quiet()
        self.live = show and console.is_terminal and not quiet
        self.lines = not self.live and not quiet
        self._bars = RichProgress(
            TextColumn("[progress.description]{task.description}"),
            BarColumn(),
            MofNCompleteColumn(),
            TimeElapsedColumn(),
            TextColumn("ETA"),
            TimeRemainingColumn(),
            console=console,
            disable=not self.live,
        )
        self._step: tuple[str, str] | None = None
        self._task: TaskID | None = None
        self._started = clock()

    def __enter__(self) -> ProgressBars:
        self._started = self.clock()
        self._bars.start()
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        value: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        failed_loading = kind is not None and self._step is not None and self._step[1] == "loading"
        if failed_loading and self._task is not None:  # bad input: the error is the only line
            self._bars.remove_task(self._task)
        self._bars.stop()
        if self.lines and self._step is not None and kind is None:
            self._line(f"done after {self._elapsed()}")

    def __call__(self, event: Progress) -> None:
        if (event.stage, event.step) != self._step:
            self._start(event)
        if self._task is not None:
            left = max(event.total - event.reused, 0)
            self._bars.update(
                self._task,
                completed=event.done - event.reused,
                total=left if event.total else None,
                description=self._describe(event),
            )

    def _start(self, event: Progress) -> None:
        """A new step: its bar, or its line (the loading step's once it is done)."""
        if self._task is not None:  # the finished step's bar stays, full
            self._bars.update(self._task, total=1, completed=1)
        if self.lines and self._step is not None and self._step[1] == "loading":
            self._line(f"{STEP_WORDS['loading']} (done at {self._elapsed()})")
        self._step = (event.stage, event.step)
        self._task = self._bars.add_task(self._describe(event), total=event.total or None)
        if self.lines and event.step != "loading":
            units = f", {event.total} units" if event.total else ""
            self._line(f"{STEP_WORDS.get(event.step, event.step)}{units} (at {self._elapsed()})")

    def _describe(self, event: Progress) -> str:
        words = STEP_WORDS.get(event.step, event.step)
        reused = f", {event.reused} reused" if event.reused else ""
        return f"{event.stage}: {words}{reused}"

    def _line(self, text: str) -> None:
        stage = self._step[0] if self._step is not None else ""
        self.console.print(f"{stage}: {text}", highlight=False, markup=False, soft_wrap=True)

    def _elapsed(self) -> str:
        return f"{self.clock() - self._started:.1f} s"


def announce(command: str) -> None:
    """A first line on an interactive terminal, before a command loads its libraries and
    data (seconds, on a cold start): the user sees at once that it runs. Nothing in a
    pipe or a log (where the first real line says it), nor with ``-q``."""
    if err_console.is_terminal and not is_quiet():
        err_console.print(f"exogen {command}: loading ...", style="dim", highlight=False)
