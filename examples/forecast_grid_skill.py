"""Print the cross-task skill of every finished variant of a forecasting grid
(examples/forecast_grid.yaml), one line per variant and algorithm.

    python examples/forecast_grid_skill.py runs/forecast-grid

Each variant's folder (the default variant's is the grid's own, the others are under
``sensitivity/``) is read as soon as its results table exists, so a grid still running
shows what it has: inputs, history, horizon, then the cross-task median skill against
each reference and the share of cross-task cells where it is above 0.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pandas as pd

from exogen.analysis.forecast import skill_table
from exogen.layout import StudyDir


def variant_folders(root: Path) -> list[StudyDir]:
    """The study folders of the grid that hold a results table."""
    folders = [StudyDir(root), *(StudyDir(p) for p in sorted((root / "sensitivity").glob("*")))]
    return [folder for folder in folders if folder.results.is_file()]


def variant_skill(folder: StudyDir) -> pd.DataFrame:
    """A variant's skill table with its inputs, history and horizon beside it."""
    config = (folder.read_config() or ("", {}))[1]
    table = skill_table(folder.read_results())
    return table.assign(inputs=str(config.get("inputs")), history=config.get("history"))


def main() -> None:
    table = pd.concat([variant_skill(f) for f in variant_folders(Path(sys.argv[1]))])
    wide = table.pivot_table(
        index=["inputs", "history", "horizon", "algorithm"],
        columns="reference",
        values=["cross_median", "cross_positive_share", "within_median"],
    )
    with pd.option_context(
        "display.width", 200, "display.max_rows", 500, "display.max_columns", 20
    ):
        print(wide.round(3))


if __name__ == "__main__":
    main()
