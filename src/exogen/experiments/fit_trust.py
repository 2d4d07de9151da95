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
is in docs/uncertainty.md. The learned scale of a study is not carried by a model file:
asked of ``exogen fit``, it is refused in one line.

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
from typing import Any

import numpy as np
import pandas as pd

from exogen.config.parts import IntervalCalibrationConfig
from exogen.data.schema import ROW
from exogen.errors import ConfigError
from exogen.evaluation.conformal import Calibration, calibration_split, level_name
from exogen.evaluation.cross_task import equal_weight_quantile, guard_quantile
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
#: the same, calibrated across the training tasks
ACROSS_METHOD = (
    "across tasks: absolute residuals on each training task of a model fitted on the "
    "others, their quantile with every task weighted alike, around the fitted model"
)


def calibrate_fitted(
    build: ModelBuild,
    context: tuple[ModelRegistry, Mapping[str, Any], int | None],
    parts: Sequence[Samples],
    options: tuple[int, Sequence[float], IntervalCalibrationConfig],
) -> tuple[dict[str, Any], float]:
    """``calibrate_across`` when ``options``' calibration crosses the ``parts`` (one per
    task), else ``calibrate`` on its number of folds."""
    n_folds, levels, calibration = options
    if not calibration.crosses(len(parts)):
        return calibrate(build, context, parts, (n_folds, levels))
    if calibration.scale != "constant":
        raise ConfigError(
            "field 'interval_calibration.scale': a fitted model carries intervals of "
            f"constant width, not {calibration.scale!r}; valid: constant"
        )
    return calibrate_across(build, context, parts, (levels, calibration.guard))


def calibrate_across(
    build: ModelBuild,
    context: tuple[ModelRegistry, Mapping[str, Any], int | None],
    parts: Sequence[Samples],
    options: tuple[Sequence[float], bool],
) -> tuple[dict[str, Any], float]:
    """The calibration metadata and OOD threshold of a model trained on ``parts``, from
    models fitted without each part in turn and scored on it (see the module)."""
    registry, tuned, max_train = context
    levels, guard = options
    recipe = build.recipe
    residuals, groups, scores = [], [], []
    for k, held in enumerate(parts):
        training = pool([part for j, part in enumerate(parts) if j != k])
        training = restrict(training, max_train, derived_seed(build.seed, "across", k))
        model = build_unit_model(registry, build, tuned)
        model.fit(recipe.sample_features(training), training.Y)
        X = recipe.sample_features(held)
        predicted = np.asarray(model.predict(X)).reshape(len(X), -1)
        residuals.append(np.abs(held.Y.reshape(len(X), -1) - predicted))
        groups.append(np.full(len(X), k))
        scores.append(OodReference.fit(recipe.sample_features(training)).score(X))
    values, members = np.concatenate(residuals), np.concatenate(groups)
    quantile = guard_quantile if guard else equal_weight_quantile
    calibration = Calibration(
        len(values), {level_name(v): quantile(values, members, v) for v in levels}
    )
    method = ACROSS_METHOD + (", the largest task's quantile (guard)" if guard else "")
    record = {**calibration.to_dict(), "method": method, "ood_neighbours": K_NEIGHBOURS}
    return record, flag_threshold(np.concatenate(scores))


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


def interval_columns(
    table: pd.DataFrame,
    position: np.ndarray,
    predicted: np.ndarray,
    trust: tuple[Calibration, np.ndarray, float],
) -> pd.DataFrame:
    """``table`` (``FittedModel.predict``'s) with, per level and output,
    ``lower_<level>_<output>`` and ``upper_<level>_<output>``, then ``ood_score`` and
    ``ood`` (True flagged, False not: a nullable boolean); NaN (NA) on the rows without a
    prediction."""
    calibration, scores, threshold = trust
    outputs = [c for c in table.columns if c not in (ROW, REASON)]
    columns: dict[str, np.ndarray] = {}
    for name, (lower, upper) in calibration.bounds(predicted).items():
        for j, output in enumerate(outputs):
            columns[f"lower_{name}_{output}"] = _placed(len(table), position, lower[:, j])
            columns[f"upper_{name}_{output}"] = _placed(len(table), position, upper[:, j])
    columns["ood_score"] = _placed(len(table), position, scores)
    flags = pd.array(np.full(len(table), pd.NA), dtype="boolean")  # written True, False or ""
    flags[position] = scores > threshold
    extra = pd.DataFrame(columns, index=table.index).assign(ood=flags)
    return pd.concat([table.drop(columns=REASON), extra, table[[REASON]]], axis=1)


def _placed(n: int, position: np.ndarray, values: np.ndarray) -> np.ndarray:
    column = np.full(n, np.nan)
    column[position] = values
    return column
