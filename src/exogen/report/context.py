"""What the sections of one report share: the study, the writer, the threshold, and the
analyses that several sections show (the graphs and their scores feed the graphs
section, the findings and the comparison with the paper; G feeds the threshold and
ranking sections and the comparison), each computed once, when a section first asks for
it."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Any

import networkx as nx
import pandas as pd

from exogen.analysis.comparison import Comparison, compare_algorithm_scores
from exogen.analysis.forecast import skill_table
from exogen.analysis.graphs import generalizability_graphs
from exogen.analysis.matrices import transfer_matrices
from exogen.analysis.scores import (
    headline_scores,
    scores_of_graphs,
    task_generalizability,
    task_ranking,
    timings,
)
from exogen.analysis.unseen import unseen_records, unseen_task_skill
from exogen.analysis.unseen_tasks import choice_cells, study_cells
from exogen.layout import StudyDir
from exogen.report.sensitivity_data import SensitivityOutputs, load_sensitivity
from exogen.report.study import StudyOutputs
from exogen.report.writer import ReportWriter
from exogen.results import BASELINES, one_task_rows, paper_algorithm_rows


@dataclass(frozen=True)
class ReportContext:
    """The input of every section builder."""

    study: StudyOutputs
    writer: ReportWriter
    threshold: float

    @property
    def results(self) -> pd.DataFrame:
        return self.study.results

    @cached_property
    def answer(self) -> dict[str, Any] | None:
        """The unseen-task answer chosen beside the study (``OUT/unseen``: its record,
        with its table as ``table``), or None."""
        folder = StudyDir(self.study.directory).unseen
        record, table = folder.read_record(), folder.read_table()
        return None if record is None or table is None else {**record, "table": table}

    @cached_property
    def unseen_cells(self) -> pd.DataFrame:
        """The cells of the first figure: the answer's (chosen and baseline) if the study
        has one, else its own models trained on several tasks (``analysis.unseen_tasks``)."""
        if self.answer is not None:
            return choice_cells(self.answer["table"], self.answer["baseline"])
        return study_cells(self.results)

    @cached_property
    def paper_results(self) -> pd.DataFrame:
        """The rows the paper's comparisons of algorithms read: every algorithm but the
        yardsticks run beside them (``exogen.results.paper_algorithm_rows``)."""
        return paper_algorithm_rows(self.results)

    def has(self, metric: str) -> bool:
        """Whether the results table holds any row of ``metric``."""
        return bool((self.results["metric"] == metric).any())

    @cached_property
    def graphs(self) -> dict[str, nx.DiGraph]:
        """A generalizability graph per algorithm."""
        return generalizability_graphs(self.paper_results)

    @cached_property
    def scores(self) -> pd.DataFrame:
        """Algorithm scores (mean off-diagonal R^2) with their ranks, best first."""
        return scores_of_graphs(self.graphs)

    @cached_property
    def generalizability(self) -> pd.DataFrame:
        """G per algorithm (rows) and home task (columns) at the report's threshold."""
        return task_generalizability(self.paper_results, self.threshold)

    @cached_property
    def ranking(self) -> pd.DataFrame:
        """The algorithm-agnostic task ranking (mean G over the algorithms)."""
        return task_ranking(self.generalizability)

    @cached_property
    def fit_times(self) -> pd.DataFrame | None:
        """Seconds per fit per algorithm, or None when the results record no fit time."""
        return timings(self.results, "fit_seconds") if self.has("fit_seconds") else None

    @cached_property
    def headline(self) -> pd.DataFrame:
        """Within-task and cross-task R^2 per algorithm (``scores.headline_scores``)."""
        return headline_scores(self.results)

    @cached_property
    def paper_headline(self) -> pd.DataFrame:
        """``headline`` without the yardsticks, unless they are all it holds."""
        learned = ~self.headline["algorithm"].isin(BASELINES)
        return self.headline[learned] if learned.any() else self.headline

    @cached_property
    def paper_scores(self) -> Comparison:
        """Our algorithm scores beside the published ones."""
        return compare_algorithm_scores(self.scores)

    @cached_property
    def matrices(self) -> dict[str, pd.DataFrame]:
        """The participant-averaged transfer matrix (R^2) of every algorithm."""
        return transfer_matrices(one_task_rows(self.paper_results))

    @cached_property
    def sensitivity(self) -> SensitivityOutputs | None:
        """The outputs of ``exogen sensitivity`` in the study folder, or None."""
        return load_sensitivity(self.study.directory)

    @property
    def summary_has_unseen(self) -> bool:
        """Whether ``summary.json`` holds the unseen-task skill (a summary written before
        it existed does not)."""
        return "unseen_task_skill" in (self.study.summary or {})

    @cached_property
    def unseen(self) -> list[dict[str, Any]]:
        """The unseen-task skill records: the summary's (with the study's intervals), or,
        for an older summary, computed from the results table (without intervals)."""
        if self.summary_has_unseen:
            return list((self.study.summary or {})["unseen_task_skill"])
        return unseen_records(unseen_task_skill(self.results))

    @cached_property
    def skill(self) -> pd.DataFrame:
        """The skill against the naive references (empty without skill rows)."""
        return skill_table(self.results)
