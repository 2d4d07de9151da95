"""A fitted model applied in a notebook: scored against a naive reference, and rolled out.

``score`` answers "how much better than constant velocity is this model on these
recordings?" without a study: it builds the targets at the horizon asked for with the
study's own sample builder (``exogen.samples.build_samples``), feeds the model what it
was trained to read, and scores it with the study's statistics (``ErrorStats``,
``skill``). Scores are fractions, scikit-learn's convention (R^2 of 1 is perfect, 0 is no
better than the mean); the results table and the paper give R^2 in percent (its
``value`` is ``100 * r2``) and skill as a fraction, and ``Score.percent`` names that
convention where a number is compared with them.

``simulate`` feeds a one-step model its own predicted states, through the study's rollout
(``exogen.evaluation.rollout.roll_out``), so a simulation here is the study's rollout.

A frame may hold several participants and tasks (``load_dataset(...).frame()``): every
(participant, task) part is cut into its own segments, since a task's rows never
continue another's.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from types import SimpleNamespace
from typing import Any, Protocol

import numpy as np
import pandas as pd

from exogen.data.schema import BLOCK, INPUTS, PARTICIPANT, RECORDING, ROW, STATE, TASK
from exogen.errors import ConfigError, DataError
from exogen.evaluation.metrics import ErrorStats, reference_sse, skill, skill_average
from exogen.evaluation.rollout import STATE_COLUMNS, roll_out, rollout_targets
from exogen.experiments.entry_checks import (
    check_task_values,
    checked_frame,
    checked_model,
    checked_scored,
    checked_steps,
)
from exogen.models.recipe import ModelRecipe
from exogen.references import REFERENCES
from exogen.samples import (
    DELTA_TARGETS,
    RowMargin,
    output_quantities,
    rollout_windows,
)


class Applicable(Protocol):
    """What scoring and simulating need of a fitted model (``FittedModel``)."""

    @property
    def recipe(self) -> ModelRecipe: ...

    @property
    def metadata(self) -> Mapping[str, Any]: ...

    def predict_features(self, values: np.ndarray) -> np.ndarray: ...


@dataclass(frozen=True)
class Score:
    """A model's score on some recordings, as fractions (scikit-learn's convention).

    ``skill`` is ``1 - MSE / MSE of the reference`` averaged over the outputs (0: no
    better than the reference, 1: perfect; NaN without a reference), ``r2`` the
    coefficient of determination averaged as the model's config says
    (``r2_averaging``), ``n`` the samples scored, ``prediction`` ``direct`` or
    ``rollout``, and ``outputs`` one row per output (``output``, ``skill``, ``r2``).

    Examples
    --------
    >>> import exogen
    >>> config = exogen.build_config(
    ...     {"dataset": {"name": "synthetic", "params": {"participants": 1, "blocks": 2}}}
    ... )
    >>> model = exogen.fit_model("same_step", participant=1, tasks=["H"], config=config)
    >>> frame = exogen.get_dataset("synthetic", participants=1, blocks=2).load_task(1, "V")
    >>> result = exogen.score(model, frame, reference="same_step")  # the reference itself
    >>> result.skill, list(result.outputs.columns)
    (0.0, ['output', 'skill', 'r2'])
    """

    skill: float
    r2: float
    reference: str | None
    horizon: int
    prediction: str
    n: int
    outputs: pd.DataFrame

    def percent(self) -> dict[str, float]:
        """The paper's and the results table's convention: R^2 in percent, skill as a
        fraction (``value`` of the rows ``metric == "r2"`` and ``"skill_vs_same_step"``).

        Examples
        --------
        >>> import pandas as pd
        >>> Score(0.25, 0.5, "same_step", 1, "direct", 10, pd.DataFrame()).percent()
        {'r2': 50.0, 'skill_vs_same_step': 0.25}
        """
        skill = {f"skill_vs_{self.reference}": self.skill} if self.reference else {}
        return {"r2": 100.0 * self.r2, **skill}


def task_frames(frame: Any, signals: Sequence[str], entry: str) -> list[pd.DataFrame]:
    """The (participant, task) parts of ``frame``, in the order they appear, each checked
    as every entry checks a frame (``entry_checks.checked_frame``); a frame without the
    bookkeeping columns or the ``signals`` read is a ``DataError``."""
    checked_frame(frame, [PARTICIPANT, TASK, RECORDING, BLOCK, ROW, *signals], entry)
    parts = [part for _, part in frame.groupby([PARTICIPANT, TASK], sort=False, observed=True)]
    for part in parts:
        check_task_values(part, entry)
    return [part.reset_index(drop=True) for part in parts]


def score(
    model: Applicable,
    frame: pd.DataFrame,
    *,
    reference: str | None = "same_step",
    horizon: int | None = None,
) -> Score:
    """Score ``model`` on ``frame`` against ``reference`` at ``horizon`` steps ahead.

    Parameters
    ----------
    model : FittedModel
        A model of ``exogen.fit_model`` or ``exogen.load_model``.
    frame : pandas.DataFrame
        Canonical recordings: one task (``load_task``) or several
        (``load_dataset(...).frame()``).
    reference : {"same_step", "zero_delta"} or None
        The naive reference of the skill: constant velocity, or persistence.
    horizon : int, optional
        Steps ahead (default: the model's). A horizon-1 model of the state changes is
        scored at a longer horizon by rollout (``simulate``).

    Returns
    -------
    Score
        Skill and R^2 as fractions (``Score.percent`` gives the paper's convention).

    Examples
    --------
    >>> import exogen
    >>> config = exogen.build_config(
    ...     {
    ...         "dataset": {"name": "synthetic", "params": {"participants": 1, "blocks": 2}},
    ...         "history": 1,
    ...     }
    ... )
    >>> model = exogen.fit_model("ridge", participant=1, tasks=["H", "V"], config=config)
    >>> frame = exogen.load_dataset("synthetic", participants=1, blocks=2).frame(tasks=["E"])
    >>> result = exogen.score(model, frame, reference="same_step")
    >>> result.prediction, result.horizon, 0 < result.skill < 1, 0 < result.r2 < 1
    ('direct', 1, True, True)
    >>> exogen.score(model, frame, horizon=5).prediction
    'rollout'
    """
    recipe = checked_model(model, "score").recipe
    horizon = recipe.horizon if horizon is None else checked_steps(horizon, "horizon", "score")
    prediction = _prediction_kind(recipe, horizon)
    if reference is not None and reference not in REFERENCES:
        raise ConfigError(
            f"field 'reference': unknown reference {reference!r}; valid: "
            f"{', '.join(sorted(REFERENCES))}"
        )
    if reference is not None and recipe.target not in DELTA_TARGETS:
        raise ConfigError(
            f"field 'reference': a reference predicts a change, and the model's target "
            f"{recipe.target!r} is not one; valid targets: {', '.join(DELTA_TARGETS)}"
        )
    parts = task_frames(frame, _signals(recipe, prediction), "score")
    pieces = [
        (_direct if prediction == "direct" else _rolled)(model, part, horizon) for part in parts
    ]
    truth, guess, last = (np.concatenate([piece[i] for piece in pieces]) for i in range(3))
    if len(truth) == 0:
        raise _no_window(recipe.rows_before, horizon, "a score", frame)
    checked_scored(len(truth), frame.attrs.get("source"))
    averaging = model.metadata.get("config", {}).get("r2_averaging", "uniform")
    return _scored(recipe, (truth, guess, last), (reference, averaging), (horizon, prediction))


def _no_window(before: int, horizon: int, what: str, frame: pd.DataFrame) -> DataError:
    """No row of ``frame`` has the rows before and after it ``what`` needs, within one
    threshold block (PeARL's blocks hold about 196 rows)."""
    return DataError(
        f"no row of the frame has the {before} row(s) of history and {horizon} step(s) "
        f"ahead {what} at horizon {horizon} needs (within one threshold block of a "
        "recording)",
        file=frame.attrs.get("source"),
    )


def _signals(recipe: ModelRecipe, prediction: str) -> list[str]:
    """The columns a score or a rollout reads: the model's inputs and its outputs'
    quantities; a rollout carries every input along its trajectory."""
    if prediction == "rollout":
        return list(INPUTS)
    return [*recipe.inputs, *output_quantities(recipe.target)]


def _prediction_kind(recipe: ModelRecipe, horizon: int) -> str:
    """``direct`` at the model's horizon, ``rollout`` beyond it for a one-step model of
    the state changes; any other horizon is a ``ConfigError``."""
    if horizon == recipe.horizon:
        return "direct"
    if recipe.horizon == 1 and recipe.target == "forward_delta" and horizon > 1:
        return "rollout"
    raise ConfigError(
        f"field 'horizon': the model predicts {recipe.horizon} step(s) ahead; valid: "
        f"{recipe.horizon}" + (", or any longer one by rollout" if recipe.horizon == 1 else "")
    )


def _direct(model: Applicable, part: pd.DataFrame, horizon: int) -> tuple[np.ndarray, ...]:
    """(truth, prediction, last step) of the rows of one task with the model's history,
    a predecessor (the reference's last step) and ``horizon`` rows ahead."""
    recipe = model.recipe
    margin = RowMargin(before=max(recipe.rows_before, 1), after=horizon)
    samples = recipe.samples(part, horizon, margin)
    values = recipe.sample_features(samples)
    guess = model.predict_features(values) if len(values) else samples.Y
    last = samples.last_step if samples.last_step is not None else np.full_like(samples.Y, np.nan)
    return samples.Y, guess, last


def _rolled(model: Applicable, part: pd.DataFrame, horizon: int) -> tuple[np.ndarray, ...]:
    """(truth, prediction, last step) of the rollouts from every row of one task."""
    windows = _windows(model.recipe, part, horizon, stride=1)
    if len(windows) == 0:
        empty = np.zeros((0, len(STATE)))
        return empty, empty, empty
    trajectory = _trajectory(model, windows)
    return rollout_targets(windows, trajectory, horizon)


def _windows(recipe: ModelRecipe, part: pd.DataFrame, steps: int, stride: int) -> Any:
    """The rollout windows of one task: a predecessor for the last step, the history."""
    return rollout_windows(part, before=max(recipe.rows_before, 1), steps=steps, stride=stride)


def _trajectory(model: Applicable, windows: Any) -> np.ndarray:
    """The study's rollout of ``model`` from ``windows``."""
    return roll_out(SimpleNamespace(predict=model.predict_features), windows, model.recipe)


def _scored(
    recipe: ModelRecipe,
    arrays: tuple[np.ndarray, ...],
    measure: tuple[str | None, str],
    where: tuple[int, str],
) -> Score:
    """The ``Score`` of predictions ``guess`` of ``truth`` at ``horizon``, against
    ``reference``, R^2 averaged as ``averaging`` says."""
    (truth, guess, last), (reference, averaging), (horizon, prediction) = arrays, measure, where
    stats = ErrorStats.of(truth, guess)
    per_output_skill = np.full(truth.shape[1], np.nan)
    if reference is not None:
        baseline = reference_sse([reference], truth, last, horizon)[reference]
        per_output_skill = skill(stats.sse, np.asarray(baseline), stats.sst)
    outputs = pd.DataFrame(
        {
            "output": list(recipe.outputs),
            "skill": per_output_skill,
            "r2": stats.r2() / 100.0,
        }
    )
    return Score(
        skill=skill_average(per_output_skill),
        r2=stats.r2_average(averaging) / 100.0,
        reference=reference,
        horizon=horizon,
        prediction=prediction,
        n=len(truth),
        outputs=outputs,
    )


def simulate(
    model: Applicable, frame: pd.DataFrame, horizon: int, *, stride: int = 1
) -> pd.DataFrame:
    """Roll a one-step model out ``horizon`` steps from every ``stride``-th row of
    ``frame`` that has the history and ``horizon`` recorded rows ahead in its segment:
    the model's predicted states replace the recorded ones, the thresholds and efforts
    stay as recorded.

    Returns
    -------
    pandas.DataFrame
        One row per start and step: ``participant``, ``task``, ``row`` (the start's
        row), ``step`` (1 to ``horizon``) and the predicted state columns
        (``exogen.data.schema.STATE``).

    Examples
    --------
    >>> import exogen
    >>> config = exogen.build_config(
    ...     {"dataset": {"name": "synthetic", "params": {"participants": 1, "blocks": 2}}}
    ... )
    >>> model = exogen.fit_model("ridge", participant=1, tasks=["H"], config=config)
    >>> frame = exogen.get_dataset("synthetic", participants=1, blocks=2).load_task(1, "E")
    >>> paths = model.simulate(frame, horizon=3, stride=50)
    >>> paths[["row", "step"]].head(4).values.tolist()
    [[1, 1], [1, 2], [1, 3], [51, 1]]
    """
    recipe = checked_model(model, "simulate").recipe
    if recipe.horizon != 1 or recipe.target != "forward_delta":
        raise ConfigError(
            f"field 'horizon': simulate rolls out a model of the one-step state changes "
            f"(horizon 1, target forward_delta); this one has horizon {recipe.horizon}, "
            f"target {recipe.target!r}"
        )
    horizon = checked_steps(horizon, "horizon", "simulate")
    stride = checked_steps(stride, "stride", "simulate")
    parts = task_frames(frame, _signals(recipe, "rollout"), "simulate")
    tables = [_simulated(model, part, horizon, stride) for part in parts]
    if not any(len(table) for table in tables):  # an empty table said nothing before
        raise _no_window(max(recipe.rows_before, 1), horizon, "a simulation", frame)
    return pd.concat(tables, ignore_index=True)


def _simulated(model: Applicable, part: pd.DataFrame, horizon: int, stride: int) -> pd.DataFrame:
    """``simulate``'s rows of one task."""
    windows = _windows(model.recipe, part, horizon, stride)
    states = np.zeros((0, horizon, len(STATE)))
    if len(windows):
        trajectory = _trajectory(model, windows)
        states = trajectory[:, windows.before + 1 :, STATE_COLUMNS]
    table = pd.DataFrame(states.reshape(-1, len(STATE)), columns=list(STATE))
    # no window, no steps: a horizon of 10**9 allocated its 8 GB of steps for nothing
    steps = np.arange(1, horizon + 1) if len(windows) else np.empty(0, dtype=np.int64)
    table.insert(0, "step", np.tile(steps, len(windows)))
    table.insert(0, ROW, np.repeat(windows.rows, horizon))
    table.insert(0, TASK, part[TASK].iloc[0])
    table.insert(0, PARTICIPANT, part[PARTICIPANT].iloc[0])
    return table
