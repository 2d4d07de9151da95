"""The memory a study's samples take, estimated before they are built, refused beyond what
the machine has.

Every sample holds its inputs and their history (``len(inputs) x (history + 1)``
values), its targets and last step (4 each) and its segment and row, 8 bytes each, once
per horizon the study builds (``resolved.sample_horizons``); the study keeps the selected
samples of every task, and builds one task's before selecting. ``history: 1000`` with
``selection: {kind: all}`` on PeARL's 286,223 rows is 29.5 GB by this estimate, which a
study allocated until the machine swapped or the kernel killed it; it is now a
``ConfigError`` naming the field and the estimate, before anything is built. Above half
the memory available, a warning says the same.
"""

from __future__ import annotations

import logging
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from exogen.config.study import StudyConfig
from exogen.errors import ConfigError
from exogen.samples.selection import MAX_TRIAL_POINTS

_log = logging.getLogger(__name__)
#: the bytes of one number (float64, int64)
BYTES = 8
#: the values of a sample besides its inputs: targets and last step (4 outputs each),
#: segment and row
OTHER_VALUES = 2 * 4 + 2
#: above this share of the memory available, a warning
WARN_SHARE = 0.5
_MEMINFO = Path("/proc/meminfo")


def samples_bytes(config: StudyConfig, rows: Mapping[Any, int], horizons: int) -> int:
    """The estimate of the module docstring, for tasks of ``rows`` rows each."""
    per_row = BYTES * (len(config.input_columns) * (config.history + 1) + OTHER_VALUES)
    kept = sum(_kept(config, n) for n in rows.values())
    return per_row * (kept * horizons + max(rows.values(), default=0))


def _kept(config: StudyConfig, n: int) -> int:
    """How many of a task's ``n`` samples its selection keeps (at most)."""
    selection = config.selection
    if selection.kind == "averaged_trials":  # beyond its bound, the selection says so
        return min(selection.n_trials * selection.length, MAX_TRIAL_POINTS)
    if selection.kind == "subsample" and selection.n is not None:
        return min(selection.n, n)
    return n


def available_memory() -> int | None:
    """Bytes of memory available to a new allocation (Linux ``MemAvailable``, else the
    free physical pages), None where the system does not say."""
    try:
        for line in _MEMINFO.read_text().splitlines():
            if line.startswith("MemAvailable:"):
                return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


def check_samples_memory(config: StudyConfig, rows: Mapping[Any, int], horizons: int) -> None:
    """Refuse (``ConfigError``) samples larger than the memory available, warn above
    ``WARN_SHARE`` of it."""
    needed, available = samples_bytes(config, rows, horizons), available_memory()
    if available is None or needed <= WARN_SHARE * available:
        return
    features = len(config.input_columns) * (config.history + 1)
    field = "history" if config.history else "horizons" if horizons > 1 else "tasks"
    what = (
        f"the samples of this study take about {needed / 1e9:.1f} GB ({sum(rows.values()):,} "
        f"rows of {features:,} input values (history {config.history}) at {horizons} "
        f"horizon(s), 8 bytes each), of the {available / 1e9:.1f} GB of memory available"
    )
    if needed > available:
        raise ConfigError(
            f"field {field!r}: {what}; choose a shorter history, fewer horizons, a smaller "
            "selection, or fewer tasks or participants"
        )
    _log.warning("%s: the machine may start to swap", what)
