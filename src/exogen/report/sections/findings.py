"""What this study found: the sentences the other sections contribute (each computed
from a table by ``exogen.analysis.findings``, each linking to the section that shows its
numbers), what was run, the headline figure (our scores beside the paper's) and one small
table. Built after every other section, shown first."""

from __future__ import annotations

import pandas as pd

from exogen.analysis.findings import headline_table
from exogen.analysis.findings import percent as percent_text
from exogen.analysis.matrices import algorithms, has_transfer_matrices, participants, tasks
from exogen.report.context import ReportContext
from exogen.report.document import Block, Finding, Findings, Paragraph, Section
from exogen.report.figures.headline import headline_figure
from exogen.report.sections.caveats import is_pearl_study
from exogen.report.tables import PERCENT, percent
from exogen.results import training_kind

TITLE = "What this study found"
ANCHOR = "findings"
FORMATS = {"difference": percent("+.2f")}


def build(context: ReportContext, findings: list[Finding], caveats: Section | None) -> Section:
    """The findings section; ``caveats`` is the section of the data caveats, if shown."""
    section = Section(TITLE, ANCHOR, part="findings")
    section.add(Paragraph(_scope(context)), Findings(tuple(findings)))
    if caveats is not None:
        section.add(
            Finding(
                "Before trusting any number, read the data caveats.", caveats.anchor, caveats.title
            )
        )
    if not has_transfer_matrices(context.results):
        return section  # no one-task training set: no R² score to compare with the paper's
    table = headline_table(context.headline, context.paper_scores)
    if not is_pearl_study(context.study.config):
        # the paper's scores were measured on PeARL alone: no comparison for other data
        scores = table.drop(columns=["paper", "difference"])
        return section.add(_scores_table(context, scores))
    return section.add(
        context.writer.figure(
            "headline_scores",
            "Our cross-task scores beside the paper's",
            "The cross-task score of each algorithm: the mean R² of its models on the tasks "
            "they were not trained on (the paper's generalizability score). Bars below -100 "
            "are clipped; labels keep the true values.",
            headline_figure(table),
            _alt(table),
        ),
        _scores_table(context, table),
    )


def _scores_table(context: ReportContext, table: pd.DataFrame) -> Block:
    return context.writer.table(
        "headline_scores",
        "Scores per algorithm (%)",
        table,
        FORMATS,
        PERCENT,
        index=False,
        source="results.parquet",
    )


def _scope(context: ReportContext) -> str:
    """What the study ran, and under which protocol (from the results and the label)."""
    results = context.results
    label = (context.study.provenance or {}).get("label") or (context.study.summary or {}).get(
        "label"
    )
    kinds = list(dict.fromkeys(training_kind(results)["training"]))
    trained = (
        "each model trained on one task"
        if kinds == ["one task"]
        else "models trained on " + "; on ".join(kinds) + " (training sets, not tasks)"
    )
    counts = [
        _count(len(participants(results)), "participant"),
        _count(len(algorithms(results)), "algorithm"),
        _count(len(tasks(results)), "task"),
    ]
    ran = f"{', '.join(counts)}, {trained} and tested on every task."
    return f"{ran} Protocol: {label.split(' (')[0]}." if label else ran


def _count(n: int, noun: str) -> str:
    """``1 algorithm``, ``3 participants``."""
    return f"{n} {noun}" + ("" if n == 1 else "s")


def _alt(table: pd.DataFrame) -> str:
    ours = table.dropna(subset=["cross_task_r2"])
    paper = table.dropna(subset=["paper"])

    def span(frame: pd.DataFrame, column: str) -> str:
        low, high = frame.loc[frame[column].idxmin()], frame.loc[frame[column].idxmax()]
        return (
            f"from {percent_text(low[column])}% ({low['algorithm']}) to "
            f"{percent_text(high[column])}% ({high['algorithm']})"
        )

    text = "Horizontal bar chart of each algorithm's cross-task score, ours beside the paper's"
    if not ours.empty:
        text += f"; ours range {span(ours, 'cross_task_r2')}"
    if not paper.empty:
        text += f"; the paper's {span(paper, 'paper')}"
    return text + "."
