"""The section "Does a model beat naive extrapolation?", shown when the results table
holds skill rows (``skill_vs_<reference>``): a learned model's mean squared error against
that of persistence and constant-velocity extrapolation on the same samples, by horizon
and prediction kind, within the home task and across tasks; the figure, the table
(``analysis.forecast.skill_table``) and sentences computed from it."""

from __future__ import annotations

import pandas as pd

from exogen.analysis.forecast import REFERENCE_NAMES, forecast_conclusion, skill_table
from exogen.report.context import ReportContext
from exogen.report.document import Bullets, Paragraph, Section
from exogen.report.figures.forecasting import SKILL_FLOOR, skill_figure
from exogen.report.labels import label
from exogen.report.tables import number

TITLE = "Does a model beat naive extrapolation?"
ANCHOR = "forecasting"
SKILL = number("+.3f")
TABLE_FORMATS = {
    "horizon": number("d"),
    "within_cells": number("d"),
    "cross_cells": number("d"),
    "cross_positive_share": number(".0%"),
}


def build(context: ReportContext) -> Section | None:
    """The section, or None when the results table holds no skill metric."""
    table = skill_table(context.results)
    if table.empty:
        return None
    writer = context.writer
    return Section(TITLE, ANCHOR).add(
        Paragraph(_introduction(table)),
        writer.figure(
            "forecast_skill",
            "Skill against naive references by horizon",
            "Median skill (1 - MSE / MSE of the reference on the same samples) over the "
            "cells (a participant's fold mean) against the horizon: left of each pair the "
            "held-out folds of the home task, right the other tasks. Learned algorithms solid "
            "with filled markers, the references dashed with hollow markers; values below "
            f"{SKILL_FLOOR:g} are drawn at {SKILL_FLOOR:g}, the table keeps them.",
            skill_figure(table),
            _alt(table),
        ),
        writer.table(
            "forecast_skill",
            "Skill against the references per algorithm, prediction kind and horizon",
            _shown(table),
            TABLE_FORMATS,
            default=SKILL,
            index=False,
            source="results.parquet",
        ),
        Paragraph("Conclusion, every sentence computed from the table above:"),
        Bullets(tuple(forecast_conclusion(table))),
    )


def _introduction(table: pd.DataFrame) -> str:
    references = ", ".join(REFERENCE_NAMES[r] for r in pd.unique(table["reference"]))
    return (
        "One-step changes of the recordings are so close to the previous step that R² "
        "cannot tell a useful model from none. Skill = 1 - MSE_model / MSE_reference on "
        "exactly the same samples (0: no better than the reference, 1: perfect, negative: "
        f"worse), averaged over the outputs, against {references}; the horizon counts rows "
        "ahead, predicted directly or by rolling a one-step model forward. A cell is one "
        "participant's fold mean for a (training set, test task) pair: within-task cells "
        "are the held-out folds of a task the set trained on "
        f"({int(table['within_cells'].max())} at most per row), cross-task cells the fold "
        "models on a whole task (or participant) they never trained on "
        f"({int(table['cross_cells'].max())} at most). Medians and the share of cross-task "
        "cells with skill above 0 stand beside the means because a destination whose "
        "output barely varies has a tiny reference error and can give one cell a skill of "
        "-10^4, which dominates a mean."
    )


def _alt(table: pd.DataFrame) -> str:
    horizons = ", ".join(str(int(h)) for h in sorted(table["horizon"].unique()))
    references = " and ".join(REFERENCE_NAMES[r] for r in pd.unique(table["reference"]))
    text = (
        f"Line charts of the median skill of {table['algorithm'].nunique()} algorithms "
        f"against the horizon ({horizons} steps), within the home task and across tasks, one "
        f"row of panels per reference ({references})"
    )
    cross = table.dropna(subset=["cross_median"])
    if not cross.empty:
        best = cross.loc[cross["cross_median"].idxmax()]
        text += (
            f"; the highest median cross-task skill is {best['cross_median']:+.2f} "
            f"({label(str(best['algorithm']))}, horizon {int(best['horizon'])}, against "
            f"{REFERENCE_NAMES[str(best['reference'])]})"
        )
    return text + "."


def _shown(table: pd.DataFrame) -> pd.DataFrame:
    return table.assign(
        algorithm=table["algorithm"].map(label), reference=table["reference"].map(REFERENCE_NAMES)
    )
