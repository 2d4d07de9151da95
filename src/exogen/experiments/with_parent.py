"""Worker processes that end with the study that started them.

joblib's loky workers on Linux do not notice that the study process died (killed with
SIGKILL, or SIGTERM, which ends Python without cleanup): they would wait for work that
never comes and hold memory and a CPU's share for minutes. ``WithParent`` wraps a unit's
work function; in a worker that the study started directly, its first unit starts a
daemon thread that ends the worker as soon as the worker's parent is no longer the study.
A unit cut short that way leaves at most a temporary file, which the store ignores.
Units run in the study's own process, or on a dask cluster (whose workers are not the
study's children, and may be on other machines), are left alone.
"""

from __future__ import annotations

import os
import threading
import time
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
        if os.getppid() == self.study_pid:
            _watch(self.study_pid)
        return self.work(*args)


def _watch(study_pid: int) -> None:
    global _watching
    if not _watching:
        _watching = True
        threading.Thread(
            target=_exit_when_orphaned, args=(study_pid,), name="exogen-parent", daemon=True
        ).start()


def _exit_when_orphaned(study_pid: int) -> None:
    """A process whose parent died is adopted by another (init or a subreaper)."""
    while os.getppid() == study_pid:
        time.sleep(POLL_SECONDS)
    os._exit(1)
