"""The ``exogen`` command's entry point: start the workers' fork server, then import the
commands.

A study's workers are forked from a fork server that imports scikit-learn, xgboost and
exogen's models once (``exogen.execution.pool``); on a cold start that takes about as
long as the command's own imports (2 s for ``exogen.cli.main``). Started at the very
beginning of a command that runs units, the two import side by side on two cores instead
of one after the other. A run that turns out serial (``n_jobs: 1`` in its config file)
leaves the server idle: its imports used a core the serial run does not use.
"""

from __future__ import annotations

import itertools
import sys
from collections.abc import Sequence

from exogen.execution.pool import prestart

#: the commands that compute units in worker processes unless told to run serially
PARALLEL_COMMANDS = frozenset({"study", "plan", "sensitivity"})
SERIAL_FLAGS = (("-j", "1"), ("--n-jobs", "1"))


def warm_start(argv: Sequence[str]) -> bool:
    """Start the fork server if ``argv`` (``sys.argv``) runs a parallel command; whether
    it did."""
    args = list(argv[1:])
    command = next((arg for arg in args if not arg.startswith("-")), None)
    if command not in PARALLEL_COMMANDS or {"--help", "-h"} & set(args) or _serial(args):
        return False
    prestart()
    return True


def _serial(args: Sequence[str]) -> bool:
    """Whether the flags ask for one worker (``-j 1``, ``-j1``, ``--n-jobs=1``)."""
    pairs = set(itertools.pairwise(args))
    return bool(pairs & set(SERIAL_FLAGS)) or bool({"-j1", "--n-jobs=1"} & set(args))


def run() -> None:
    """``exogen`` (the console script and ``python -m exogen``)."""
    warm_start(sys.argv)
    from exogen.cli.main import app

    app(prog_name="exogen")
