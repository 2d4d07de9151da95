"""Whether two study folders hold the same numbers: every row of their results tables but
the timings (``fit_seconds``, ``predict_seconds``), compared exactly (NaN equal to NaN).

A refactor that must keep every result bit-identical is checked with it: run the same
config with the code before (a ``git worktree`` of the earlier commit, ``PYTHONPATH`` at
its ``src``) and after, each into its own folder, then
``python benchmarks/same_results.py BEFORE AFTER``. It prints the number of rows compared
and how many differ (exit status 1 if any does, or if the rows are not the same).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from exogen.results import read_results

TIMINGS = ("fit_seconds", "predict_seconds")


def scores(folder: Path) -> pd.Series:
    """The study's values by row key, timings left out, in key order."""
    table = read_results(folder / "results.parquet")
    table = table[~table["metric"].astype(str).isin(TIMINGS)]
    keys = [column for column in table.columns if column != "value"]
    return table.astype({c: str for c in keys}).set_index(keys)["value"].sort_index()


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("before", type=Path)
    parser.add_argument("after", type=Path)
    args = parser.parse_args()
    before, after = scores(args.before), scores(args.after)
    if not before.index.equals(after.index):
        print(f"different rows: {len(before)} before, {len(after)} after")
        return 1
    a, b = before.to_numpy(), after.to_numpy()
    differ = int((~((a == b) | (np.isnan(a) & np.isnan(b)))).sum())
    print(f"{len(before)} rows compared (timings left out), {differ} differ")
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
