"""What every command shares: the console, logging, list flags, JSON output, and turning
user errors into one clear line and a documented exit status."""

from __future__ import annotations

import functools
import inspect
import json
import logging
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import typer
from rich.console import Console
from rich.logging import RichHandler
from typer.core import TyperGroup

from exogen.cli.crash import EXIT_BUG, bug_line, saved_traceback
from exogen.cli.suggestions import option_suggestion, with_suggestion
from exogen.errors import ConfigError, DataError, ExogenError

console = Console()
err_console = Console(stderr=True)

#: the exit statuses of every command (``exogen --help`` shows them)
EXIT_USAGE = 2
EXIT_DATA = 3
EXIT_CHECK_FAILED = 4
EXIT_INTERRUPTED = 130
#: 128 + 15, as a shell reports a process ended by SIGTERM
EXIT_TERMINATED = 143
EXIT_STATUSES = (
    "Exit status: 0 done; 1 an internal error (a bug in exogen: one line names the file "
    "its traceback was saved to); 2 usage or config error (bad flag, config value or name, a "
    "folder that is not a study's, or a write the system refused: a full disk); "
    "3 data error (an unusable recording or results file); 4 a check failed "
    "(`exogen data quality` found an unusable file, `exogen data check-processing` a column "
    "over tolerance); 130 interrupted (Ctrl-C; a study or sensitivity run resumes where it "
    "stopped when run again); 143 terminated (SIGTERM; the same)."
)

VERBOSE_FLAG = typer.Option(
    0,
    "--verbose",
    "-v",
    count=True,
    metavar="",
    help="More log messages: -v the command's arguments and time when it ends, -vv also "
    "the library versions (a counted flag: it takes no value).",
)
_log = logging.getLogger("exogen")
QUIET_FLAG = typer.Option(
    False,
    "--quiet",
    "-q",
    metavar="",
    help="Only errors and the result: no progress bars or log messages.",
)


def setup_logging(verbose: int, quiet: bool) -> None:
    """Standard logging to stderr through rich's handler: warnings by default, ``-v`` info,
    ``-vv`` debug, ``-q`` errors only."""
    level = (
        logging.ERROR
        if quiet
        else {0: logging.WARNING, 1: logging.INFO}.get(verbose, logging.DEBUG)
    )
    handler = RichHandler(console=err_console, show_path=False, show_time=False)
    # on the handler too: a library that sets its own logger's level (dask.distributed
    # logs at INFO) still reaches this handler, and must not print under ``-q``
    handler.setLevel(level)
    logging.basicConfig(level=level, format="%(message)s", handlers=[handler], force=True)


def is_quiet() -> bool:
    """Whether ``-q`` was given (commands drop their progress bars)."""
    return logging.getLogger().getEffectiveLevel() >= logging.ERROR


class Terminated(BaseException):
    """SIGTERM, raised where the main thread is, so that every ``finally`` runs (a study's
    lock and its pid file released, a folder being built removed, loky's workers and
    their semaphores shut down) before the process exits with status 143. Default
    handling would end it at once, leaving them behind."""


def _raise_terminated(signum: int, frame: Any) -> None:
    raise Terminated


#: whether a command is the whole process (``exogen``, ``python -m exogen``: set by
#: ``exogen.cli.main.run``) rather than run inside another Python program (a test run, a
#: notebook), to which a SIGTERM belongs as well
_whole_process = False


def run_as_whole_process() -> None:
    """Called by the console script: a SIGTERM ends the command with status 143 and
    nothing else (inside another program it is handed on to that program too)."""
    global _whole_process
    _whole_process = True


def _hand_on_sigterm() -> None:
    """Inside another program, once the command has cleaned up: the SIGTERM again, to
    the handler that was there before the command (the program's own, or the default,
    which ends the process), so that a test run or a notebook stops as it would have
    without the command; a command returning 143 instead would swallow the signal."""
    if not _whole_process and threading.current_thread() is threading.main_thread():
        signal.raise_signal(signal.SIGTERM)


@contextmanager
def _terminable() -> Iterator[None]:
    """SIGTERM as ``Terminated`` for the block (in the main thread only: another thread
    cannot set a signal handler)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGTERM, _raise_terminated)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _exit_status(error: ExogenError) -> int:
    return EXIT_DATA if isinstance(error, DataError) else EXIT_USAGE


def command(*, resumable: bool = False) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
    """Make a function a command: it gains ``-v/--verbose`` and ``-q/--quiet``; an
    ``ExogenError`` prints as one line on stderr and exits 2 (3 for a ``DataError``); Ctrl-C
    exits 130 with one line (saying the run can be resumed when ``resumable``); SIGTERM
    ends it by the signal once every ``finally`` has run (``Terminated``)."""

    def decorate(function: Callable[..., Any]) -> Callable[..., Any]:
        @functools.wraps(function)
        def wrapper(*args: Any, verbose: int = 0, quiet: bool = False, **kwargs: Any) -> Any:
            setup_logging(verbose, quiet)
            started = time.perf_counter()
            try:
                with _terminable():
                    result = function(*args, **kwargs)
                _log_done(function.__name__, kwargs, time.perf_counter() - started)
                return result
            except Terminated:
                # through the interpreter's normal exit, so that loky's workers and their
                # semaphores are released too (a process ended by the signal itself
                # leaves them to the resource tracker, which warns of leaked semlocks)
                err_console.print("terminated", highlight=False, soft_wrap=True)
                _hand_on_sigterm()
                raise typer.Exit(code=EXIT_TERMINATED) from None
            except ExogenError as exc:
                message = with_suggestion(str(exc))
                err_console.print(f"[bold red]error:[/] {message}", highlight=False, soft_wrap=True)
                raise typer.Exit(code=_exit_status(exc)) from None
            except KeyboardInterrupt:
                resume = "; run the same command again to resume" if resumable else ""
                err_console.print(f"interrupted{resume}", highlight=False, soft_wrap=True)
                raise typer.Exit(code=EXIT_INTERRUPTED) from None
            except (typer.Exit, typer.Abort):
                raise
            except Exception as exc:
                if _is_usage_error(exc):  # typer's own (a bad parameter): one line in main
                    raise
                raise typer.Exit(code=report_bug(exc)) from None

        _add_verbosity_flags(wrapper, function)
        return wrapper

    return decorate


def _log_done(name: str, arguments: dict[str, Any], seconds: float) -> None:
    """After a command succeeds: ``-v`` its arguments and time, ``-vv`` also the versions
    that decide numbers (nothing on an error, which stays one line)."""
    given = ", ".join(
        f"{k}={v}" for k, v in arguments.items() if v is not None and v is not False and v != []
    )
    _log.info("exogen %s (%s): done in %.1f s", name, given or "no arguments", seconds)
    if _log.isEnabledFor(logging.DEBUG):
        from exogen.version import package_versions

        versions = ", ".join(f"{k} {v}" for k, v in package_versions().items())
        _log.debug("Python %s; %s", sys.version.split()[0], versions)


def _add_verbosity_flags(wrapper: Callable[..., Any], function: Callable[..., Any]) -> None:
    """Show typer the function's parameters plus ``verbose`` and ``quiet``."""
    signature = inspect.signature(function, eval_str=True)
    added = [
        inspect.Parameter(name, inspect.Parameter.KEYWORD_ONLY, default=flag, annotation=kind)
        for name, flag, kind in (("verbose", VERBOSE_FLAG, int), ("quiet", QUIET_FLAG, bool))
    ]
    parameters = [*signature.parameters.values(), *added]
    wrapper.__signature__ = signature.replace(parameters=parameters)  # type: ignore[attr-defined]
    wrapper.__annotations__ = {p.name: p.annotation for p in parameters}


class OneLineErrors(TyperGroup):
    """The ``exogen`` command group: a usage error (an unknown command or flag, a missing
    argument, a value of the wrong type) is one ``error:`` line and exit status 2, like
    every other error, where typer would draw a box of several lines."""

    def main(
        self,
        args: Sequence[str] | None = None,
        prog_name: str | None = None,
        complete_var: str | None = None,
        standalone_mode: bool = True,
        windows_expand_args: bool = True,
        **extra: Any,
    ) -> Any:
        run = functools.partial(
            super().main,
            args,
            prog_name,
            complete_var,
            windows_expand_args=windows_expand_args,
            **extra,
        )
        if not standalone_mode:
            return run(standalone_mode=False)
        try:
            code = run(standalone_mode=False)
        except typer.Abort:
            err_console.print("aborted", highlight=False)
            sys.exit(1)
        except Exception as exc:
            if not _is_usage_error(exc):  # raised outside a command (a parameter's callback)
                sys.exit(report_bug(exc))
            if not _printed_help(exc):
                err_console.print(_usage_line(exc), highlight=False, soft_wrap=True, markup=False)
            sys.exit(exc.exit_code)  # type: ignore[attr-defined]
        sys.exit(code if isinstance(code, int) else 0)


def report_bug(error: Exception) -> int:
    """Print an unexpected error as one line naming the file its traceback was saved to
    (``exogen.cli.crash``); the exit status of a bug."""
    saved = saved_traceback(error)
    err_console.print(
        f"error: {bug_line(error, saved)}", highlight=False, soft_wrap=True, markup=False
    )
    if not isinstance(saved, Path):
        err_console.print(saved, highlight=False, soft_wrap=True, markup=False)
    return EXIT_BUG


def _is_usage_error(error: BaseException) -> bool:
    """Whether ``error`` is a usage error of the command-line library (an unknown flag, a
    value of the wrong type), told by what it does rather than by its class: click and
    typer's own copy of it (typer 0.2x) define different classes, and name them in
    modules that are not their public API. Such an error has an integer exit status and
    formats its own message."""
    return isinstance(getattr(error, "exit_code", None), int) and callable(
        getattr(error, "format_message", None)
    )


def _printed_help(exc: Any) -> bool:
    """Whether ``exc`` is the help of a command called without arguments (shown as it
    always was: typer's rich help has printed itself, click's plain help is printed)."""
    if not any(kind.__name__ == "NoArgsIsHelpError" for kind in type(exc).__mro__):
        return False
    if exc.format_message().strip():
        exc.show()
    return True


def _usage_line(exc: Any) -> str:
    """``error: exogen report: Missing argument 'STUDY_DIR'. (exogen report --help)``, with
    the closest names to a misspelled option or value (``--outt``: ``--out``)."""
    context = getattr(exc, "ctx", None)
    where = f"{context.command_path}: " if context is not None else ""
    hint = f" ({context.command_path} --help)" if context is not None else ""
    if getattr(exc, "option_name", None) and hasattr(exc, "possibilities"):
        message = option_suggestion(exc.option_name, exc.possibilities or ())
    else:
        message = with_suggestion(" ".join(exc.format_message().split()))
    return f"error: {where}{message}{hint}"


def print_json(value: Any) -> None:
    """``value`` as indented JSON on stdout (numpy scalars as numbers), nothing else."""
    sys.stdout.write(json.dumps(value, indent=2, default=_plain) + "\n")


def _plain(value: Any) -> Any:
    """What ``json`` cannot write: numpy scalars as numbers, anything else as its text."""
    numpy = sys.modules.get("numpy")  # a numpy scalar exists only once numpy is loaded
    return value.item() if numpy is not None and isinstance(value, numpy.generic) else str(value)


def split_list(values: Sequence[str] | None) -> list[str] | None:
    """A list flag's values: ``-p 1,2`` and ``-p 1 -p 2`` both give ``["1", "2"]``; a flag
    left out gives None."""
    if not values:
        return None
    return [part.strip() for value in values for part in value.split(",") if part.strip()]


def split_ints(values: Sequence[str] | None, flag: str) -> list[int] | None:
    """``split_list`` for integers (participants); a value that is not one is a usage
    error naming ``flag``."""
    names = split_list(values)
    if names is None:
        return None
    try:
        return [int(name) for name in names]
    except ValueError:
        raise ConfigError(f"{flag}: integers expected, got {', '.join(names)}") from None


# ---- the study flags that `exogen study` and `exogen sensitivity` share -----------------

_LIST = "comma-separated or repeated"
#: ``--preset``'s choices, as ``exogen.config.study.PRESETS`` names them (not imported
#: here: ``exogen --help`` stays fast; tests/cli/test_help_text.py compares them)
PRESETS = "paper|full|forecast"
DATASET_FLAG = typer.Option(None, "--dataset", "-d", metavar="NAME", help="Dataset name.")
DATA_FLAG = typer.Option(
    None,
    "--data",
    metavar="DIR",
    help="A folder of your own recordings (instead of --dataset); see docs/datasets.md.",
)
ALGORITHMS_FLAG = typer.Option(
    None,
    "--algorithms",
    "-a",
    metavar="NAME,...",
    help=f"Algorithms, {_LIST} (default: all available).",
)
PARTICIPANTS_FLAG = typer.Option(
    None, "--participants", "-p", metavar="N,...", help=f"Participants, {_LIST} (default: all)."
)
TASKS_FLAG = typer.Option(
    None, "--tasks", "-t", metavar="TASK,...", help=f"Task codes, {_LIST} (default: all)."
)
N_JOBS_FLAG = typer.Option(None, "--n-jobs", "-j", metavar="N", help="Parallel workers (-1: all).")


def dataset_choice(dataset: str | None, data: Path | None) -> dict[str, Any] | None:
    """The ``dataset`` config field that ``--dataset NAME`` or ``--data DIR`` chooses (None:
    neither given); both at once is a usage error."""
    if dataset is not None and data is not None:
        raise ConfigError("--data and --dataset are mutually exclusive: give one of them")
    if data is not None:
        return {"name": "folder", "params": {"path": os.path.abspath(data.expanduser())}}
    return None if dataset is None else {"name": dataset}


def open_chosen_dataset(dataset: str | None, data: Path | None, default: str) -> Any:
    """The dataset ``--dataset`` or ``--data`` chooses (``default`` if neither), able to
    read Model files."""
    from exogen.datasets import resolve_dataset

    choice = dataset_choice(dataset, data) or {"name": default}
    return resolve_dataset(choice["name"], choice.get("params"), field="--dataset")


def study_overrides(
    *,
    dataset: str | None,
    algorithms: list[str] | None,
    participants: list[str] | None,
    tasks: list[str] | None,
    data: Path | None = None,
    **values: Any,
) -> dict[str, Any]:
    """Config overrides from the shared flags (list flags split) and other flag ``values``;
    a flag left out (None) overrides nothing."""
    overrides: dict[str, Any] = {
        **values,
        "dataset": dataset_choice(dataset, data),
        "algorithms": split_list(algorithms),
        "participants": split_ints(participants, "--participants"),
        "tasks": split_list(tasks),
    }
    return {key: value for key, value in overrides.items() if value is not None}
