"""Generalizability graphs (the paper's Fig. 4), the algorithm scores (mean off-diagonal
edge), per participant, and each task's out-mean and in-mean."""

from __future__ import annotations

import pandas as pd

from exogen.analysis.matrices import tasks
from exogen.analysis.scores import node_means, participant_scores
from exogen.report.context import ReportContext
from exogen.report.document import Paragraph, Section, Table
from exogen.report.figures.graphs import graphs_figure
from exogen.report.labels import label
from exogen.report.tables import PERCENT, number


def build(context: ReportContext) -> Section:
    writer, scores = context.writer, context.scores
    section = Section("How far each model reaches: generalizability graphs (Fig. 4)", "graphs")
    section.add(
        writer.figure(
            "fig4_graphs",
            "Generalizability graphs",
            "Nodes are tasks; an edge home -> dest carries the R² (%) of the models trained "
            "on home and tested on dest, the mean over the 5 folds, then over participants. "
            "Darker and wider edges generalize better; negative R2 is dashed, its colour "
            "clipped at -100 while the label keeps the true value. 'self' is the held-out "
            "R² on the home task itself.",
            graphs_figure(context.graphs, scores.set_index("algorithm")["score"].to_dict()),
            f"{len(scores)} circular graphs, one per algorithm, tasks as nodes and an arrow "
            "per pair of tasks labelled with the R² (%) of the home task's models on the "
            f"other; algorithm scores from {scores['score'].min():.2f}% "
            f"({label(scores['algorithm'].iloc[-1])}) to {scores['score'].max():.2f}% "
            f"({label(scores['algorithm'].iloc[0])}).",
        ),
        Paragraph(
            "An algorithm's score is the mean of its off-diagonal edges (the paper's "
            "generalizability score)."
        ),
        writer.table(
            "algorithm_scores",
            "Algorithm scores (mean transfer R², %), best first",
            scores.assign(algorithm=scores["algorithm"].map(label)),
            {"score": PERCENT},
            number("d"),
            index=False,
            source="results.parquet",
        ),
        writer.table(
            "algorithm_scores_by_participant",
            "Algorithm scores per participant (%)",
            participant_scores(context.paper_results).rename(index=label),
            default=PERCENT,
            source="results.parquet",
        ),
        Paragraph(
            "Per task: out-mean, the mean R² of its models on the other tasks (how "
            "far it reaches); in-mean, the mean R² of the other tasks' models on it "
            "(low: hard to predict)."
        ),
        _node_means(context),
    )
    return section


def _node_means(context: ReportContext) -> Table:
    means = pd.concat(
        [node_means(g).assign(algorithm=label(a)) for a, g in context.graphs.items()]
    ).pivot(index="task", columns="algorithm")
    means = means.reindex(index=tasks(context.results))
    return context.writer.table(
        "node_means",
        "Out-mean and in-mean R² per task (%)",
        means,
        default=PERCENT,
        source="results.parquet",
    )
