"""Elbow angle and velocity per task (the paper's Fig. 3), from trials.parquet."""

from __future__ import annotations

from exogen.report.context import ReportContext
from exogen.report.document import Paragraph, Section
from exogen.report.figures.trials import trials_figure


def build(context: ReportContext) -> Section:
    section = Section("The motions: elbow angle and velocity per task (Fig. 3)", "trials")
    trials = context.study.trials
    if trials is None:
        return section.add(Paragraph("No trials.parquet was recorded, so this figure is absent."))
    return section.add(
        context.writer.figure(
            "fig3_trials",
            "Elbow angle and angular velocity per task",
            "Mean over a task's trials and its 99% band (Student t interval of the mean over "
            "trials), per participant. The trials are those of the study's selection; see the "
            "data caveats for what a trial is here.",
            trials_figure(trials),
            f"Line charts of the mean elbow angle (deg) and angular velocity (deg/s) over "
            f"normalised time, one line per task ({trials['task'].nunique()}) with its 99% "
            f"band, one column of panels per participant ({trials['participant'].nunique()}).",
        )
    )
