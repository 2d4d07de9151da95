"""Progress of a study on the console: a rich bar per stage (a study, or one variant of
a grid), drawn from the ``Progress`` events the experiments report after every unit."""

from __future__ import annotations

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
    False, "--no-progress", help="No progress bar: one line per stage instead (for logs)."
)


class ProgressBars:
    """A callable for ``progress=``: one bar per stage; with ``show`` False, one line per
    stage instead (for logs); with ``-q``, nothing."""

    def __init__(self, console: Console, show: bool) -> None:
        self.console, self.show = console, show
        self._bars = RichProgress(
            TextColumn("[progress.description]{task.description}"),
            BarColumn(),
            MofNCompleteColumn(),
            TimeElapsedColumn(),
            TextColumn("ETA"),
            TimeRemainingColumn(),
            console=console,
            disable=not show or is_quiet(),
        )
        self._stage: str | None = None
        self._task: TaskID | None = None

    def __enter__(self) -> ProgressBars:
        self._bars.start()
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        value: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        self._bars.stop()

    def __call__(self, event: Progress) -> None:
        if event.stage != self._stage:
            self._stage = event.stage
            self._task = self._bars.add_task(event.stage, total=event.total)
            if not self.show and event.stage != "study" and not is_quiet():
                self.console.print(event.stage, highlight=False, markup=False, soft_wrap=True)
        assert self._task is not None
        self._bars.update(
            self._task,
            completed=event.done,
            total=event.total,
            description=f"{event.stage} ({event.reused} reused)",
        )


def announce(command: str) -> None:
    """A first line on an interactive terminal, before a command loads its libraries and
    data (seconds, on a cold start): the user sees at once that it runs. Nothing in a
    pipe or a log (where the first real line says it), nor with ``-q``."""
    if err_console.is_terminal and not is_quiet():
        err_console.print(f"exogen {command}: loading ...", style="dim", highlight=False)
