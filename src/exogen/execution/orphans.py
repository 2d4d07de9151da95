"""Worker processes that end with the study that started them.

loky's workers do not notice that the study process died (killed with SIGKILL, or with
SIGTERM, which ends Python without cleanup): they wait for work that never comes, holding
memory and a CPU's share, until loky's idle timeout (minutes). loky has no option for
it, so ``watch_parent`` is the initializer of every worker (joblib hands it to loky): as
it starts, a worker (a child of the study) starts a daemon thread that ends the worker
as soon as the study is gone (its parent changes: an orphan is adopted by init or a
subreaper). A worker still starting, or one that has not had a unit yet, ends as well. A
unit cut short that way leaves at most a temporary file, which the store ignores. Units
run in the study's own process, or on a dask cluster (whose workers are not the study's
children), are left alone.
"""

from __future__ import annotations

import os
import threading
import time

#: how often a worker checks that the study is still its parent
POLL_SECONDS = 0.2


def watch_parent(study_pid: int) -> None:
    """In a worker process started by ``study_pid``: exit as soon as that process is gone
    (at once if it died while the worker was starting)."""
    threading.Thread(
        target=_exit_when_orphaned, args=(study_pid,), name="exogen-parent", daemon=True
    ).start()


def _exit_when_orphaned(parent: int) -> None:
    while os.getppid() == parent:
        time.sleep(POLL_SECONDS)
    os._exit(1)
