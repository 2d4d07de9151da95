"""The section "Which tasks to record?", shown when the study directory holds the output
of ``exogen plan`` (``DIR/plan/``): per budget and algorithm, the tasks that give the
best score on the tasks left unrecorded, chosen on every participant (in sample) and on
all but one, scored on the held-out one; the figure, the table and a conclusion computed
from the plan table (``exogen.analysis.plan_summary``)."""

from __future__ import annotations

from typing import Any

import pandas as pd

from exogen.analysis.plan_summary import UNITS, plan_conclusion, plan_recommendations
from exogen.config.identity import check_derived
from exogen.layout import StudyDir
from exogen.report.context import ReportContext
from exogen.report.document import Bullets, Paragraph, Section
from exogen.report.figures.planning import plan_figure
from exogen.report.labels import label
from exogen.report.tables import number

TITLE = "Which tasks to record?"
ANCHOR = "planning"


def build(context: ReportContext) -> Section | None:
    """The section, or None when the study directory holds no plan."""
    plan = _read_plan(context)
    if plan is None:
        return None
    record, table = plan
    metric = str(record["metric"])
    name = UNITS[metric][0]
    score = number(".1f" if metric == "r2" else "+.3f")
    writer = context.writer
    return Section(TITLE, ANCHOR).add(
        Paragraph(_introduction(record)),
        writer.figure(
            "plan_scores",
            "Score on the unrecorded tasks against the number of recorded tasks",
            f"Mean {name} of the fold models on the tasks left unrecorded (left) and on the "
            "worst of them (right), for the subset chosen per budget: solid, chosen and "
            "scored on every participant; dashed, chosen without the participant it is "
            f"scored on. Shaded: {record['bootstrap']['confidence']:.0%} percentile "
            f"bootstrap intervals ({record['bootstrap']['resamples']} resamples of the fold "
            "models).",
            plan_figure(table, metric),
            _alt(table, name),
        ),
        writer.table(
            "plan",
            "Chosen tasks per budget and algorithm (objective: mean over unrecorded tasks)",
            budget_table(table),
            {"budget": number("d")},
            default=score,
            index=False,
            source="plan/plan.parquet",
        ),
        Paragraph("Conclusion, every sentence computed from the table above:"),
        Bullets(tuple(conclusion(table, metric))),
    )


def budget_table(table: pd.DataFrame) -> pd.DataFrame:
    """One row per (algorithm, budget): the in-sample choice and score, the held-out
    score with its interval and the held-out participants' best possible score."""
    rows = table[table["objective"] == "mean"]
    pooled = rows[rows["scope"] == "pooled"].set_index(["algorithm", "budget"])
    shown = pd.DataFrame(
        {
            "search": pooled["search"],
            "chosen": pooled["chosen"],
            "in_sample": pooled["score"],
            "in_sample_low": pooled["low"],
            "in_sample_high": pooled["high"],
        }
    )
    held = rows[rows["scope"] == "held_out_pooled"].set_index(["algorithm", "budget"])
    if not held.empty:
        shown = shown.assign(
            held_out_chosen=held["chosen"],
            held_out=held["score"],
            held_out_low=held["low"],
            held_out_high=held["high"],
            held_out_best=held["oracle"],
        )
    shown = shown.reset_index()
    return shown.assign(algorithm=shown["algorithm"].map(label))


def _alt(table: pd.DataFrame, name: str) -> str:
    """What the figure shows, with its highest held-out (else in-sample) point."""
    budgets = ", ".join(str(int(b)) for b in sorted(table["budget"].unique()))
    text = (
        f"Line charts of the {name} on the unrecorded tasks of "
        f"{table['algorithm'].nunique()} algorithms against the number of recorded tasks "
        f"({budgets}), in sample solid and held out dashed, one panel for the mean and one "
        "for the worst unrecorded task"
    )
    mean = table[table["objective"] == "mean"]
    scope = "held_out_pooled" if (mean["scope"] == "held_out_pooled").any() else "pooled"
    rows = mean[mean["scope"] == scope]
    best = rows.loc[rows["score"].idxmax()]
    where = "held out" if scope == "held_out_pooled" else "in sample"
    return text + (
        f"; the highest mean {where} is {best['score']:.3g}, {label(str(best['algorithm']))} "
        f"recording {int(best['budget'])} task(s)."
    )


def conclusion(table: pd.DataFrame, metric: str) -> list[str]:
    """The plan's conclusion, algorithms named for people."""
    return plan_conclusion(table.assign(algorithm=table["algorithm"].map(label)), metric)


def findings(context: ReportContext) -> list[str | None]:
    """For "What this study found": the best held-out plan at every budget (with one
    participant, that there is none); nothing without a plan."""
    plan = _read_plan(context)
    if plan is None:
        return []
    record, table = plan
    recommendations = plan_recommendations(
        table.assign(algorithm=table["algorithm"].map(label)), str(record["metric"])
    )
    sentences = recommendations or conclusion(table, str(record["metric"]))
    return ["Which tasks to record: " + " ".join(sentences)]


def _read_plan(context: ReportContext) -> tuple[dict[str, Any], pd.DataFrame] | None:
    """The plan's record and table, None without a plan; a plan computed from another
    study than the folder's is a ``DataError`` (``exogen.config.identity``)."""
    study = StudyDir(context.study.directory)
    record, table = study.plan.read_record(), study.plan.read_table()
    if record is None or table is None:
        return None
    check_derived(study, study.plan.record, record.get("study_id"))
    return record, table


def _introduction(record: dict[str, Any]) -> str:
    metric = record["metric"]
    what = "R² (percent)" if metric == "r2" else "skill against constant velocity"
    return (
        "A new patient records k of the tasks; the model then predicts the others. Every "
        f"subset of the tasks ({', '.join(record['tasks'])}) of each budget in "
        f"{record['budgets']} was a training set; a fold model trained on it is scored "
        f"by its {what} at horizon {record['horizon']} on every task outside it, whole. "
        "The best subset maximizes the mean over the unrecorded tasks (or the worst of "
        "them). In sample, it is chosen and scored on every participant, which favours it "
        "(the best of many subsets on the same data); held out, it is chosen on all "
        "participants but one and scored on that one, who took no part in the choice: "
        "the honest estimate for a new patient. `held_out_best` is what the held-out "
        "participant's own best subset would score, the ceiling of any choice."
    )
