"""An unexpected error (a bug in exogen, not a fault of the user's input) as one line:
its type and message and the file its traceback was saved to, for a bug report.

A user error is an ``ExogenError`` and says what to change; anything else reaching a
command is a bug. Its traceback is of no use on the screen (dozens of lines, the last
one often from a library) but is what a report needs, so it is written to
``errors/<time>-<pid>.txt`` in exogen's cache directory (``EXOGEN_CACHE_DIR``, else the
per-user cache, e.g. ``~/.cache/exogen``), with the command line and the versions. Where
that file cannot be written, the traceback is printed after the line instead.
"""

from __future__ import annotations

import datetime
import os
import sys
import traceback
from pathlib import Path

from exogen.atomic import write_atomic
from exogen.data.pearl import CACHE_DIR_ENV
from exogen.errors import ExogenError

#: the exit status of a bug (an error that is not the user's)
EXIT_BUG = 1


def error_log_dir() -> Path:
    """Where tracebacks are saved (see the module docstring)."""
    override = os.environ.get(CACHE_DIR_ENV)
    if override:
        return Path(override) / "errors"
    import pooch

    return Path(pooch.os_cache("exogen")) / "errors"


def saved_traceback(error: BaseException) -> Path | str:
    """Write ``error``'s traceback, the command line and the versions to a new file of
    ``error_log_dir``; its path, or the traceback itself when it could not be written."""
    text = "".join(traceback.format_exception(error))
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    path = error_log_dir() / f"{stamp}-{os.getpid()}.txt"
    try:
        write_atomic(path, (_context() + text).encode("utf-8"), durable=False)
    except (ExogenError, OSError):
        return text
    return path


def bug_line(error: BaseException, saved: Path | str) -> str:
    """``internal error (a bug in exogen, not in your input): TYPE: MESSAGE; ...``."""
    message = " ".join(str(error).split()) or "(no message)"
    where = (
        f"its traceback is in {saved}; please report it with that file"
        if isinstance(saved, Path)
        else "its traceback follows; please report it"
    )
    return (
        f"internal error (a bug in exogen, not in your input): {type(error).__name__}: "
        f"{message}; {where}"
    )


def _context() -> str:
    from exogen.version import __version__, package_versions

    versions = ", ".join(f"{name} {version}" for name, version in package_versions().items())
    return (
        f"command: {' '.join(sys.argv)}\nexogen {__version__}, Python "
        f"{sys.version.split()[0]}; {versions}\n\n"
    )
