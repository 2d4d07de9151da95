"""Fit and prediction times: seconds per fit and per prediction, over every fitted model
(absent when the results record no fit time)."""

from __future__ import annotations

from exogen.analysis.scores import timings
from exogen.report.context import ReportContext
from exogen.report.document import Paragraph, Section
from exogen.report.labels import label
from exogen.report.tables import number

#: the spread columns of ``scores.timings``, all in seconds
SECONDS = {c: f"{c} (s)" for c in ("mean", "std", "median", "min", "max")}


def build(context: ReportContext) -> Section | None:
    fit = context.fit_times
    if fit is None:
        return None
    section = Section("How long models take to fit and predict", "timing")
    section.add(
        Paragraph(
            "Seconds per fit, over every fit (folds, home tasks, participants): mean and spread."
        ),
        context.writer.table(
            "fit_seconds",
            "Fit time per model (s)",
            fit.assign(algorithm=fit["algorithm"].map(label)),
            {"fits": number("d")},
            index=False,
            source="results.parquet",
            headers=SECONDS,
        ),
    )
    if context.has("predict_seconds"):
        predict = timings(context.results, "predict_seconds").rename(columns={"fits": "models"})
        section.add(
            context.writer.table(
                "predict_seconds",
                "Prediction time per fitted model and test task (s)",
                predict.assign(algorithm=predict["algorithm"].map(label)),
                {"models": number("d")},
                index=False,
                source="results.parquet",
                headers=SECONDS,
            )
        )
    return section
