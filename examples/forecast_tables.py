"""Print the compact skill tables of docs/forecasting.md from a forecast study's folder.

    python examples/forecast_tables.py runs/forecast

Per prediction kind and reference: one row per algorithm, one column per horizon, each
cell the cross-task median skill with the share of cross-task cells above 0 (and the
within-task median in a second table), from ``exogen.analysis.forecast.skill_table``.
"""

from __future__ import annotations

import sys

import pandas as pd

from exogen.analysis.forecast import skill_table
from exogen.layout import StudyDir
from exogen.models.registry import display_name


def cell(row: pd.Series, where: str) -> str:
    if where == "cross":
        return f"{row['cross_median']:+.2f} ({row['cross_positive_share']:.0%})"
    return f"{row['within_median']:+.2f}"


def markdown(table: pd.DataFrame, where: str) -> str:
    horizons = sorted(table["horizon"].unique())
    lines = ["| algorithm | " + " | ".join(f"h={h} ({50 * h} ms)" for h in horizons) + " |"]
    lines.append("|---|" + "---:|" * len(horizons))
    for algorithm, rows in table.groupby("algorithm", sort=False):
        by_horizon = rows.set_index("horizon")
        cells = [cell(by_horizon.loc[h], where) if h in by_horizon.index else "" for h in horizons]
        lines.append(f"| {display_name(str(algorithm))} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main() -> None:
    table = skill_table(StudyDir(sys.argv[1]).read_results())
    for (prediction, reference), rows in table.groupby(["prediction", "reference"], sort=False):
        for where in ("cross", "within"):
            print(f"\n### {prediction}, skill vs {reference}, {where}-task median\n")
            print(markdown(rows, where))


if __name__ == "__main__":
    main()
