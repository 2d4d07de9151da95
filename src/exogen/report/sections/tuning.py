"""The tuned hyper-parameters, from summary.json: per algorithm, the value chosen for
each participant and home task by the inner cross-validation, with its inner-fold R^2;
None when nothing was tuned."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from exogen.layout import StudyDir
from exogen.report.context import ReportContext
from exogen.report.document import Paragraph, Section
from exogen.report.labels import label
from exogen.report.tables import PERCENT
from exogen.results import TRAIN_SEPARATOR

SOURCE = StudyDir(Path()).summary_json.name


def build(context: ReportContext) -> Section | None:
    tuned = (context.study.summary or {}).get("tuned") or []
    if not tuned:
        return None
    section = Section("Tuned hyper-parameters", "tuning")
    section.add(
        Paragraph(
            "Chosen on inner folds of each home task's training data (never its held-out "
            "fold); the inner-fold R² is that of the chosen value."
        )
    )
    frame = pd.DataFrame.from_records(
        [{**r, **{f"param {k}": v for k, v in r["params"].items()}} for r in tuned]
    ).drop(columns="params")
    # a pooled set (H+V) is a training set, not a home task
    pooled = frame["home_task"].astype(str).str.contains(TRAIN_SEPARATOR, regex=False).any()
    per = "training set" if pooled else "home task"
    frame = frame.rename(columns={"home_task": per.replace(" ", "_")})
    for algorithm, rows in frame.groupby("algorithm", sort=False):
        rows = rows.dropna(axis="columns", how="all")
        params = [c.removeprefix("param ") for c in rows.columns if c.startswith("param ")]
        section.add(
            context.writer.table(
                f"tuned_{algorithm}",
                f"{label(str(algorithm))}'s tuned {', '.join(params)} per {per}",
                rows.drop(columns="algorithm").set_index(["participant", per.replace(" ", "_")]),
                {"inner_r2": PERCENT},
                source=SOURCE,
                headers={f"param {p}": p for p in params},
            )
        )
    return section
