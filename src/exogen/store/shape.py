"""Whether a stored unit record has the shape the results and tuning tables read.

A unit file whose checksum holds was written whole by exogen, but a writer with a bug
(or a hand-made file with a fresh checksum) could still leave statistics a table cannot
use: lists of another length than the outputs, a missing field, NaN sums. ``shape_problem``
names the first such fault, so that the store can reject the unit and the study
recompute it instead of writing a table from it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

#: the fields every record of a kind carries (besides key, kind and description)
FIT_FIELDS = ("outputs", "fit_seconds", "n_train", "n_train_available", "warnings")
TUNE_FIELDS = ("candidates", "chosen", "seconds", "warnings")


def shape_problem(record: Mapping[str, Any]) -> str | None:
    """The first fault of ``record`` as a short phrase, or ``None`` if it is well formed."""
    if not isinstance(record.get("description"), Mapping):
        return "field 'description' missing or not an object"
    kind = record.get("kind")
    if kind == "fit":
        return _missing(record, FIT_FIELDS) or _fit_problem(record)
    if kind == "tune":
        return _missing(record, TUNE_FIELDS) or _tune_problem(record)
    return f"field 'kind' is {kind!r}, expected 'fit' or 'tune'"


def _missing(record: Mapping[str, Any], fields: tuple[str, ...]) -> str | None:
    absent = [name for name in fields if name not in record]
    return f"field {absent[0]!r} missing" if absent else None


def _fit_problem(record: Mapping[str, Any]) -> str | None:
    outputs = record["outputs"]
    if not isinstance(outputs, list) or not outputs or not all(isinstance(o, str) for o in outputs):
        return "field 'outputs' is not a list of output names"
    if not _number(record["fit_seconds"]):
        return "field 'fit_seconds' is not a number"
    if "tests" not in record and "rollout" not in record:
        return "neither field 'tests' nor field 'rollout'"
    for task, scores in _items(record.get("tests", {})):
        problem = _stats_problem(scores, len(outputs))
        if problem:
            return f"tests.{task}: {problem}"
    for task, rollouts in _items(record.get("rollout", {})):
        if not isinstance(rollouts, Mapping) or not _number(rollouts.get("predict_seconds")):
            return f"rollout.{task}: not an object with a number 'predict_seconds'"
        for horizon, scores in rollouts.items():
            problem = None if horizon == "predict_seconds" else _stats_problem(scores, len(outputs))
            if problem:
                return f"rollout.{task}.{horizon}: {problem}"
    return None


def _items(value: Any) -> list[tuple[str, Any]]:
    """The entries of a mapping of tasks; anything else has one bad entry."""
    return list(value.items()) if isinstance(value, Mapping) else [("*", None)]


def _stats_problem(scores: Any, width: int) -> str | None:
    """Faults of one test set's statistics: the sums of the truth (``sst``) and of the
    references must be finite; the model's error sums (``sse``, ``sae``) may be infinite
    (a prediction that overflowed scores an R^2 of minus infinity), never NaN."""
    if not isinstance(scores, Mapping):
        return "not an object of statistics"
    n = scores.get("n")
    if not isinstance(n, int) or isinstance(n, bool) or n < 0:
        return f"'n' is {n!r}, expected a count"
    sums = {name: scores.get(name) for name in ("sse", "sst", "sae")}
    sums |= {f"reference_sse.{k}": v for k, v in _items(scores.get("reference_sse", {}))}
    for name, values in sums.items():
        if not isinstance(values, list) or len(values) != width:
            return f"{name!r} is not a list of {width} numbers (one per output)"
        finite_only = name not in ("sse", "sae")
        if not all(_number(v) and v >= 0 and (math.isfinite(v) or not finite_only) for v in values):
            kind = "finite " if finite_only else ""
            return f"{name!r} holds a value that is not a {kind}non-negative number: {values}"
    if "predict_seconds" in scores and not _number(scores["predict_seconds"]):
        return "'predict_seconds' is not a number"
    return None


def _tune_problem(record: Mapping[str, Any]) -> str | None:
    candidates = record["candidates"]
    if not isinstance(candidates, list) or not candidates:
        return "field 'candidates' is not a non-empty list"
    for index, candidate in enumerate(candidates):
        # a candidate whose inner CV failed scores NaN (and is never chosen)
        if (
            not isinstance(candidate, Mapping)
            or not isinstance(candidate.get("params"), Mapping)
            or not isinstance(candidate.get("inner_r2"), int | float)
        ):
            return f"candidates[{index}] is not an object with 'params' and a number 'inner_r2'"
    if not isinstance(record["chosen"], Mapping):
        return "field 'chosen' is not an object of parameters"
    return None


def _number(value: Any) -> bool:
    """A JSON number that is not NaN (booleans are not numbers here)."""
    return isinstance(value, int | float) and not isinstance(value, bool) and value == value
