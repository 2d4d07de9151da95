"""The calibration a fitted model carries when its config asks for ``intervals``.

A study calibrates each fold model on the first half of its held-out folds
(``exogen.evaluation.conformal``). A fitted model (``exogen.experiments.fitted``) is
trained on every sample, so none is held out from it: it is calibrated the way
cross-conformal prediction does it. Each task's samples are cut into the config's
contiguous folds; a model of the same kind is fitted on the other folds of every task
(restricted as the fitted model is), and its absolute residuals on the first half of
each held-out fold are the nonconformity scores. Their conformal quantile at each level,
pooled over the folds, is the half-width around the fitted model's prediction. The
fitted model learned from more samples than any fold model, so its residuals are if
anything smaller: the intervals are at least as wide as split-conformal ones would be.

A model fitted on two tasks or more is calibrated across them by default (the config's
``interval_calibration``, ``exogen.evaluation.cross_task``): for each task in turn, a
model of the same kind is fitted on the other tasks and its absolute residuals on that
task, every task weighted alike, give the half-widths (with ``guard``, the largest of the
tasks' own quantiles); the OOD flag's threshold is the quantile of each task's scores
against the other tasks' inputs. What that promises for a task never seen, and what not,
is in docs/uncertainty.md. With ``scale: learned`` the widths follow a difficulty sigma(x)
learned on those residuals (``exogen.evaluation.cross_task.Difficulty``, carried in the
model file), and each row gets a difficulty score and flag (``DifficultyFlag``, at the
config's ``flag_level``): the rows a controller should trust least.

The OOD reference is the nearest-neighbour index of the fitted model's training inputs
(``exogen.evaluation.ood``); its flag threshold is the conformal quantile of the
calibration samples' scores, each against its own fold model's training inputs (a
sample scored against an index that holds it would score 0). The fitted model's index
holds more samples than any fold model's, so its distances are if anything shorter and
the flag fires at most as often as its level says (measured: 1.2% of new samples of the
linear test system, ``tests/experiments/test_fitted_intervals.py``, against 5%).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
import pandas as pd

from exogen.config.parts import IntervalCalibrationConfig
from exogen.data.schema import ROW
from exogen.errors import ConfigError, DataError
from exogen.evaluation.conformal import Calibration, calibration_split, level_name
from exogen.evaluation.cross_task import (
    CrossCalibration,
    CrossTask,
    Difficulty,
    DifficultyFlag,
)
from exogen.evaluation.folds import fold_indices
from exogen.evaluation.ood import K_NEIGHBOURS, OodReference, flag_threshold
from exogen.evaluation.resolved import ModelRegistry
from exogen.evaluation.units import ModelBuild
from exogen.evaluation.work import build_unit_model, derived_seed, restrict
from exogen.samples import Samples, pool

#: the column of ``FittedModel.predict``'s table that says why a row has no prediction
REASON = "reason"

#: what a model file's ``calibration`` says of how it was made
METHOD = (
    "cross-conformal: absolute residuals of fold models on the first half of each "
    "held-out contiguous fold, their conformal quantile around the fitted model"
)
#: the ``calibration`` entry of a model file whose widths follow a learned difficulty:
#: its flag's level, reference and threshold (``DifficultyFlag``); absent: constant widths
SCALE = "learned_scale"
#: what the method says of a learned scale
LEARNED_METHOD = (
    ", each divided by a learned difficulty sigma(x) (boosters of |residual| fitted on the "
    "other tasks): the interval is prediction +- q sigma(x)"
)
#: the same, calibrated across the training tasks
ACROSS_METHOD = (
    "across tasks: absolute residuals on each training task of a model fitted on the "
    "others, their quantile with every task weighted alike, around the fitted model"
)


@dataclass(frozen=True)
class Calibrated:
    """What calibrating a fitted model gives: the model file's ``calibration`` record (the
    OOD flag's threshold included) and, with a learned scale, the difficulty sigma(x)."""

    record: dict[str, Any]
    difficulty: Difficulty | None = None


def calibrate_fitted(
    build: ModelBuild,
    context: tuple[ModelRegistry, Mapping[str, Any], int | None],
    parts: Sequence[Samples],
    options: tuple[int, Sequence[float], IntervalCalibrationConfig],
) -> Calibrated:
    """``calibrate_across`` when ``options``' calibration crosses the ``parts`` (one per
    task), else ``calibrate`` on its number of folds."""
    n_folds, levels, calibration = options
    if not calibration.crosses(len(parts)):
        record, threshold = calibrate(build, context, parts, (n_folds, levels))
        return Calibrated({**record, "ood_threshold": threshold})
    return calibrate_across(build, context, parts, (levels, calibration))


def calibrate_across(
    build: ModelBuild,
    context: tuple[ModelRegistry, Mapping[str, Any], int | None],
    parts: Sequence[Samples],
    options: tuple[Sequence[float], IntervalCalibrationConfig],
) -> Calibrated:
    """The calibration of a model trained on ``parts`` from models fitted without each
    part in turn and scored on it (see the module)."""
    registry, tuned, max_train = context
    levels, config = options
    recipe = build.recipe
    inner, scores = [], []
    for k, held in enumerate(parts):
        training = pool([part for j, part in enumerate(parts) if j != k])
        training = restrict(training, max_train, derived_seed(build.seed, "across", k))
        model = build_unit_model(registry, build, tuned)
        model.fit(recipe.sample_features(training), training.Y)
        X = recipe.sample_features(held)
        predicted = np.asarray(model.predict(X)).reshape(len(X), -1)
        inner.append((X, held.Y.reshape(len(X), -1) - predicted))
        scores.append(OodReference.fit(recipe.sample_features(training)).score(X))
    spec = CrossTask(config.scale, config.guard)
    seed = derived_seed(build.seed, "difficulty", 0)
    across, sigma, groups = CrossCalibration.fitted(inner, levels, spec, seed)
    widths = {name: q.tolist() for name, q in across.multipliers.items()}
    method = ACROSS_METHOD + (", the largest task's quantile (guard)" if config.guard else "")
    record: dict[str, Any] = {"n": len(groups), "half_widths": widths, "method": method}
    if across.difficulty is not None:
        flag = DifficultyFlag.of(sigma, groups, config.flag_level)
        record["method"] += LEARNED_METHOD
        record[SCALE] = {
            "flag_level": config.flag_level,
            "reference": flag.reference.tolist(),
            "threshold": flag.threshold,
        }
    record.update(ood_neighbours=K_NEIGHBOURS, ood_threshold=flag_threshold(np.concatenate(scores)))
    return Calibrated(record, across.difficulty)


def calibrate(
    build: ModelBuild,
    context: tuple[ModelRegistry, Mapping[str, Any], int | None],
    parts: Sequence[Samples],
    folds: tuple[int, Sequence[float]],
) -> tuple[dict[str, Any], float]:
    """The calibration metadata (levels, half-widths, sample count, method) and the OOD
    flag threshold of a model of ``build`` with ``tuned`` parameters trained on ``parts``
    (one per task), each fold model restricted to ``max_train`` samples, from ``n_folds``
    folds of each (see the module)."""
    registry, tuned, max_train = context
    n_folds, levels = folds
    recipe = build.recipe
    truth, predicted, scores = [], [], []
    for k in range(n_folds):
        cuts = [fold_indices(len(part), n_folds)[k] for part in parts]
        training = pool([part.take(train) for part, (train, _) in zip(parts, cuts, strict=True)])
        training = restrict(training, max_train, derived_seed(build.seed, "calibrate", k))
        held = [calibration_split(test)[0] for _, test in cuts]
        target = pool([part.take(first) for part, first in zip(parts, held, strict=True)])
        model = build_unit_model(registry, build, tuned)
        model.fit(recipe.sample_features(training), training.Y)
        X = recipe.sample_features(target)
        truth.append(target.Y)
        predicted.append(np.asarray(model.predict(X)).reshape(len(X), -1))
        scores.append(OodReference.fit(recipe.sample_features(training)).score(X))
    calibration = Calibration.of(np.concatenate(truth), np.concatenate(predicted), levels)
    record = {**calibration.to_dict(), "method": METHOD, "ood_neighbours": K_NEIGHBOURS}
    return record, flag_threshold(np.concatenate(scores))


def calibration_of(metadata: Mapping[str, Any], levels: Sequence[float]) -> Calibration:
    """The calibration a model file carries, at ``levels``: a ``ConfigError`` in one line
    when it carries none, or not at one of the levels."""
    record = metadata.get("calibration")
    if not record:
        raise ConfigError(
            "field 'intervals': the model was fitted without calibration, so it has no "
            "intervals; fit it again with `intervals: [0.9]` in its config or "
            "`exogen fit --intervals 0.9`"
        )
    calibration = Calibration.from_dict(record)
    missing = [level_name(v) for v in levels if level_name(v) not in calibration.half_widths]
    if missing:
        raise ConfigError(
            f"field 'intervals': the model is calibrated at {', '.join(calibration.half_widths)}"
            f", not at {', '.join(missing)}; valid: those levels"
        )
    names = [level_name(v) for v in levels]
    return Calibration(calibration.n, {name: calibration.half_widths[name] for name in names})


def difficulty_flag_of(metadata: Mapping[str, Any]) -> DifficultyFlag | None:
    """The difficulty flag a model file's calibration carries (None: constant widths)."""
    learned = metadata.get("calibration", {}).get(SCALE)
    if learned is None:
        return None
    return DifficultyFlag(np.asarray(learned["reference"], float), float(learned["threshold"]))


def difficulty_of(path: Path, plain: Any | None) -> Difficulty | None:
    """The learned difficulty of a model file's member (``Difficulty.to_plain``), None
    without one; one of another shape is a ``DataError`` naming the file."""
    if plain is None:
        return None
    try:
        return Difficulty.from_plain(plain)
    except (KeyError, TypeError, ValueError, AttributeError):
        raise DataError("damaged model file: its learned difficulty", file=path) from None


def row_trust(
    metadata: Mapping[str, Any],
    references: tuple[OodReference | None, Difficulty | None],
    calibration: Calibration,
    values: np.ndarray,
) -> RowTrust:
    """What a model's calibration (``metadata``'s, at the levels of ``calibration``),
    OOD reference and learned difficulty say of its feature rows ``values``."""
    ood, difficulty = references
    if ood is None:
        raise DataError("the model file has a calibration but no OOD reference: fit it again")
    flag = difficulty_flag_of(metadata)
    if (flag is None) != (difficulty is None):
        raise DataError(
            "the model file's calibration and its learned difficulty do not match: fit it again"
        )
    return RowTrust(
        calibration,
        ood.score(values),
        float(metadata["calibration"]["ood_threshold"]),
        difficulty.sigma(values) if difficulty is not None else None,
        flag,
    )


@dataclass(frozen=True)
class RowTrust:
    """What a calibrated model says of the rows it predicts, beside the predictions: the
    calibration, each row's OOD score and the flag's threshold, and with a learned scale
    each row's sigma(x) (rows x outputs) and the difficulty flag."""

    calibration: Calibration
    ood_scores: np.ndarray
    ood_threshold: float
    sigma: np.ndarray | None = None
    flag: DifficultyFlag | None = None

    def bounds(self, predicted: np.ndarray) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """Per level, the (lower, upper) bounds around ``predicted``."""
        if self.sigma is None:
            return self.calibration.bounds(predicted)
        centre = np.asarray(predicted, dtype=np.float64).reshape(self.sigma.shape)
        return {
            name: (centre - q * self.sigma, centre + q * self.sigma)
            for name, q in self.calibration.half_widths.items()
        }


class StepTrust(NamedTuple):
    """One streamed row (``FittedModel.step_with_trust``): the prediction and its
    interval per output, the OOD score and flag, and with a learned scale sigma(x) per
    output, the difficulty score and flag (None with constant widths). Until the history
    is full every number is NaN and every flag None."""

    prediction: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    ood_score: float
    ood: bool | None
    difficulty: np.ndarray | None = None
    difficulty_score: float | None = None
    difficult: bool | None = None


def step_trust(predicted: np.ndarray, trust: RowTrust) -> StepTrust:
    """The ``StepTrust`` of one feature row's ``predicted`` outputs (1 x outputs)."""
    ((lower, upper),) = trust.bounds(predicted).values()
    ood_score = float(trust.ood_scores[0])
    found = StepTrust(
        predicted.reshape(-1), lower[0], upper[0], ood_score, ood_score > trust.ood_threshold
    )
    if trust.sigma is None or trust.flag is None:
        return found
    score = float(trust.flag.scores(trust.sigma)[0])
    return found._replace(
        difficulty=trust.sigma[0], difficulty_score=score, difficult=score > trust.flag.threshold
    )


def missing_step(n_outputs: int, learned: bool) -> StepTrust:
    """The ``StepTrust`` of a row before the history is full."""
    nan = np.full(n_outputs, np.nan)
    found = StepTrust(nan, nan.copy(), nan.copy(), float("nan"), None)
    return (
        found._replace(difficulty=nan.copy(), difficulty_score=float("nan")) if learned else found
    )


def interval_columns(
    table: pd.DataFrame, position: np.ndarray, predicted: np.ndarray, trust: RowTrust
) -> pd.DataFrame:
    """``table`` (``FittedModel.predict``'s) with, per level and output,
    ``lower_<level>_<output>`` and ``upper_<level>_<output>``, then ``ood_score`` and
    ``ood`` (True flagged, False not: a nullable boolean), and with a learned scale
    ``difficulty_<output>`` (sigma(x), in the output's unit), ``difficulty_score`` and
    ``difficult`` (flagged); NaN (NA) on the rows without a prediction."""
    outputs = [c for c in table.columns if c not in (ROW, REASON)]
    columns: dict[str, np.ndarray] = {}
    for name, (lower, upper) in trust.bounds(predicted).items():
        for j, output in enumerate(outputs):
            columns[f"lower_{name}_{output}"] = _placed(len(table), position, lower[:, j])
            columns[f"upper_{name}_{output}"] = _placed(len(table), position, upper[:, j])
    columns["ood_score"] = _placed(len(table), position, trust.ood_scores)
    flags = {"ood": _flags(len(table), position, trust.ood_scores > trust.ood_threshold)}
    if trust.sigma is not None and trust.flag is not None:
        for j, output in enumerate(outputs):
            columns[f"difficulty_{output}"] = _placed(len(table), position, trust.sigma[:, j])
        scores = trust.flag.scores(trust.sigma)
        columns["difficulty_score"] = _placed(len(table), position, scores)
        flags["difficult"] = _flags(len(table), position, scores > trust.flag.threshold)
    extra = pd.DataFrame(columns, index=table.index).assign(**flags)
    return pd.concat([table.drop(columns=REASON), extra, table[[REASON]]], axis=1)


def _flags(n: int, position: np.ndarray, flagged: np.ndarray) -> Any:
    """A nullable boolean column: ``flagged`` at ``position``, NA elsewhere (written
    True, False or "")."""
    column = pd.array(np.full(n, pd.NA), dtype="boolean")
    column[position] = flagged
    return column


def _placed(n: int, position: np.ndarray, values: np.ndarray) -> np.ndarray:
    column = np.full(n, np.nan)
    column[position] = values
    return column
