"""The checks a user's file meets beyond those of every Processed file
(``exogen.data.processed``): rows recorded twice, time stamps against the declared rate;
and, as for every recording, values no device records (``exogen.data.device``).

PeARL's published files pass every one of them; each failure is a ``DataError`` naming
the file, the first offending row and the column as the file names it.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pandas as pd

from exogen.data.continuity import check_median_step
from exogen.data.device import check_device_values
from exogen.data.schema import SIGNALS
from exogen.data.validation import check_increasing, numeric_column
from exogen.errors import DataError


def check_recorded_values(
    frame: pd.DataFrame, source: str | Path, file_names: Mapping[str, str]
) -> None:
    """The device's ranges (``exogen.data.device``), and duplicated rows.

    ``file_names`` maps a canonical column to the file's own name for it (messages use
    the file's names)."""
    _check_duplicated_rows(frame, source)  # first: a row twice also breaks the deltas
    check_device_values(frame, source, file_names)


#: how far the median time step may be from the declared rate's step (a fraction)
RATE_TOLERANCE = 0.1


def check_time_column(
    raw: pd.DataFrame, column: str, source: str | Path, rate: float
) -> np.ndarray:
    """The time column exists, is numeric and strictly increasing (no duplicated stamp),
    in seconds, and its median step is the declared ``sampling_rate``'s (within 10%): a
    file recorded at 100 Hz, or stamped in milliseconds, read as 20 Hz would make every
    model and horizon count the wrong time. The stamps, for the steps inside threshold
    blocks (``exogen.data.continuity.check_time_steps``)."""
    if column not in raw.columns:
        raise DataError(
            "missing the time column named by field 'time_column'", file=source, column=column
        )
    times = numeric_column(raw[column], column, source, finite=True)
    check_increasing(times, column, source, what="time")
    if len(times) < 2:
        return times
    check_median_step(
        times, rate, RATE_TOLERANCE, (source, column), f"field 'sampling_rate' is {rate:g} Hz"
    )
    return times


def _check_duplicated_rows(frame: pd.DataFrame, source: str | Path) -> None:
    signals = frame.loc[:, list(SIGNALS)]
    repeated = np.flatnonzero(signals.duplicated(keep="first").to_numpy())
    if len(repeated):
        row = int(repeated[0])
        # the earlier copy: the first row the repeated one duplicates (NaN equals NaN here)
        first = int(np.flatnonzero(signals.iloc[: row + 1].duplicated(keep=False).to_numpy())[0])
        raise DataError(
            f"duplicated row: every value equals row {first}'s (a row exported twice?)",
            file=source,
            row=row,
        )
