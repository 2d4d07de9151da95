"""What every command shares: the console, and turning user errors into one clear line."""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any

import typer
from rich.console import Console

from exogen.errors import ExogenError

console = Console()
err_console = Console(stderr=True)


def user_errors(command: Callable[..., Any]) -> Callable[..., Any]:
    """Print an ``ExogenError`` as one line on stderr and exit with status 2."""

    @functools.wraps(command)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return command(*args, **kwargs)
        except ExogenError as exc:
            err_console.print(f"[bold red]error:[/] {exc}", highlight=False, soft_wrap=True)
            raise typer.Exit(code=2) from None

    return wrapper


# ---- the study flags that `exogen study` and `exogen sensitivity` share -----------------

DATASET_FLAG = typer.Option(None, "--dataset", "-d", help="Dataset name.")
ALGORITHMS_FLAG = typer.Option(
    None, "--algorithms", "-a", help="Comma-separated algorithms (default: all available)."
)
PARTICIPANTS_FLAG = typer.Option(
    None, "--participants", "-p", help="Comma-separated participants (default: all)."
)
TASKS_FLAG = typer.Option(None, "--tasks", "-t", help="Comma-separated task codes (default: all).")
N_JOBS_FLAG = typer.Option(None, "--n-jobs", "-j", help="Parallel workers (-1: all).")


def _names(text: str | None) -> list[str] | None:
    return None if text is None else [part.strip() for part in text.split(",") if part.strip()]


def study_overrides(
    *,
    dataset: str | None,
    algorithms: str | None,
    participants: str | None,
    tasks: str | None,
    **values: Any,
) -> dict[str, Any]:
    """Config overrides from the shared flags (comma lists split) and other flag
    ``values``; a flag left out (None) overrides nothing."""
    overrides: dict[str, Any] = {
        **values,
        "dataset": None if dataset is None else {"name": dataset},
        "algorithms": _names(algorithms),
        "participants": _names(participants),
        "tasks": _names(tasks),
    }
    return {key: value for key, value in overrides.items() if value is not None}
