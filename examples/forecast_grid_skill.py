"""Print the cross-task skill of every variant of a forecasting grid (examples/forecast_grid.yaml).

    python examples/forecast_grid_skill.py runs/forecast-grid

One line per variant and algorithm: inputs, history, horizon, then the cross-task median
skill against each reference and the share of cross-task cells where it is above 0.
"""

from __future__ import annotations

import sys

import pandas as pd

from exogen.analysis.forecast import skill_table
from exogen.layout import StudyDir


def grid_skill(folder: StudyDir) -> pd.DataFrame:
    """The skill table of every variant, with the variant's choices beside it."""
    record = folder.sensitivity.read_record() or {}
    tables = []
    for variant in record.get("variants", []):
        table = skill_table(StudyDir(variant["directory"]).read_results())
        tables.append(table.assign(**variant["choices"]))
    return pd.concat(tables, ignore_index=True)


def main() -> None:
    table = grid_skill(StudyDir(sys.argv[1]))
    wide = table.pivot_table(
        index=["inputs", "history", "horizon", "algorithm"],
        columns="reference",
        values=["cross_median", "cross_positive_share"],
    )
    with pd.option_context("display.width", 160, "display.max_rows", 500):
        print(wide.round(3))


if __name__ == "__main__":
    main()
