"""The parts of a study config that are config models of their own: which dataset
(``DatasetConfig``), which samples (``SelectionConfig``), how the tuned parameters are
chosen (``TuningConfig``) and how uncertain the headline numbers are (``StatisticsConfig``),
with the bounds they check.

A config writes each as a mapping under its field of ``StudyConfig``
(``exogen.config.study``: ``selection: {kind: all}``), which a preset completes; they
know nothing of the study config, the presets or the run options.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from typing import Any, Literal

from pydantic import Field, field_validator, model_validator

from exogen.strict import Strict

DEFAULT_DATASET = "pearl-myopro-2023"
#: the fewest samples a set can be scored on (R^2 compares errors with the spread about
#: the mean) or trained on
MIN_SCORED = 2


class DatasetConfig(Strict):
    """A registered dataset (``exogen.data.registry``) and the parameters of its factory."""

    name: str = DEFAULT_DATASET
    params: dict[str, Any] = Field(default_factory=dict)


SelectionKind = Literal["averaged_trials", "all", "subsample"]


class SelectionConfig(Strict):
    """Which samples of a task are used, for training and testing alike.

    ``n_trials`` and ``length`` (K, L) define the averaged trials, and also the trial
    curves written to ``trials.parquet`` whatever the selection; ``n`` is the subsample size.
    """

    kind: SelectionKind = "averaged_trials"
    n_trials: int = Field(4, ge=1, strict=True)
    length: int = Field(250, ge=2, strict=True)
    n: int | None = Field(None, ge=2, strict=True)

    @model_validator(mode="after")
    def _subsample_needs_n(self) -> SelectionConfig:
        if self.kind == "subsample" and self.n is None:
            raise ValueError("selection kind 'subsample' needs n (samples per task)")
        return self

    def key_params(self) -> dict[str, Any]:
        """The parameters that decide the selected samples (and nothing else)."""
        if self.kind == "averaged_trials":
            return {"kind": self.kind, "n_trials": self.n_trials, "length": self.length}
        if self.kind == "subsample":
            return {"kind": self.kind, "n": self.n}
        return {"kind": self.kind}

    def describe(self) -> str:
        if self.kind == "averaged_trials":
            return (
                f"averaged trials: K={self.n_trials} consecutive trials per task, each "
                f"interpolated onto L={self.length} points and averaged"
            )
        if self.kind == "subsample":
            return f"seeded random subsample of {self.n} valid samples per task, in time order"
        return "every valid sample of each task"


#: the most combinations of candidates a tuning grid may have (the registry's largest:
#: ridge's 6 alphas)
MAX_CANDIDATES = 1000
#: the most bootstrap resamples (the default 1000; each redraws every cell of a table)
MAX_BOOTSTRAP = 100_000


def repeated(values: Sequence[Any]) -> list[Any]:
    """The values of ``values`` that an earlier one equals (compared as JSON, so lists
    and mappings count too), in order."""
    seen: set[str] = set()
    again = []
    for value in values:
        key = json.dumps(value, sort_keys=True, default=repr)
        if key in seen:
            again.append(value)
        seen.add(key)
    return again


class TuningConfig(Strict):
    """Inner cross-validation for the parameters in a model's ``tune_grid``.

    ``grids`` replaces a registered grid (algorithm -> parameter -> candidates). A
    parameter given explicitly under ``algorithms`` is fixed and not tuned."""

    inner_folds: int = Field(3, ge=2, strict=True)
    grids: dict[str, dict[str, list[Any]]] = Field(default_factory=dict)
    #: tune each horizon's model on its own target (True), or tune once, on the shortest
    #: horizon's, and use that choice at every horizon (False: one tuning per home task)
    per_horizon: bool = True
    #: the most training samples of an inner fold (a seeded subsample in time order, as
    #: ``max_train_samples``, which also applies; the inner test fold stays whole): the
    #: candidates are compared on fewer samples than the model is then fitted on, for
    #: speed (preset ``full``: 2000). None: every sample of the inner fold
    max_train_samples: int | None = Field(None, ge=MIN_SCORED, strict=True)

    def describe(self) -> str:
        """The tuning in words, for the label and the summary's choices."""
        cap = self.max_train_samples
        return (
            f"inner {self.inner_folds}-fold contiguous CV on the home task"
            + ("" if self.per_horizon else ", once (shortest horizon) for every horizon")
            + ("" if cap is None else f", at most {cap} training samples per inner fold")
        )

    @field_validator("grids")
    @classmethod
    def _candidates(cls, grids: dict[str, dict[str, list[Any]]]) -> dict[str, dict[str, list]]:
        """Every parameter has candidates, none twice (each is fitted once per inner fold
        and tuning unit), and a grid has at most ``MAX_CANDIDATES`` combinations."""
        for algorithm, grid in grids.items():
            for param, values in grid.items():
                if not values:
                    raise ValueError(f"grid {algorithm}.{param} has no candidate values")
                if repeated(values):
                    raise ValueError(
                        f"grid {algorithm}.{param}: repeated candidate {repeated(values)[0]!r}"
                    )
            combinations = math.prod(len(values) for values in grid.values())
            if combinations > MAX_CANDIDATES:
                raise ValueError(
                    f"grid {algorithm} has {combinations:,} combinations of candidates, above "
                    f"the bound of {MAX_CANDIDATES:,} (each is fitted on every inner fold of "
                    "every tuning unit); choose fewer candidates"
                )
        return grids


Resample = Literal["participants_then_folds", "folds", "participants"]


class StatisticsConfig(Strict):
    """How the uncertainty of the headline numbers is estimated (``docs/protocol.md``
    section 6.5): ``bootstrap`` resamples, percentile intervals at ``confidence``, drawn
    with the study seed. ``resample`` says what is redrawn: participants, then the folds
    of each drawn participant (default: both sources of variation), only the folds (the
    participants taken as fixed), or only the participants. None of it changes a unit."""

    bootstrap: int = Field(1000, ge=1, le=MAX_BOOTSTRAP, strict=True)
    confidence: float = Field(0.95, gt=0, lt=1)
    resample: Resample = "participants_then_folds"


CalibrationKind = Literal["auto", "within_task", "cross_task"]


class IntervalCalibrationConfig(Strict):
    """Where the conformal intervals (field ``intervals``) learn how far off a model is
    (``docs/uncertainty.md``). ``within_task``: on the first half of each training
    task's held-out fold (``exogen.evaluation.conformal``). ``cross_task``: on the
    residuals, on each member of the training set, of the same model fitted on the other
    members (``exogen.evaluation.cross_task``), for training sets of two members or more
    (one-member sets calibrate within their task). ``auto`` (default): ``cross_task``
    for a training set of two members or more, ``within_task`` for one. ``scale:
    learned`` (cross-task only) makes the width follow a learned difficulty sigma(x);
    ``guard`` takes the largest of the members' own quantiles. With ``scale: learned`` a
    fitted model also flags each row whose difficulty is above the level ``flag_level``
    of the training tasks' (``exogen.evaluation.cross_task.DifficultyFlag``). A plain
    name stands for ``{kind: name}``."""

    kind: CalibrationKind = "auto"
    scale: Literal["constant", "learned"] = "constant"
    guard: bool = False
    flag_level: float = Field(0.9, gt=0, lt=1)

    @model_validator(mode="before")
    @classmethod
    def _a_name(cls, data: Any) -> Any:
        return {"kind": data} if isinstance(data, str) else data

    @model_validator(mode="after")
    def _cross_task_options(self) -> IntervalCalibrationConfig:
        if self.kind == "within_task" and (self.scale != "constant" or self.guard):
            raise ValueError(
                "field 'interval_calibration': scale 'learned' and guard calibrate across "
                "tasks; valid: kind 'cross_task' or 'auto' with them, or scale 'constant' "
                "and guard false"
            )
        return self

    def crosses(self, members: int) -> bool:
        """Whether a training set of ``members`` members calibrates across them."""
        return members >= 2 and self.kind != "within_task"
