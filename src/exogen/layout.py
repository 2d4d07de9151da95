"""The folders exogen writes: every file name of a study, a sensitivity grid and a task
plan, and how each file is read back.

Writers (the study runner, the sensitivity grid, the planner) and readers (the report,
the CLI) name files only through ``StudyDir``, ``SensitivityDir`` and ``PlanDir``, so
that they cannot drift apart.
Only the results table is required of a study folder; a reader of the optional files
gets ``None`` when one is absent and a ``DataError`` naming the file when one is broken.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import yaml

from exogen.errors import DataError
from exogen.parquet import read_parquet
from exogen.results import SKILL_METRICS, read_results

TRIAL_COLUMNS = ("participant", "task", "trial", "point", "column", "value")
#: the columns of a choice table (``exogen.analysis.choice``) that readers use
CHOICE_COLUMNS = (
    "participant",
    "held_out",
    "horizon",
    "prediction",
    "candidate",
    "score",
    "chosen",
)
QUALITY_FIELDS = ("severity", "file", "column", "check", "message")
#: the columns of a plan table (``exogen.analysis.planner.plan_table``)
PLAN_COLUMNS = (
    "algorithm",
    "objective",
    "budget",
    "scope",
    "participant",
    "search",
    "chosen",
    "chosen_on",
    "score",
    "low",
    "high",
    "models",
    "oracle",
)


@dataclass(frozen=True)
class StudyDir:
    """The output folder of one study (``exogen study --out DIR``): every file name in
    it, and how each is read back.

    Examples
    --------
    >>> import exogen
    >>> folder = exogen.StudyDir("runs/paper")
    >>> folder.results.as_posix(), folder.summary_json.name
    ('runs/paper/results.parquet', 'summary.json')
    """

    path: Path

    def __post_init__(self) -> None:
        object.__setattr__(self, "path", Path(self.path))

    @property
    def config(self) -> Path:
        """The resolved config, headed by the study's label."""
        return self.path / "config.yaml"

    @property
    def provenance(self) -> Path:
        """Dataset checksums, package versions, the label and the choices."""
        return self.path / "provenance.json"

    @property
    def trials(self) -> Path:
        """The averaged-trial curves of every task (the paper's Fig. 3)."""
        return self.path / "trials.parquet"

    @property
    def tuning(self) -> Path:
        """Every tuning candidate with its inner-CV score."""
        return self.path / "tuning.csv"

    @property
    def tuning_parquet(self) -> Path:
        """``tuning`` as Parquet: typed, tasks and algorithms in the study's order."""
        return self.path / "tuning.parquet"

    @property
    def results(self) -> Path:
        """The tidy results table; written last, so its presence means complete."""
        return self.path / "results.parquet"

    @property
    def results_csv(self) -> Path:
        return self.path / "results.csv"

    @property
    def summary_json(self) -> Path:
        return self.path / "summary.json"

    @property
    def summary_md(self) -> Path:
        return self.path / "summary.md"

    @property
    def quality(self) -> Path:
        """Data-quality findings of the files the study read."""
        return self.path / "quality.json"

    @property
    def report(self) -> Path:
        """The report folder (``exogen report``)."""
        return self.path / "report"

    @property
    def units(self) -> Path:
        """The default unit store (a config may point elsewhere)."""
        return self.path / "units"

    @property
    def sensitivity(self) -> SensitivityDir:
        """The sensitivity grid run around this study as its default variant."""
        return SensitivityDir(self.path / "sensitivity")

    @property
    def plan(self) -> PlanDir:
        """The task plan computed from this study (``exogen plan``)."""
        return PlanDir(self.path / "plan")

    @property
    def unseen(self) -> ChoiceDir:
        """The unseen-task answer run beside this study (``exogen study``'s main job)."""
        return ChoiceDir(self.path / "unseen")

    def derived(self) -> tuple[Path, ...]:
        """The files computed from the units: replaced together by a new run."""
        return (
            self.results,
            self.results_csv,
            self.tuning,
            self.tuning_parquet,
            self.summary_json,
            self.summary_md,
        )

    # ---- reading ----------------------------------------------------------------------

    def read_results(self) -> pd.DataFrame:
        """The results table; one that is not a results table (another table renamed, a
        column of the wrong type) or holds a NaN score is a ``DataError`` naming it."""
        try:
            table = read_results(self.results)
        except (KeyError, ValueError, TypeError) as exc:
            reason = " ".join(str(exc).split())
            raise DataError(
                f"not a results table of exogen ({reason})", file=self.results
            ) from None
        _check_scores(table, self.results)
        return table

    def read_trials(self) -> pd.DataFrame | None:
        """The Fig. 3 long table, with its columns checked."""
        return _read_checked_parquet(self.trials, TRIAL_COLUMNS, "trial")

    def read_config(self) -> tuple[str, dict[str, Any]] | None:
        """The config file's text and its parsed mapping."""
        if not self.config.is_file():
            return None
        text = read_text(self.config)
        try:
            parsed = yaml.safe_load(text) or {}
        except yaml.YAMLError as exc:
            raise DataError(f"not valid YAML: {_yaml_reason(exc)}", file=self.config) from None
        return text, _mapping(self.config, parsed)

    def read_provenance(self) -> dict[str, Any] | None:
        return _read_mapping(self.provenance)

    def read_summary(self) -> dict[str, Any] | None:
        return _read_mapping(self.summary_json)

    def read_quality(self) -> list[dict[str, Any]] | None:
        """Data-quality findings: a list of objects with the fields of ``QUALITY_FIELDS``."""
        if not self.quality.is_file():
            return None
        findings = read_json(self.quality)
        if not isinstance(findings, list):
            raise DataError("expected a list of findings", file=self.quality)
        for row, finding in enumerate(findings):
            missing = [
                f for f in QUALITY_FIELDS if not isinstance(finding, dict) or f not in finding
            ]
            if missing:
                raise DataError(
                    f"finding lacks field(s) {missing}; each needs {list(QUALITY_FIELDS)}",
                    file=self.quality,
                    column=missing[0],
                    row=row,
                )
        return findings


@dataclass(frozen=True)
class SensitivityDir:
    """``DIR/sensitivity/`` of ``exogen sensitivity --out DIR``: the other variants'
    study folders and the tables computed across all variants."""

    path: Path

    def __post_init__(self) -> None:
        object.__setattr__(self, "path", Path(self.path))

    def variant(self, name: str) -> StudyDir:
        """The study folder of a non-default variant."""
        return StudyDir(self.path / name)

    @property
    def record(self) -> Path:
        """Every variant's choices and folder, the grid's config and its restrictions."""
        return self.path / "sensitivity.json"

    @property
    def table(self) -> Path:
        return self.path / "sensitivity.parquet"

    @property
    def table_csv(self) -> Path:
        return self.path / "sensitivity.csv"

    @property
    def variants_csv(self) -> Path:
        return self.path / "variants.csv"

    @property
    def effects_csv(self) -> Path:
        return self.path / "axis_effects.csv"

    @property
    def output_cells(self) -> Path:
        return self.path / "diagnosis_output_cells.parquet"

    @property
    def output_summary_csv(self) -> Path:
        return self.path / "diagnosis_output_r2.csv"

    @property
    def shift(self) -> Path:
        return self.path / "diagnosis_shift.parquet"

    @property
    def shift_csv(self) -> Path:
        return self.path / "diagnosis_shift.csv"

    @property
    def correlation_csv(self) -> Path:
        return self.path / "diagnosis_shift_correlation.csv"

    def derived(self) -> tuple[Path, ...]:
        """The files computed across the variants: replaced together by a new run."""
        return (
            self.table,
            self.table_csv,
            self.variants_csv,
            self.effects_csv,
            self.record,
            self.output_cells,
            self.output_summary_csv,
            self.shift,
            self.shift_csv,
            self.correlation_csv,
        )

    def read_record(self) -> dict[str, Any] | None:
        return _read_mapping(self.record)


@dataclass(frozen=True)
class PlanDir:
    """``DIR/plan/`` of ``exogen plan --out DIR`` (``DIR`` is the study it plans from):
    which tasks a new patient should record, per budget and algorithm."""

    path: Path

    def __post_init__(self) -> None:
        object.__setattr__(self, "path", Path(self.path))

    @property
    def record(self) -> Path:
        """Per budget: the chosen tasks, the expected score with its interval, the
        held-out participants' scores; the question and the cost. Written last."""
        return self.path / "plan.json"

    @property
    def table(self) -> Path:
        """Every choice (pooled, per participant, held out) with its score and interval."""
        return self.path / "plan.parquet"

    @property
    def table_csv(self) -> Path:
        return self.path / "plan.csv"

    @property
    def figure_name(self) -> str:
        """The score-against-budget figure: ``figures/<name>.png`` and ``.svg`` here."""
        return "plan_scores"

    def derived(self) -> tuple[Path, ...]:
        """The files a plan run replaces together (the record last)."""
        return (self.table, self.table_csv, self.record)

    def read_record(self) -> dict[str, Any] | None:
        return _read_mapping(self.record)

    def read_table(self) -> pd.DataFrame | None:
        """The plan table, with its columns checked."""
        return _read_checked_parquet(self.table, PLAN_COLUMNS, "plan")


#: how ``summary.md`` names the study identity (``exogen.config.identity``)
MARKDOWN_IDENTITY = "- Study identity (sha256 of config.yaml's study fields): "


def _yaml_reason(exc: yaml.YAMLError) -> str:
    """PyYAML's several lines of context, as one: the problem and where."""
    problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
    mark = getattr(exc, "problem_mark", None)
    where = f" (line {mark.line + 1}, column {mark.column + 1})" if mark is not None else ""
    return " ".join(f"{problem}{where}".split())


def _check_scores(table: pd.DataFrame, path: Path) -> None:
    """No study writes a NaN R^2, RMSE, MAE or timing (a skill score is NaN where its
    reference is exact): one is a damaged table, refused before anything is drawn."""
    scored = ~table["metric"].isin(SKILL_METRICS)
    bad = np.flatnonzero((scored & table["value"].isna()).to_numpy())
    if len(bad):
        metric = table["metric"].iloc[bad[0]]
        raise DataError(
            f"NaN {metric} value ({len(bad)} such row(s)): a study writes no NaN score; the "
            "table is damaged or was edited",
            file=path,
            column="value",
            row=int(bad[0]),
        )


def read_text(path: Path) -> str:
    """A file's UTF-8 text; bytes that are not (a damaged file) are a ``DataError``."""
    try:
        return path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise DataError(f"not UTF-8 text (byte offset {exc.start})", file=path) from None


def read_json(path: Path) -> Any:
    """A JSON file's value; broken JSON is a ``DataError`` naming the file and line."""
    try:
        return json.loads(read_text(path))
    except json.JSONDecodeError as exc:
        raise DataError(f"not valid JSON ({exc.msg}, line {exc.lineno})", file=path) from None


def _read_mapping(path: Path) -> dict[str, Any] | None:
    return _mapping(path, read_json(path)) if path.is_file() else None


def _mapping(path: Path, value: Any) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise DataError(
            f"expected a mapping at the top level, found {type(value).__name__}", file=path
        )
    return value


def _read_checked_parquet(path: Path, columns: Sequence[str], what: str) -> pd.DataFrame | None:
    """A Parquet table that must hold ``columns`` (a ``DataError`` naming the first
    missing one), or None when the file does not exist."""
    if not path.is_file():
        return None
    table = read_parquet(path)
    missing = [c for c in columns if c not in table.columns]
    if missing:
        raise DataError(
            f"missing {what} column(s) {missing}; expected {list(columns)}",
            file=path,
            column=missing[0],
        )
    return table


@dataclass(frozen=True)
class ChoiceDir:
    """The folder of ``exogen choose --out DIR``: each candidate's study folder, sharing
    one unit store, and the choice made from them."""

    path: Path

    def __post_init__(self) -> None:
        object.__setattr__(self, "path", Path(self.path))

    def candidate(self, name: str) -> StudyDir:
        """The study folder of one candidate."""
        return StudyDir(self.path / "candidates" / name)

    @property
    def units(self) -> Path:
        """The unit store every candidate's study shares (the default)."""
        return self.path / "units"

    @property
    def table(self) -> Path:
        """Per participant, held-out task, horizon, prediction and candidate: the inner
        and outer score and whether it was chosen."""
        return self.path / "choice.parquet"

    @property
    def table_csv(self) -> Path:
        return self.path / "choice.csv"

    def read_table(self) -> pd.DataFrame | None:
        """The choice table (``exogen.analysis.choice.COLUMNS``), or None without one."""
        return _read_checked_parquet(self.table, CHOICE_COLUMNS, "choice")

    def read_record(self) -> dict[str, Any] | None:
        """``choice.json``, or None without one."""
        return _read_mapping(self.record)

    @property
    def record(self) -> Path:
        """The summary per horizon, the rule, the candidates and the conclusion. Written
        last: its presence says the choice is complete."""
        return self.path / "choice.json"
