"""What the results hold: the study's label, its participants, algorithms, tasks,
metrics, cells and folds, what is absent (an appendix section; the findings say what the
numbers mean)."""

from __future__ import annotations

import pandas as pd

from exogen.analysis.matrices import (
    algorithms,
    fold_counts,
    has_transfer_matrices,
    participants,
    tasks,
)
from exogen.analysis.published import ALGORITHM_ORDER, paper_name
from exogen.report.context import ReportContext
from exogen.report.document import Bullets, Paragraph, Section
from exogen.report.labels import label
from exogen.results import training_kind


def build(context: ReportContext) -> Section:
    study = context.study
    section = Section("What the results hold", "contents")
    labels = [r["label"] for r in (study.provenance or {}, study.summary or {}) if "label" in r]
    if labels:
        section.add(Paragraph(f"What this study is: {labels[0]}."))
    return section.add(Bullets(tuple(_facts(context))))


def _facts(context: ReportContext) -> list[str]:
    results = context.results
    present = algorithms(results)
    absent = [a for a in ALGORITHM_ORDER if a not in {paper_name(p) for p in present}]
    facts = [
        f"Participants: {', '.join(map(str, participants(results)))}.",
        f"Algorithms in the results: {_labels(present)}.",
        f"Tasks: {', '.join(tasks(results))}.",
        "Trained on: " + "; ".join(dict.fromkeys(training_kind(results)["training"])) + ".",
        f"Metrics: {', '.join(sorted(set(results['metric'])))}.",
    ]
    if has_transfer_matrices(results):
        counts = fold_counts(results)
        expected = len(participants(results)) * len(present) * len(tasks(results)) ** 2
        facts += [
            f"R² cells (participant x algorithm x home x test): "
            f"{len(counts)} of {expected}; folds per cell: {_span(counts['folds'])}.",
            f"Threshold of the threshold analysis: {context.threshold:g}% R².",
        ]
    if absent:
        facts.append(
            f"Not in the results, so absent from every figure and table: {', '.join(absent)} "
            "(not run in this study)."
        )
    if context.study.absent:
        facts.append(f"Study files not found: {', '.join(context.study.absent)}.")
    return facts


def _span(values: pd.Series) -> str:
    low, high = int(values.min()), int(values.max())
    return f"{low} in every cell" if low == high else f"{low} to {high}"


def _labels(names: list[str]) -> str:
    return ", ".join(label(n) for n in names) if names else "none"
