"""The config of ``exogen choose``: a study config plus its ``choice:`` block.

The block lists the *candidates*, each an algorithm with its parameters and the study
fields it changes (its inputs, history, residual target, ...), the naive ``reference``
the skill is measured against, and the ``baseline`` candidate the choice is compared
with. Each candidate is run as a study of its own (the base study with its changes, trained
on every subset of n-2 and n-1 of the n tasks); ``exogen.analysis.choice`` then chooses, per
held-out task, without that task (``docs/forecasting.md``, "A choice made without the test
task"). Every error is one line naming the field, raised before anything is written.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any, Literal

from pydantic import Field, ValidationError, field_validator

from exogen.config.files import read_config_file
from exogen.config.folds import FoldMode
from exogen.config.run_options import RunOptions
from exogen.config.study import StudyConfig, build_config, build_run_options
from exogen.errors import ConfigError
from exogen.strict import Strict, describe_errors, nested_fields

#: where a choice is written when the config names no ``out``
DEFAULT_OUT = Path("runs/choice")
#: the study every candidate of the default choice starts from (the dataset,
#: participants, tasks, seed and statistics are the user's): every valid sample, two
#: steps of history, 250 ms and 1 s ahead, skill against the naive references, every
#: test set whole
DEFAULT_STUDY: dict[str, Any] = {
    "selection": {"kind": "all"},
    "history": 2,
    "horizons": [5, 20],
    "references": ["zero_delta", "same_step"],
    "max_train_samples": {},
    "max_test_samples": None,
}
#: gradient boosting shrunk for a task it never saw: shallow trees, a small learning
#: rate, a strong L2 penalty on the leaves, each tree on 80% of the rows
SHRUNK_BOOSTING: dict[str, Any] = {
    "max_depth": 3,
    "learning_rate": 0.05,
    "subsample": 0.8,
    "reg_lambda": 10.0,
}
#: learning ridge's residual from the inputs without the drifting integrated angles
_ON_RIDGE = {"inputs": "no_integrated_angles", "residual_of": "ridge"}
#: the default search space (docs/forecasting.md, "The best model for a task never seen",
#: measures each family and what it costs): ridge as the paper's inputs give it (the
#: baseline), ridge without the integrated angles, and gradient boosting on ridge's
#: residual at three capacities (the number of trees and their depth), chosen per
#: held-out task and horizon by the inner cells
DEFAULT_CANDIDATES: list[dict[str, Any]] = [
    {"name": "ridge", "algorithm": "ridge", "params": {"alpha": 1.0}},
    {
        "name": "ridge-no-integrated",
        "algorithm": "ridge",
        "params": {"alpha": 1.0},
        "study": {"inputs": "no_integrated_angles"},
    },
    {
        "name": "boosted-ridge-residual-100",
        "algorithm": "xgboost",
        "params": {**SHRUNK_BOOSTING, "n_estimators": 100},
        "study": _ON_RIDGE,
    },
    {
        "name": "boosted-ridge-residual-200",
        "algorithm": "xgboost",
        "params": {**SHRUNK_BOOSTING, "n_estimators": 200},
        "study": _ON_RIDGE,
    },
]
#: the candidates the main job chooses among, in seconds: ridge with and without the
#: integrated angles (``exogen choose`` searches the default space)
QUICK_CANDIDATES: list[dict[str, Any]] = DEFAULT_CANDIDATES[:2]
#: the block of a choice file that is not a study field
BLOCK = "choice"
#: the study fields a candidate may change (the others are the study's, for every one)
CANDIDATE_FIELDS = (
    "inputs",
    "history",
    "history_form",
    "residual_of",
    "max_train_samples",
    "tuning",
)


class Candidate(Strict):
    """One model to choose among: ``algorithm`` with ``params`` over its defaults, in the
    base study changed by ``study`` (fields of ``CANDIDATE_FIELDS``)."""

    name: str = Field(min_length=1, pattern=r"^[A-Za-z0-9_.-]+$")
    algorithm: str
    params: dict[str, Any] = Field(default_factory=dict)
    study: dict[str, Any] = Field(default_factory=dict)

    @field_validator("study")
    @classmethod
    def _candidate_fields(cls, values: dict[str, Any]) -> dict[str, Any]:
        allowed = [name for name in CANDIDATE_FIELDS if name in StudyConfig.model_fields]
        stray = [name for name in values if name not in allowed]
        if stray:
            raise ValueError(
                f"{stray[0]!r} is not a field a candidate changes; valid: {', '.join(allowed)}"
            )
        return values


#: how a candidate's inner cells are summarized (``exogen.analysis.choice.RULES``)
ChoiceRule = Literal["median", "trimmed_mean", "mean"]


class ChoiceFields(Strict):
    """The ``choice:`` block (see the module)."""

    candidates: list[Candidate] = Field(
        default_factory=lambda: [Candidate(**c) for c in DEFAULT_CANDIDATES], min_length=2
    )
    reference: Literal["same_step", "zero_delta"] = "same_step"
    #: the candidate the choice is compared with (default: the first)
    baseline: str | None = None
    #: the summary of a candidate's inner cells that decides the choice
    rule: ChoiceRule = "median"
    #: how every candidate's training sets are cut: ``whole`` (one model of each set,
    #: scored on the tasks it never saw: all a choice reads), or folds as a study's
    folds: FoldMode = "whole"

    @field_validator("candidates")
    @classmethod
    def _distinct_names(cls, values: list[Candidate]) -> list[Candidate]:
        names = [candidate.name for candidate in values]
        repeated = sorted({name for name in names if names.count(name) > 1})
        if repeated:
            raise ValueError(f"candidate name {repeated[0]!r} is used twice")
        return values

    @property
    def baseline_name(self) -> str:
        return self.baseline if self.baseline is not None else self.candidates[0].name


class ChoiceConfig(Strict):
    """A resolved choice: its block, the base study, each candidate's study, how it runs."""

    choice: ChoiceFields
    study: StudyConfig
    candidates: dict[str, StudyConfig]
    run: RunOptions


def default_choice_raw() -> dict[str, Any]:
    """The mapping of the default choice: ``DEFAULT_STUDY`` and the default candidates."""
    return {**DEFAULT_STUDY, BLOCK: {}}


def build_choice_config(
    raw: Mapping[str, Any] | None = None,
    overrides: Mapping[str, Any] | None = None,
    *,
    source: str = "choice config",
) -> ChoiceConfig:
    """A validated config from a choice file's mapping (study and run fields, and the
    ``choice`` block, whose candidates default to ``DEFAULT_CANDIDATES``); ``overrides``
    (command-line flags) win over the study fields."""
    raw = dict(raw or {})
    block = raw.pop(BLOCK, None)
    if not isinstance(block, Mapping):
        raise ConfigError(f"{source}: field {BLOCK!r}: a mapping with the candidates is needed")
    try:
        fields = ChoiceFields(**block)
    except ValidationError as exc:
        messages = describe_errors(exc, lambda loc: nested_fields(ChoiceFields, loc))
        raise ConfigError(f"{source}: {BLOCK}: " + "; ".join(messages)) from None
    names = [candidate.name for candidate in fields.candidates]
    if fields.baseline_name not in names:
        raise ConfigError(
            f"{source}: field '{BLOCK}.baseline': {fields.baseline!r} is not a candidate; "
            f"valid: {', '.join(names)}"
        )
    merged = {**raw, **(overrides or {})}
    if {"training", "algorithms", "folds"} & set(merged):
        raise ConfigError(
            f"{source}: fields 'training', 'algorithms' and 'folds' are the choice's own "
            "(each candidate names its algorithm; the training sets are every subset of n-2 "
            f"and n-1 tasks, cut as '{BLOCK}.folds' says); leave them out"
        )
    study = build_config(merged, source=source)
    candidates = {
        candidate.name: _candidate_study(merged, candidate, fields, source)
        for candidate in fields.candidates
    }
    run = build_run_options(merged, source=source)
    if run.out is None:
        run = run.model_copy(update={"out": DEFAULT_OUT})
    return ChoiceConfig(choice=fields, study=study, candidates=candidates, run=run)


def _candidate_study(
    base: Mapping[str, Any], candidate: Candidate, fields: ChoiceFields, source: str
) -> StudyConfig:
    """The base study changed by the candidate, with its algorithm, the reference and the
    choice's folds (the training sets are set when the tasks are known)."""
    reference, folds = fields.reference, fields.folds
    references = sorted({*base.get("references", []), reference})
    values = {
        **base,
        **candidate.study,
        "algorithms": {candidate.algorithm: candidate.params},
        "references": references,
        "folds": folds,
        "unseen_answer": False,  # a candidate's study is itself part of an answer
    }
    return build_config(values, source=f"{source}, candidate {candidate.name!r}")


def load_choice_config(path: str, overrides: Mapping[str, Any] | None = None) -> ChoiceConfig:
    """Read a YAML or TOML choice file; ``overrides`` win."""
    return build_choice_config(read_config_file(path), overrides, source=f"config file {path}")
