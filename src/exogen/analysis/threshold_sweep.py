"""The threshold analysis swept over every threshold: how many of each algorithm's task
transfers, and of its held-out scores, reach an R^2 threshold, from -100% to 100%.

The paper's Fig. 5 counts only the transfers at or above one threshold (80%); on data
where none reaches it, its bars are all zero and say nothing of how far the transfers
fall short. The sweep says it: at which threshold each algorithm's transfers stop
counting, against its held-out scores on the same cells' home tasks.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

from exogen.analysis.findings import reaching

#: the thresholds of the sweep (R^2, %): -100 to 100 in steps of 1
SWEEP = tuple(float(t) for t in range(-100, 101))
SWEEP_COLUMNS = [
    "algorithm",
    "threshold",
    "reached",
    "transfers",
    "share",
    "held_out_reached",
    "held_out",
    "held_out_share",
]


def reach_sweep(
    matrices: Mapping[str, pd.DataFrame], thresholds: Sequence[float] = SWEEP
) -> pd.DataFrame:
    """Per algorithm and threshold: the transfers (off-diagonal cells of its
    participant-averaged matrix) and held-out scores (the diagonal) at or above the
    threshold (``findings.reaching`` at each one), and their shares of the cells that
    hold a value (NaN when none does)."""
    frames = [reaching(matrices, threshold).assign(threshold=threshold) for threshold in thresholds]
    if not frames:
        return pd.DataFrame(columns=SWEEP_COLUMNS)
    table = pd.concat(frames, ignore_index=True)
    table["share"] = _share(table["reached"], table["transfers"])
    table["held_out_share"] = _share(table["held_out_reached"], table["held_out"])
    position = table["algorithm"].map({name: k for k, name in enumerate(matrices)})
    table = table.assign(position=position).sort_values(["position", "threshold"], kind="stable")
    return table[SWEEP_COLUMNS].reset_index(drop=True)


def _share(count: pd.Series, total: pd.Series) -> pd.Series:
    return (count / total.where(total > 0)).astype(float)


def best_transfers(matrices: Mapping[str, pd.DataFrame]) -> pd.DataFrame:
    """Each algorithm's best transfer: the home and test task of its highest off-diagonal
    cell and its R^2 (algorithms without any transfer are left out), in the matrices'
    order."""
    records = []
    for algorithm, matrix in matrices.items():
        values = matrix.to_numpy(float).copy()
        np.fill_diagonal(values, np.nan)
        if np.isnan(values).all():
            continue
        i, j = np.unravel_index(np.nanargmax(values), values.shape)
        records.append(
            {
                "algorithm": algorithm,
                "home_task": matrix.index[i],
                "test_task": matrix.columns[j],
                "r2": float(values[i, j]),
            }
        )
    return pd.DataFrame.from_records(records, columns=["algorithm", "home_task", "test_task", "r2"])


def below_sweep(matrices: Mapping[str, pd.DataFrame], low: float = SWEEP[0]) -> tuple[int, int]:
    """How many transfers lie below the sweep's lowest threshold, of how many (a figure
    of the sweep cannot show them apart)."""
    counts = reaching(matrices, low)
    total = int(counts["transfers"].sum())
    return total - int(counts["reached"].sum()), total
