"""What a dataset holds, per participant and task: the table of ``exogen data info``."""

from __future__ import annotations

import pandas as pd

from exogen.data.registry import DatasetSource
from exogen.data.schema import BACKWARD_DELTAS, BLOCK, RECORDING


def task_summary(source: DatasetSource) -> pd.DataFrame:
    """One row per participant and task: rows, recordings, threshold blocks, NaN rows."""
    records = []
    for participant in source.participants():
        for task in source.tasks():
            frame = source.load_task(participant, task)
            records.append(
                {
                    "participant": participant,
                    "task": task,
                    "rows": len(frame),
                    "recordings": int(frame[RECORDING].nunique()),
                    "threshold_blocks": int(frame[BLOCK].nunique()),
                    "nan_rows": int(frame.loc[:, list(BACKWARD_DELTAS)].isna().any(axis=1).sum()),
                }
            )
    return pd.DataFrame.from_records(records)
