"""Fit and prediction times: seconds per fit and per prediction, over every fitted model,
as a figure with a caption computed from the numbers and as tables (absent when the
results record no fit time)."""

from __future__ import annotations

import math

import pandas as pd

from exogen.analysis.scores import timings
from exogen.analysis.timing import timing_extremes
from exogen.report.context import ReportContext
from exogen.report.document import Block, Paragraph, Section
from exogen.report.figures.fit_times import MEASURES, timing_figure
from exogen.report.labels import label
from exogen.report.tables import number

#: the spread columns of ``scores.timings``, all in seconds
SECONDS = {c: f"{c} (s)" for c in ("mean", "std", "median", "min", "max")}
#: the timing tables of the report: measure -> (file name, title, what is counted)
TABLES = {
    "fit": ("fit_seconds", "Fit time per model (s)", "fits"),
    "predict": ("predict_seconds", "Prediction time per fitted model and test task (s)", "models"),
}


def build(context: ReportContext) -> Section | None:
    fit = context.fit_times
    if fit is None:
        return None
    measured = {"fit": fit}
    if context.has("predict_seconds"):
        measured["predict"] = timings(context.results, "predict_seconds")
    section = Section("How long models take to fit and predict", "timing")
    section.add(
        Paragraph(
            "Seconds per fit, over every fit (folds, home tasks, participants): mean and spread."
        ),
        context.writer.figure(
            "fit_and_predict_seconds",
            "Seconds per fit and per prediction",
            " ".join(timing_sentence(m, t) for m, t in measured.items()),
            timing_figure(measured),
            f"Dot plot on a log scale, one panel per measure ({', '.join(measured)}): for each "
            f"of {len(fit)} algorithms the median (dot), mean (diamond) and range (line) of "
            "its seconds.",
        ),
    )
    return section.add(*(_table(context, m, t) for m, t in measured.items()))


def timing_sentence(measure: str, table: pd.DataFrame) -> str:
    """``Median seconds per fit (30 to 90 fits each): fastest Ridge 0.005 s, slowest GPR
    3 s, 600 times as long.``"""
    found = timing_extremes(table)
    if found is None:
        return ""
    counted = TABLES[measure][2]
    each = f"{found.most}" if found.fewest == found.most else f"{found.fewest} to {found.most}"
    start = f"Median {MEASURES[measure]} ({each} {counted} each): "
    if found.slowest_seconds == found.fastest_seconds:
        return f"{start}{found.fastest_seconds:.3g} s for every algorithm."
    times = "" if math.isnan(found.ratio) else f", {found.ratio:.3g} times as long"
    return (
        f"{start}fastest {label(found.fastest)} {found.fastest_seconds:.3g} s, slowest "
        f"{label(found.slowest)} {found.slowest_seconds:.3g} s{times}."
    )


def _table(context: ReportContext, measure: str, table: pd.DataFrame) -> Block:
    name, title, counted = TABLES[measure]
    shown = table.rename(columns={"fits": counted})
    return context.writer.table(
        name,
        title,
        shown.assign(algorithm=shown["algorithm"].map(label)),
        {counted: number("d")},
        index=False,
        source="results.parquet",
        headers=SECONDS,
    )
