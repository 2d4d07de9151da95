"""Print docs/forecasting.md's table of residual models on unseen tasks from study folders.

    python examples/residual_table.py runs/res-base runs/res-ridge runs/res-same-step

Per horizon and model: the median skill against constant velocity over the unseen cells
(``exogen.analysis.forecast.skill_cells``: the held-out task of each leave-one-task-out
set, fold mean per cell), the share of cells above 0, and the median of the per-cell
differences from ``--baseline`` (ridge) with its seeded 95% percentile bootstrap interval
over the cells (``exogen.analysis.uncertainty.bootstrap_interval``, 2000 resamples).
Cells are paired by participant and held-out task; a model found in several folders
(ridge and the references, shared through one unit store) is counted once.
"""

from __future__ import annotations

import argparse

import numpy as np
import pandas as pd

from exogen.analysis.forecast import skill_cells
from exogen.analysis.uncertainty import bootstrap_interval
from exogen.layout import StudyDir
from exogen.results import read_results


def unseen_cells(folders: list[str]) -> pd.Series:
    """Skill vs same_step per (algorithm, horizon, participant, test task), unseen only."""
    tables = [read_results(StudyDir(folder).results) for folder in folders]
    cells = skill_cells(pd.concat(tables, ignore_index=True), "same_step")
    cells = cells[cells["unseen"] & (cells["prediction"] == "direct")]
    keys = ["algorithm", "horizon", "participant", "test_task"]
    return cells.drop_duplicates(keys).set_index(keys)["value"]


def rows(cells: pd.Series, baseline: str) -> list[str]:
    lines = []
    for horizon in sorted(cells.index.get_level_values("horizon").unique()):
        at = cells.xs(horizon, level="horizon")
        base = at.xs(baseline, level="algorithm")
        for algorithm in sorted(at.index.get_level_values("algorithm").unique()):
            own = at.xs(algorithm, level="algorithm")
            difference = (own - base).dropna().to_numpy()
            low, high = bootstrap_interval(difference, np.median, 2000, 0.95, 0)
            lines.append(
                f"| {50 * horizon} ms | `{algorithm}` | {own.median():+.3f} | "
                f"{(own > 0).mean():.0%} | {np.median(difference):+.3f} [{low:+.3f}, {high:+.3f}] |"
            )
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("folders", nargs="+")
    parser.add_argument("--baseline", default="ridge")
    args = parser.parse_args()
    print("| horizon | model | median skill | cells > 0 | difference from ridge [95%] |")
    print("|---|---|---:|---:|---:|")
    print("\n".join(rows(unseen_cells(args.folders), args.baseline)))


if __name__ == "__main__":
    main()
