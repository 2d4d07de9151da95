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

from collections.abc import Sequence
from dataclasses import dataclass
from types import SimpleNamespace
from typing import Any, Protocol

import numpy as np
import pandas as pd

from exogen.data.schema import BLOCK, INPUTS, PARTICIPANT, RECORDING, ROW, STATE, TASK
from exogen.errors import ConfigError, DataError
from exogen.evaluation.metrics import ErrorStats, skill, skill_average
from exogen.evaluation.rollout import STATE_COLUMNS, roll_out, rollout_targets
from exogen.models.residual import stack_features
from exogen.samples import (
    DELTA_TARGETS,
    RowMargin,
    build_samples,
    output_quantities,
    rollout_windows,
)

#: the naive references a score can be measured against (``docs/forecasting.md``)
REFERENCES: tuple[str, ...] = ("same_step", "zero_delta")


class Applicable(Protocol):
    """What scoring and simulating need of a fitted model (``FittedModel``)."""

    @property
    def metadata(self) -> dict[str, Any]: ...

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


def task_frames(frame: pd.DataFrame, signals: Sequence[str]) -> list[pd.DataFrame]:
    """The (participant, task) parts of ``frame``, in the order they appear; a frame
    without the bookkeeping columns or the ``signals`` read is a ``DataError``."""
    wanted = dict.fromkeys([PARTICIPANT, TASK, RECORDING, BLOCK, ROW, *signals])
    missing = [name for name in wanted if name not in frame.columns]
    if missing:
        raise DataError(
            f"missing column(s) {missing}: a canonical frame (load_task, or "
            "load_dataset(...).frame()) is needed",
            file=frame.attrs.get("source"),
        )
    parts = [part for _, part in frame.groupby([PARTICIPANT, TASK], sort=False, observed=True)]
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
    meta = model.metadata
    horizon = meta["horizon"] if horizon is None else horizon
    prediction = _prediction_kind(meta, horizon)
    if reference is not None and reference not in REFERENCES:
        raise ConfigError(
            f"field 'reference': unknown reference {reference!r}; valid: {', '.join(REFERENCES)}"
        )
    if reference is not None and meta["target"] not in DELTA_TARGETS:
        raise ConfigError(
            f"field 'reference': a reference predicts a change, and the model's target "
            f"{meta['target']!r} is not one; valid targets: {', '.join(DELTA_TARGETS)}"
        )
    parts = task_frames(frame, _signals(meta, prediction))
    pieces = [
        (_direct if prediction == "direct" else _rolled)(model, part, horizon) for part in parts
    ]
    truth, guess, last = (np.concatenate([piece[i] for piece in pieces]) for i in range(3))
    if len(truth) == 0:
        raise DataError(
            f"no row of the frame has the {meta['rows_before']} row(s) of history and "
            f"{horizon} step(s) ahead a score at horizon {horizon} needs",
            file=frame.attrs.get("source"),
        )
    return _scored(meta, (truth, guess, last), reference, horizon, prediction)


def _signals(meta: dict[str, Any], prediction: str) -> list[str]:
    """The columns a score or a rollout reads: the model's inputs and its outputs'
    quantities; a rollout carries every input along its trajectory."""
    if prediction == "rollout":
        return list(INPUTS)
    return [*meta["inputs"], *output_quantities(meta["target"])]


def _prediction_kind(meta: dict[str, Any], horizon: int) -> str:
    """``direct`` at the model's horizon, ``rollout`` beyond it for a one-step model of
    the state changes; any other horizon is a ``ConfigError``."""
    if horizon == meta["horizon"]:
        return "direct"
    if meta["horizon"] == 1 and meta["target"] == "forward_delta" and horizon > 1:
        return "rollout"
    raise ConfigError(
        f"field 'horizon': the model predicts {meta['horizon']} step(s) ahead; valid: "
        f"{meta['horizon']}" + (", or any longer one by rollout" if meta["horizon"] == 1 else "")
    )


def _direct(model: Applicable, part: pd.DataFrame, horizon: int) -> tuple[np.ndarray, ...]:
    """(truth, prediction, last step) of the rows of one task with the model's history,
    a predecessor (the reference's last step) and ``horizon`` rows ahead."""
    meta = model.metadata
    samples = build_samples(
        part,
        inputs=tuple(meta["inputs"]),
        target=meta["target"],
        history=meta["history"],
        history_form=meta["history_form"],
        horizon=horizon,
        margin=RowMargin(before=max(meta["rows_before"], 1), after=horizon),
    )
    values = stack_features(meta["reads"], samples.X, samples.last_step)
    guess = model.predict_features(values) if len(values) else samples.Y
    last = samples.last_step if samples.last_step is not None else np.full_like(samples.Y, np.nan)
    return samples.Y, guess, last


def _rolled(model: Applicable, part: pd.DataFrame, horizon: int) -> tuple[np.ndarray, ...]:
    """(truth, prediction, last step) of the rollouts from every row of one task."""
    windows = _windows(model.metadata, part, horizon, stride=1)
    if len(windows) == 0:
        empty = np.zeros((0, len(STATE)))
        return empty, empty, empty
    trajectory = _trajectory(model, windows)
    return rollout_targets(windows, trajectory, horizon)


def _windows(meta: dict[str, Any], part: pd.DataFrame, steps: int, stride: int) -> Any:
    """The rollout windows of one task: a predecessor for the last step, the history."""
    return rollout_windows(part, before=max(meta["rows_before"], 1), steps=steps, stride=stride)


def _trajectory(model: Applicable, windows: Any) -> np.ndarray:
    """The study's rollout of ``model`` from ``windows``."""
    meta = model.metadata
    return roll_out(
        SimpleNamespace(predict=model.predict_features),
        windows,
        input_columns=tuple(meta["inputs"]),
        history=meta["history"],
        history_form=meta["history_form"],
        features=meta["reads"],
    )


def _scored(
    meta: dict[str, Any],
    arrays: tuple[np.ndarray, ...],
    reference: str | None,
    horizon: int,
    prediction: str,
) -> Score:
    """The ``Score`` of predictions ``guess`` of ``truth``, against ``reference``."""
    truth, guess, last = arrays
    stats = ErrorStats.of(truth, guess)
    averaging = meta.get("config", {}).get("r2_averaging", "uniform")
    per_output_skill = np.full(truth.shape[1], np.nan)
    if reference is not None:
        baseline = np.zeros_like(truth) if reference == "zero_delta" else horizon * last
        per_output_skill = skill(stats.sse, ErrorStats.of(truth, baseline).sse, stats.sst)
    outputs = pd.DataFrame(
        {
            "output": list(meta["outputs"]),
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
    meta = model.metadata
    if meta["horizon"] != 1 or meta["target"] != "forward_delta":
        raise ConfigError(
            f"field 'horizon': simulate rolls out a model of the one-step state changes "
            f"(horizon 1, target forward_delta); this one has horizon {meta['horizon']}, "
            f"target {meta['target']!r}"
        )
    if horizon < 1 or stride < 1:
        raise ConfigError(f"field 'horizon': need horizon >= 1 and stride >= 1; got {horizon}")
    parts = task_frames(frame, _signals(meta, "rollout"))
    tables = [_simulated(model, part, horizon, stride) for part in parts]
    return pd.concat(tables, ignore_index=True)


def _simulated(model: Applicable, part: pd.DataFrame, horizon: int, stride: int) -> pd.DataFrame:
    """``simulate``'s rows of one task."""
    windows = _windows(model.metadata, part, horizon, stride)
    states = np.zeros((0, horizon, len(STATE)))
    if len(windows):
        trajectory = _trajectory(model, windows)
        states = trajectory[:, windows.before + 1 :, STATE_COLUMNS]
    table = pd.DataFrame(states.reshape(-1, len(STATE)), columns=list(STATE))
    table.insert(0, "step", np.tile(np.arange(1, horizon + 1), len(windows)))
    table.insert(0, ROW, np.repeat(windows.rows, horizon))
    table.insert(0, TASK, part[TASK].iloc[0] if len(part) else "")
    table.insert(0, PARTICIPANT, part[PARTICIPANT].iloc[0] if len(part) else 0)
    return table
