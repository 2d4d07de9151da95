"""The config of ``exogen plan``: which tasks should a new patient record?

A plan file is a study config (dataset, participants, tasks, algorithms, preset, every
evaluation choice and the run options, as in ``exogen study``, at the top level) plus its
``plan:`` block, the planner's own fields: the ``metric`` it maximizes and its
``horizon``, the ``budget`` (how many tasks a patient records), the subset ``search`` and
its ``max_exhaustive`` threshold. The intervals are the study's (``statistics``). The
earlier shape, the planner's fields (and ``bootstrap``, ``confidence``) at the top level,
still reads, with a one-line note (``PlanConfig.notes``). Every error is one line naming
the field and the valid values (``ConfigError``), raised before anything is written.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import Field, ValidationError, field_validator

from exogen.config.files import read_config_file
from exogen.config.run_options import RunOptions
from exogen.config.study import StudyConfig, build_config, build_run_options
from exogen.errors import ConfigError
from exogen.strict import Strict, describe_errors, nested_fields

#: the scores a planner may maximize: the paper's R^2 (percent) or the skill against
#: constant-velocity extrapolation (a fraction; needs the study's ``same_step`` reference)
PLAN_METRICS: tuple[str, ...] = ("r2", "skill_vs_same_step")
PlanMetric = Literal["r2", "skill_vs_same_step"]
Search = Literal["exhaustive", "greedy", "auto"]
#: what ``auto`` enumerates at most per budget before it searches greedily
DEFAULT_MAX_EXHAUSTIVE = 200
#: where a plan (and its study) is written when the config names no ``out``
DEFAULT_OUT = Path("runs/plan")
#: the study a plan runs for the fields its config leaves out, when it names no preset:
#: the clinic's question (every valid sample, 2 steps of history, direct predictions
#: 250 ms ahead, scored against constant velocity) asked of ridge, the model that beats
#: constant velocity on tasks it never saw (docs/forecasting.md); the paper's R^2 on
#: averaged trials stays a choice (``preset: paper``, ``metric: r2``: examples/plan.yaml)
PLAN_STUDY_DEFAULTS: dict[str, Any] = {
    "preset": "forecast",
    "algorithms": ["ridge"],
    "horizons": [5],
    "prediction": ["direct"],
    "references": ["same_step"],
}


@dataclass(frozen=True)
class PlanQuestion:
    """What the planner analysis needs (``exogen.analysis.planner``), free of the study."""

    metric: str
    horizon: int
    budgets: tuple[int, ...]
    search: str = "auto"
    max_exhaustive: int = DEFAULT_MAX_EXHAUSTIVE
    bootstrap: int = 1000
    confidence: float = 0.95
    seed: int = 0


class PlanFields(Strict):
    """The planner's own fields of a plan config (``docs/plan.md``)."""

    metric: PlanMetric = "skill_vs_same_step"
    #: steps ahead the metric is read at; None: the study's shortest horizon
    horizon: Annotated[int, Field(ge=1, strict=True)] | None = None
    budget: list[Annotated[int, Field(ge=1, strict=True)]] = Field(
        default_factory=lambda: [1, 2, 3, 4, 5], min_length=1
    )
    search: Search = "auto"
    max_exhaustive: int = Field(DEFAULT_MAX_EXHAUSTIVE, ge=1, strict=True)

    @field_validator("budget")
    @classmethod
    def _distinct(cls, values: list[int]) -> list[int]:
        if len(set(values)) != len(values):
            raise ValueError(f"repeated budgets in {values}")
        return sorted(values)


PLAN_FIELDS: tuple[str, ...] = tuple(PlanFields.model_fields)
#: the block of a plan file that is not a study field
BLOCK = "plan"
#: the intervals' fields the earlier shape held at the top level (now ``statistics``)
EARLIER_STATISTICS = ("bootstrap", "confidence")


class PlanConfig(Strict):
    """A resolved plan: the planner's fields, the study it runs and how it runs."""

    plan: PlanFields = Field(default_factory=PlanFields)
    study: StudyConfig = Field(default_factory=lambda: build_config({}))
    run: RunOptions = Field(default_factory=RunOptions)
    #: what reading the file noted (an earlier shape read as today's), one line each
    notes: tuple[str, ...] = ()

    @property
    def horizon(self) -> int:
        return self.plan.horizon if self.plan.horizon is not None else min(self.study.horizons)

    def question(self, n_tasks: int) -> PlanQuestion:
        """The analysis's question for a study of ``n_tasks`` tasks (budgets checked)."""
        check_budget(self.plan.budget, n_tasks)
        return PlanQuestion(
            metric=self.plan.metric,
            horizon=self.horizon,
            budgets=tuple(self.plan.budget),
            search=self.plan.search,
            max_exhaustive=self.plan.max_exhaustive,
            bootstrap=self.study.statistics.bootstrap,
            confidence=self.study.statistics.confidence,
            seed=self.study.seed,
        )


def check_budget(budgets: list[int] | tuple[int, ...], n_tasks: int) -> None:
    """A budget records at least one task and leaves at least one unrecorded to score."""
    wrong = [k for k in budgets if not 1 <= k < n_tasks]
    if wrong:
        valid = f"1 to {n_tasks - 1}" if n_tasks > 1 else "none (the study has one task)"
        raise ConfigError(
            f"field 'budget': {wrong} out of range for {n_tasks} tasks (a budget records "
            f"at least 1 task and leaves at least 1 unrecorded); valid: {valid}"
        )


def build_plan_config(
    raw: Mapping[str, Any] | None = None,
    overrides: Mapping[str, Any] | None = None,
    *,
    source: str = "plan config",
) -> PlanConfig:
    """A validated plan config from a plan file's mapping (study and run fields, and the
    ``plan`` block); ``overrides`` (command-line flags, the planner's among them at the
    top level) win. Without a preset, the fields left out are ``PLAN_STUDY_DEFAULTS``'.
    A skill metric adds the ``same_step`` reference and a horizon the study's
    ``horizons`` when the config sets neither."""
    rest, plan_raw, notes = _split_shape(dict(raw or {}), source)
    overrides = dict(overrides or {})
    plan_raw |= {k: overrides.pop(k) for k in PLAN_FIELDS if k in overrides}
    rest |= overrides
    if "preset" not in rest:
        rest = {**PLAN_STUDY_DEFAULTS, **rest}
    if "training" in rest:
        raise ConfigError(
            f"{source}: field 'training': the planner sets the training sets itself (every "
            "subset of the sizes its budgets need); leave it out of a plan config"
        )
    try:
        plan = PlanFields(**plan_raw)
    except ValidationError as exc:
        messages = describe_errors(exc, lambda loc: nested_fields(PlanFields, loc))
        raise ConfigError(f"{source}: " + "; ".join(messages)) from None
    if plan.metric.startswith("skill_vs_") and "references" not in rest:
        rest["references"] = [plan.metric.removeprefix("skill_vs_")]
    if plan.horizon is not None and "horizons" not in rest:
        rest["horizons"] = [plan.horizon]
    study = build_config(rest, source=source)
    run = build_run_options(rest, source=source)
    if run.out is None:
        run = run.model_copy(update={"out": DEFAULT_OUT})
    config = PlanConfig(plan=plan, study=study, run=run, notes=notes)
    _check_study(config, source)
    return config


def _split_shape(
    raw: dict[str, Any], source: str
) -> tuple[dict[str, Any], dict[str, Any], tuple[str, ...]]:
    """(study and run fields, the plan block, notes) of either shape of a plan file."""
    block = raw.pop(BLOCK, None) or {}
    if not isinstance(block, Mapping):
        raise ConfigError(f"{source}: field {BLOCK!r} must be a mapping of the planner's fields")
    block = dict(block)
    earlier = [name for name in (*PLAN_FIELDS, *EARLIER_STATISTICS) if name in raw]
    if not earlier:
        return raw, block, ()
    block |= {name: raw.pop(name) for name in PLAN_FIELDS if name in raw}
    statistics = {name: raw.pop(name) for name in EARLIER_STATISTICS if name in raw}
    if statistics:
        given = raw.get("statistics")
        raw["statistics"] = {**statistics, **(given if isinstance(given, Mapping) else {})}
    note = (
        f"{source}: field {earlier[0]!r} at the top level is the earlier shape of a plan file, "
        f"read as today's: the planner's fields under '{BLOCK}:', bootstrap and confidence "
        "under 'statistics:'"
    )
    return raw, block, (note,)


def _check_study(config: PlanConfig, source: str) -> None:
    """The study must score the metric at the horizon, and its tasks fit the budget."""
    study = config.study
    if config.horizon not in study.horizons:
        raise ConfigError(
            f"{source}: field 'horizon': {config.horizon} is not a horizon of the study; "
            f"valid: {', '.join(map(str, study.horizons))}"
        )
    reference = config.plan.metric.removeprefix("skill_vs_")
    if config.plan.metric != "r2" and reference not in study.references:
        raise ConfigError(
            f"{source}: field 'metric': {config.plan.metric!r} needs reference "
            f"{reference!r} in field 'references' (got {study.references})"
        )
    if study.tasks is not None:
        try:
            check_budget(config.plan.budget, len(study.tasks))
        except ConfigError as exc:
            raise ConfigError(f"{source}: {exc}") from None


def load_plan_config(path: str, overrides: Mapping[str, Any] | None = None) -> PlanConfig:
    """Read a YAML or TOML plan config; ``overrides`` win."""
    return build_plan_config(read_config_file(path), overrides, source=f"config file {path}")
