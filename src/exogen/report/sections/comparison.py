"""Comparison with the paper: the evaluation choices that produced our numbers, then each
published number beside ours, as a table and as generated sentences (none hidden)."""

from __future__ import annotations

from collections.abc import Mapping

import pandas as pd

from exogen.analysis.comparison import (
    Comparison,
    compare_algorithm_scores,
    compare_fit_times,
    compare_stated_g,
    compare_task_order,
)
from exogen.analysis.published import PAPER
from exogen.report.context import ReportContext
from exogen.report.document import Block, Bullets, Paragraph, Section
from exogen.report.figures.fit_times import paper_fit_times_figure
from exogen.report.study import StudyOutputs
from exogen.report.tables import PERCENT, Formatter, number, percent
from exogen.report.writer import key_values

#: keys of provenance.json that may hold the evaluation choices, in order of preference
EVALUATION_KEYS = ("evaluation", "evaluation_choices", "choices")
COMPARISON_FORMATS: dict[str, Formatter] = {
    "ours": PERCENT,
    "paper": PERCENT,
    "difference": percent("+.2f"),
    "our_mean_G": PERCENT,
    "ratio": number(".2f"),
}


def build(context: ReportContext) -> Section:
    section = Section("How our numbers compare with the paper's", "comparison")
    section.add(
        Paragraph(
            f"Our numbers beside those published in {PAPER}. Every difference is stated; "
            "none is hidden. Differences in evaluation choices (below) and in data "
            "selection can explain part of them."
        ),
        _choices_block(context),
    )
    comparisons = [
        compare_algorithm_scores(context.scores),
        compare_task_order(context.ranking),
        compare_stated_g(context.generalizability),
    ]
    if context.fit_times is not None:
        comparisons.append(compare_fit_times(context.fit_times))
        times = comparisons[-1].table
        section.add(
            context.writer.figure(
                "fit_times_vs_paper",
                "Our fit times beside the paper's",
                "Mean seconds per fit of each algorithm, log scale. Ours blue and hatched, the "
                "paper's orange. Our scores beside the paper's are the headline figure of the "
                "findings.",
                paper_fit_times_figure(times),
                f"Bar chart on a log scale of the mean fit time per model of "
                f"{len(times.dropna(subset=['ours_s']))} algorithms, ours beside the paper's; "
                f"ours from {times['ours_s'].min():.3g} s to {times['ours_s'].max():.3g} s, "
                f"the paper's from {times['paper_s'].min():.3g} s to "
                f"{times['paper_s'].max():.3g} s.",
            )
        )
    for position, comparison in enumerate(comparisons, start=1):
        section.add(*_comparison_blocks(context, position, comparison))
    return section


def _comparison_blocks(
    context: ReportContext, position: int, comparison: Comparison
) -> list[Block]:
    return [
        context.writer.table(
            f"comparison_{position}",
            comparison.title,
            comparison.table,
            COMPARISON_FORMATS,
            index=False,
            source="results.parquet",
        ),
        Bullets(tuple(comparison.statements)),
        Paragraph(f"Source: {comparison.source}."),
    ]


def _choices_block(context: ReportContext) -> Block:
    choices = evaluation_choices(context.study)
    if choices is None:
        return Paragraph(
            "No evaluation choices were recorded (no provenance.json "
            "evaluation entry, no config.yaml)."
        )
    where, frame = choices
    return context.writer.table(
        "evaluation_choices",
        "Evaluation choices that produced our numbers",
        frame,
        index=False,
        source=where,
    )


def evaluation_choices(study: StudyOutputs) -> tuple[str, pd.DataFrame] | None:
    """The choices that produced our numbers: provenance's evaluation entry, else config."""
    if study.provenance is not None:
        for key in EVALUATION_KEYS:
            if isinstance(study.provenance.get(key), Mapping):
                return "provenance.json", key_values(study.provenance[key])
    if study.config is not None:
        return "config.yaml", key_values(study.config)
    return None
