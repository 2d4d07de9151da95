"""What this study found: the sentences the other sections contribute (each computed
from a table by ``exogen.analysis.findings``, each linking to the section that shows its
numbers), what was run, the headline figure (our scores beside the paper's) and one small
table. Built after every other section, shown first."""

from __future__ import annotations

import pandas as pd

from exogen.analysis.findings import headline_table
from exogen.analysis.findings import percent as percent_text
from exogen.analysis.matrices import algorithms, has_transfer_matrices, participants, tasks
from exogen.analysis.unseen_tasks import CHOSEN, per_task
from exogen.config.study import build_config
from exogen.errors import ExogenError
from exogen.report.context import ReportContext
from exogen.report.document import Block, Finding, Findings, Paragraph, Section
from exogen.report.figures.headline import headline_figure
from exogen.report.figures.unseen import unseen_skill_figure
from exogen.report.labels import label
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
    if not context.unseen_cells.empty:
        section.add(_unseen_figure(context))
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


def _unseen_figure(context: ReportContext) -> Block:
    """The unseen-task answer: skill against constant velocity per task never seen."""
    cells = context.unseen_cells
    table = per_task(cells)
    names = {model: model if model == CHOSEN else label(model) for model in table["model"]}
    where = (
        "chosen per held-out task without it, beside the baseline (the answer in unseen/)"
        if context.answer is not None
        else "each model trained on the tasks its training set holds"
    )
    medians = cells.groupby(["model", "horizon"])["skill"].median()
    alt = "; ".join(
        f"{names[model]} at {int(horizon) * 50} ms: median {value:+.2f}"
        for (model, horizon), value in medians.items()
    )
    return context.writer.figure(
        "unseen_task_skill",
        "On a task it never saw: skill against constant velocity",
        f"Per task left out of training ({where}): the median skill over the participants, "
        "whiskers from the lowest to the highest participant, dashed lines the median over "
        "every cell; 0 is constant velocity itself, bars below -1 are clipped.",
        unseen_skill_figure(table, cells, names),
        f"Bar chart of the skill per held-out task and model; {alt}.",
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
    if not label:
        return ran
    changed = _changed_fields(context.study.config)
    protocol = label.split(" (")[0]
    if changed:
        protocol += f", with {_count(len(changed), 'field')} changed from it: {', '.join(changed)}"
    return f"{ran} Protocol: {protocol}."


def _changed_fields(config: dict | None) -> list[str]:
    """The evaluation choices the study's config changed from its preset (none for a
    config this version cannot read)."""
    if not config:
        return []
    try:
        return list(build_config(config).overrides())
    except ExogenError:
        return []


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
