"""The section "On a task it never saw: does a model beat constant velocity?": the
unseen-task skill per training kind (``summary.json``'s ``unseen_task_skill``, or
computed from the results table for a summary written before it existed), and the
sentences that open the report's findings (``exogen.analysis.unseen_text``)."""

from __future__ import annotations

import pandas as pd

from exogen.analysis.forecast import REFERENCE_NAMES
from exogen.analysis.unseen_text import unseen_findings
from exogen.report.context import ReportContext
from exogen.report.document import Paragraph, Section
from exogen.report.labels import label
from exogen.report.tables import number

TITLE = "On a task it never saw: does a model beat constant velocity?"
ANCHOR = "unseen"
SHOWN = [
    "training",
    "algorithm",
    "prediction",
    "horizon",
    "reference",
    "median",
    "median_low",
    "median_high",
    "mean",
    "positive_share",
    "cells",
]
FORMATS = {
    "horizon": number("d"),
    "cells": number("d"),
    "positive_share": number(".0%"),
}


def build(context: ReportContext) -> Section | None:
    """The section, or None when the results hold no skill row (the configuration
    section then says which fields would add them: ``no_skill_findings``)."""
    section = Section(TITLE, ANCHOR, part="extended")
    records = context.unseen
    if not records:
        return None
    table = pd.DataFrame.from_records(records)[SHOWN]
    shown = table.assign(
        algorithm=table["algorithm"].map(label),
        reference=table["reference"].map(REFERENCE_NAMES),
    )
    return section.add(
        Paragraph(
            "The cells the models never trained on: a task the training set left out, or "
            "another participant's recordings, each cell one participant's fold mean for "
            "one (training set, test task). Skill = 1 - MSE_model / MSE_reference on the "
            "same samples (0: no better than the reference), averaged over the outputs; "
            "the median with its bootstrap interval (from the study's statistics), the "
            "mean, the share of cells above 0 and their number, per kind of training set "
            "(how many tasks, whose recordings). A pooled set such as H+V+LR+RL+E is a "
            "training set, never a task."
        ),
        context.writer.table(
            "unseen_task_skill",
            "Skill on unseen tasks per training kind, algorithm, prediction and horizon",
            shown,
            FORMATS,
            default=number("+.3f"),
            index=False,
            source="summary.json" if context.summary_has_unseen else "results.parquet",
        ),
    )


def findings(context: ReportContext) -> list[str | None]:
    """The first findings: the answer chosen beside the study (trained on the other
    tasks, chosen without the task it is scored on), then the unseen-task headline of the
    study's own models per training kind."""
    answer = (context.study.summary or {}).get("unseen_task_answer") or {}
    return [*answer.get("conclusion", []), *unseen_findings(context.unseen)]


def no_skill_findings(context: ReportContext) -> list[str | None]:
    """For a study without skill rows (no unseen-task section), the finding that says
    which config fields would add them; linked to the configuration it would change."""
    return [] if context.unseen else list(unseen_findings([]))
