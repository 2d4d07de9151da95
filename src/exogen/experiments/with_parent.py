"""Worker processes that end with the study that started them.

Worker processes do not always notice that the study process died (killed with SIGKILL,
or SIGTERM, which ends Python without cleanup): joblib's loky workers on Linux would wait
for work that never comes and hold memory and a CPU's share for minutes. ``WithParent``
wraps a unit's work function; in a worker that the study started (itself, or through its
fork server, ``exogen.execution.pool``), its first unit starts a daemon thread that ends
the worker as soon as the study is gone. A unit cut short that way leaves at most a
temporary file, which the store ignores. Units run in the study's own process, or on a
dask cluster (whose workers are not the study's children, and may be on other machines),
are left alone.
"""

from __future__ import annotations

import multiprocessing
import os
import threading
import time
from collections.abc import Callable
from functools import partial
from typing import Any

#: how often a worker checks that the study is still its parent
POLL_SECONDS = 0.2

#: whether this process already watches its parent
_watching = False


class WithParent:
    """``work`` (a unit's work function) that makes the worker running it exit when the
    study process that built this wrapper is gone."""

    def __init__(self, work: Any) -> None:
        self.work = work
        self.study_pid = os.getpid()

    def __call__(self, *args: Any) -> Any:
        started_by = multiprocessing.parent_process()
        if os.getppid() == self.study_pid:
            # a process whose parent died is adopted by another (init or a subreaper)
            _watch(partial(_same_parent, os.getppid()))
        elif started_by is not None and started_by.pid == self.study_pid:
            # forked by the study's fork server, which outlives the study as long as its
            # workers do: the pipe the study sent the worker's task through tells
            _watch(started_by.is_alive)
        return self.work(*args)


def _same_parent(parent: int) -> bool:
    return os.getppid() == parent


def _watch(study_alive: Callable[[], bool]) -> None:
    global _watching
    if not _watching:
        _watching = True
        threading.Thread(
            target=_exit_when_orphaned, args=(study_alive,), name="exogen-parent", daemon=True
        ).start()


def _exit_when_orphaned(study_alive: Callable[[], bool]) -> None:
    while study_alive():
        time.sleep(POLL_SECONDS)
    os._exit(1)
