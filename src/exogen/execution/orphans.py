"""Worker processes that end with the study that started them.

loky's workers do not notice that the study process died (killed with SIGKILL, or with
SIGTERM, which ends Python without cleanup): they wait for work that never comes, holding
memory and a CPU's share, until loky's idle timeout (minutes). loky has no option for
it, so ``WithParent`` wraps a unit's work function: in a worker whose parent is the study,
its first unit starts a daemon thread that ends the worker as soon as the study is gone
(its parent changes: an orphan is adopted by init or a subreaper). A unit cut short that
way leaves at most a temporary file, which the store ignores. Units run in the study's
own process, or on a dask cluster (whose workers are not the study's children), are left
alone.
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


def _watch(parent: int) -> None:
    global _watching
    if not _watching:
        _watching = True
        threading.Thread(
            target=_exit_when_orphaned, args=(parent,), name="exogen-parent", daemon=True
        ).start()


def _exit_when_orphaned(parent: int) -> None:
    while os.getppid() == parent:
        time.sleep(POLL_SECONDS)
    os._exit(1)
