"""What the report holds and in which order: every section with its part of the document
and the sentences it contributes to "What this study found".

The order follows a reader's questions: what was found (the findings section, built from
the sentences below once every other section exists), how it compares with the paper and
the paper's own analyses, the extended analyses (present when the study holds them), the
full tables, and the appendix (configuration, provenance, data quality, warnings, work
units), folded in HTML. Adding a section is a module in ``sections`` and one
``SectionSpec`` here; a section that contributes findings names a function of
``exogen.analysis.findings`` through its ``findings``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from exogen.analysis.findings import (
    below_zero_finding,
    cross_task_finding,
    paper_finding,
    reference_standing_finding,
    sensitivity_finding,
    significance_finding,
    skill_finding,
    threshold_finding,
    within_task_finding,
)
from exogen.analysis.matrices import has_transfer_matrices
from exogen.report.context import ReportContext
from exogen.report.document import Part, Section
from exogen.report.sections import (
    caveats,
    comparison,
    configuration,
    few_shot,
    forecasting,
    graphs,
    matrices,
    overview,
    paper_tables,
    planning,
    provenance,
    quality,
    ranking,
    run,
    sensitivity,
    significance,
    threshold,
    timing,
    trials,
    trust,
    tuning,
    unseen,
)

FindingsOf = Callable[[ReportContext], list[str | None]]


def no_findings(context: ReportContext) -> list[str | None]:
    """A section that only shows (most of them): no sentence of its own."""
    return []


@dataclass(frozen=True)
class SectionSpec:
    """One section: its builder (None when the study holds nothing for it), its part, and
    the findings it contributes (asked only when the section was built)."""

    build: Callable[[ReportContext], Section | None]
    part: Part
    findings: FindingsOf = no_findings


def _paper(context: ReportContext) -> list[str | None]:
    return [paper_finding(context.paper_scores)]


def _scores(context: ReportContext) -> list[str | None]:
    """Where a naive reference run as an algorithm stands, then the best algorithms."""
    return [
        reference_standing_finding(context.headline, context.paper_scores),
        cross_task_finding(context.paper_headline),
        within_task_finding(context.paper_headline),
        below_zero_finding(context.paper_headline),
    ]


def _threshold(context: ReportContext) -> list[str | None]:
    return [threshold_finding(context.matrices, context.ranking, context.threshold)]


def _sensitivity(context: ReportContext) -> list[str | None]:
    data = context.sensitivity
    return [sensitivity_finding(data.variants)] if data is not None else []


def _significance(context: ReportContext) -> list[str | None]:
    return [significance_finding((context.study.summary or {}).get("rank_test"))]


def _skill(context: ReportContext) -> list[str | None]:
    return [skill_finding(context.skill)]


def _of_one_task_training(
    build: Callable[[ReportContext], Section | None],
) -> Callable[[ReportContext], Section | None]:
    """A section of the paper's transfer matrices, graphs, G or task ranking, which are
    defined for one-task training sets: None when the study has none (its every
    training set pools tasks or participants; the unseen-task section reports it)."""

    def built(context: ReportContext) -> Section | None:
        return build(context) if has_transfer_matrices(context.results) else None

    return built


def _of_pearl_study(
    build: Callable[[ReportContext], Section | None],
) -> Callable[[ReportContext], Section | None]:
    """The comparison with the paper's numbers, which were measured on the PeARL
    recordings: None for a study of any other dataset (one's own recordings, the
    synthetic MyoPro), whose scores the paper's say nothing about."""

    def built(context: ReportContext) -> Section | None:
        return build(context) if caveats.is_pearl_study(context.study.config) else None

    return built


#: every section after the findings, in reading order; the unseen-task section first,
#: so that its sentences open the findings (the section itself is an extended analysis;
#: without skill rows the configuration's finding says which fields would add them)
SECTIONS: tuple[SectionSpec, ...] = (
    SectionSpec(unseen.build, "extended", unseen.findings),
    SectionSpec(_of_pearl_study(_of_one_task_training(comparison.build)), "paper", _paper),
    SectionSpec(_of_one_task_training(graphs.build), "paper", _scores),
    SectionSpec(_of_one_task_training(matrices.build), "paper"),
    SectionSpec(_of_one_task_training(threshold.build), "paper", _threshold),
    SectionSpec(_of_one_task_training(ranking.build), "paper"),
    SectionSpec(trials.build, "paper"),
    SectionSpec(timing.build, "paper"),  # None without fit times
    SectionSpec(significance.build, "extended", _significance),  # None without either
    SectionSpec(sensitivity.build, "extended", _sensitivity),  # None without the grid
    SectionSpec(forecasting.build, "extended", _skill),  # None without skill metrics
    SectionSpec(trust.build, "extended", trust.findings),  # None without intervals
    SectionSpec(few_shot.build, "extended"),  # None without shots
    SectionSpec(planning.build, "extended", planning.findings),  # None without exogen plan's output
    SectionSpec(_of_one_task_training(paper_tables.build), "tables"),
    SectionSpec(caveats.build, "appendix"),
    SectionSpec(overview.build, "appendix"),
    SectionSpec(run.build, "appendix"),
    SectionSpec(tuning.build, "appendix"),  # None without tuned parameters
    SectionSpec(configuration.build, "appendix", unseen.no_skill_findings),
    SectionSpec(provenance.build, "appendix"),
    SectionSpec(quality.build, "appendix"),
)
