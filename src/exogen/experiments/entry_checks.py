"""The checks every entry of a fitted model shares, so that each refuses alike.

``FittedModel.predict``, ``predict_interval``, ``predict_file``, ``simulate``, ``step``,
``score`` and ``exogen.score`` take frames, rows, horizons, strides and levels from a
notebook, where nothing has checked them: a numpy array where a frame is wanted, an empty
or concatenated frame, a horizon of 2.5, a stride of 0, a state of text or of 1e7 degrees.
Each is refused here with one ``ExogenError`` line naming the argument and what is
valid, before any model runs; the values are held to the MyoPro's ranges by the
loaders' own checks (``exogen.data.device``), a frame built by hand included.
``docs/reliability.md`` lists them per entry.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping, Sequence
from numbers import Integral, Real
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from exogen.config.parts import MIN_SCORED
from exogen.config.study import StudyConfig
from exogen.data.device import check_device_values, device_row_ok
from exogen.data.schema import BLOCK, INPUTS, RECORDING, ROW, SIGNALS, STATE
from exogen.errors import ConfigError, DataError

#: what ``step`` takes as its second argument, in this order
ACTIONS: tuple[str, ...] = INPUTS[len(STATE) :]


def checked_frame(frame: Any, columns: Sequence[str], entry: str) -> pd.DataFrame:
    """``frame`` if it is a non-empty ``DataFrame`` with ``columns``; else a ``DataError``
    (a ``ConfigError`` for another type) naming what is wrong. The values of each task's
    part are checked by ``check_task_values``."""
    if not isinstance(frame, pd.DataFrame):
        raise ConfigError(
            f"argument 'frame': {entry} takes a pandas DataFrame (a canonical task frame, "
            f"as a dataset's load_task gives it); got {_kind(frame)}"
        )
    source = frame.attrs.get("source")
    repeated = list(dict.fromkeys(frame.columns[frame.columns.duplicated()]))
    if repeated:  # a column read twice raised an IndexError inside the checks
        raise DataError(
            f"column(s) {repeated} appear twice in the frame: {entry} reads each column "
            "once (a column added again, or frames joined side by side?)",
            file=source,
        )
    missing = [name for name in dict.fromkeys([*columns, ROW]) if name not in frame.columns]
    if missing:
        raise DataError(
            f"missing column(s) {missing}: {entry} reads a canonical task frame "
            "(as a dataset's load_task gives it)",
            file=source,
        )
    if frame.empty:
        raise DataError(f"the frame has no rows: {entry} needs at least one", file=source)
    for name in dict.fromkeys([*columns, ROW]):
        if name in NUMBERS:
            _check_numeric(frame[name], name, source)
    return frame


#: the columns a frame holds as numbers (its labels, participant and task, aside)
NUMBERS = frozenset({*SIGNALS, ROW, RECORDING, BLOCK})


def _check_numeric(series: pd.Series, name: str, source: str | None) -> None:
    """A column read as numbers holds numbers (a text that is one, "1.5", is read as
    it): a text such as "abc" raised numpy's ``ValueError`` inside the checks, and
    booleans (``frame["biceps_effort"] > 0``) were read as efforts of 0 and 1."""
    if pd.api.types.is_bool_dtype(series):
        raise DataError(
            "holds booleans (True/False), not the numbers a recording has: a signal "
            "replaced by a test of it?",
            file=source,
            column=name,
        )
    if pd.api.types.is_numeric_dtype(series):
        return
    read = pd.to_numeric(series, errors="coerce")
    bad = np.flatnonzero((read.isna() & series.notna()).to_numpy())
    if len(bad):
        message = f"non-numeric value {series.iloc[bad[0]]!r} ({len(bad)} such row(s))"
        raise _at_row(f"{message}: the column holds numbers", (source, name, int(bad[0])))


def _at_row(message: str, where: tuple[str | None, str, int]) -> DataError:
    """The ``DataError`` of a frame's value: ``where`` is its source, column and row."""
    source, column, row = where
    return DataError(message, file=source, column=column, row=row)


def checked_model(model: Any, entry: str) -> Any:
    """``model`` if it is a fitted model (what ``exogen.fit_model`` and
    ``exogen.load_model`` give: its recipe and ``predict_features``)."""
    if not (hasattr(model, "recipe") and callable(getattr(model, "predict_features", None))):
        raise ConfigError(
            f"argument 'model': {entry} takes a fitted model (exogen.fit_model or "
            f"exogen.load_model); got {_kind(model)}"
        )
    return model


def check_task_values(frame: pd.DataFrame, entry: str) -> None:
    """One task's frame: each of its rows once (a row of a recording given twice, frames
    concatenated with ``pd.concat``, would join two copies into one stretch of time),
    then the checks of every loader (``exogen.data.device.check_device_values``: finite
    values within the device's ranges, rows that follow one another)."""
    source = frame.attrs.get("source")
    rows = frame[ROW].to_numpy()
    _check_row_numbers(rows, source)
    repeated = pd.Index(rows).duplicated()
    if repeated.any():
        at = int(np.flatnonzero(repeated)[0])
        raise DataError(
            f"row {rows[at]} appears twice (positions {int(np.flatnonzero(rows == rows[at])[0])} "
            f"and {at}): {entry} reads each row of one task once, in time order, as "
            "load_task gives them (for frames joined with pd.concat, give each part alone, "
            "or exogen.score, which splits them by participant and task)",
            file=source,
            column=ROW,
            row=at,
        )
    check_device_values(frame, source or f"the frame given to {entry}")


def _check_row_numbers(rows: np.ndarray, source: str | None) -> None:
    """The ``row`` column numbers each sample's data row in its file: whole numbers >= 0
    (a NaN read as row -9223372036854775808 in the message of the order check before)."""
    values = np.asarray(rows, dtype=np.float64)
    bad = np.flatnonzero(~np.isfinite(values) | (values < 0) | (values != np.round(values)))
    if len(bad):
        message = (
            f"row number {values[bad[0]]:g}: the column numbers each sample's 0-based data "
            "row in its file, whole numbers >= 0 (as load_task gives them)"
        )
        raise _at_row(message, (source, ROW, int(bad[0])))


def checked_fit_arguments(config: Any, params: Any, tasks: Any) -> list[Any]:
    """``exogen.fit_model``'s config, params and tasks of the types it reads (a dict for
    the config raised an ``AttributeError``, and the text ``"HV"`` trained on tasks H
    and V, read letter by letter, without a word); the tasks as a list (read once, so a
    generator's are not lost)."""
    if config is not None and not isinstance(config, StudyConfig):
        raise ConfigError(
            "argument 'config': fit_model takes a StudyConfig (exogen.build_config({...}) "
            f"or exogen.load_config(PATH)); got {_kind(config)}"
        )
    if params is not None and not isinstance(params, Mapping):
        raise ConfigError(
            "argument 'params': a mapping of parameter names to values, e.g. "
            f"{{'n_neighbors': 5}}; got {_kind(params)}"
        )
    if isinstance(tasks, str | bytes) or not isinstance(tasks, Iterable):
        raise ConfigError(
            f"field 'tasks': a list of task codes, e.g. ['H', 'V']; got {tasks!r} (a text "
            "would be read letter by letter)"
        )
    listed = list(tasks)
    if not listed:
        raise ConfigError("field 'tasks': name at least one task to train on")
    return listed


def checked_dataset(dataset: Any, entry: str) -> None:
    """A dataset given to ``entry``, if any, is a dataset source (its participants,
    tasks and ``load_task``), not its name."""
    needed = ("participants", "tasks", "load_task")
    if dataset is not None and not all(callable(getattr(dataset, n, None)) for n in needed):
        raise ConfigError(
            f"argument 'dataset': {entry} takes a dataset source (exogen.get_dataset(NAME, "
            f"...)), or a config naming it (field 'dataset'); got {_kind(dataset)}"
        )


def checked_path(path: Any, entry: str) -> Path:
    """A path given to ``entry``: a text or a ``pathlib.Path`` (``os.PathLike``)."""
    if isinstance(path, bool) or not isinstance(path, str | os.PathLike):
        raise ConfigError(
            f"argument 'path': {entry} takes a path (a str or a pathlib.Path); got {_kind(path)}"
        )
    return Path(path)


def checked_steps(value: Any, name: str, entry: str) -> int:
    """A horizon or stride: a whole number of steps, at least 1."""
    if isinstance(value, bool) or not isinstance(value, Integral) or value < 1:
        raise ConfigError(
            f"field {name!r}: {entry} takes a whole number of steps >= 1; got {value!r}"
        )
    return int(value)


def checked_levels(levels: Any) -> tuple[float, ...]:
    """Coverage levels: a sequence of numbers strictly between 0 and 1, none repeated."""
    if isinstance(levels, str | bytes) or not isinstance(levels, Sequence | np.ndarray):
        raise ConfigError(
            f"field 'levels': a list of coverage levels, e.g. [0.5, 0.9]; got {levels!r}"
        )
    values = list(levels)
    wrong = [
        v for v in values if isinstance(v, bool) or not isinstance(v, Real) or not 0 < float(v) < 1
    ]
    if wrong or not values or len(set(values)) != len(values):
        shown = wrong[0] if wrong else values
        raise ConfigError(
            f"field 'levels': {shown!r}; valid: distinct numbers strictly between 0 and 1, "
            "e.g. [0.5, 0.9]"
        )
    return tuple(float(v) for v in values)


def _is_level(value: Any) -> bool:
    return isinstance(value, Real) and not isinstance(value, bool) and 0 < float(value) < 1


def checked_row(state: Any, actions: Any) -> np.ndarray:
    """``step``'s row (the 4 states, then the 8 actions) as 12 floats within the
    device's ranges; fast when it is (``data.device.device_row_ok``), and refused with
    the loaders' own message when it is not."""
    try:
        if any(np.asarray(part).dtype == bool for part in (state, actions)):
            raise TypeError("booleans are no numbers of a recording")
        parts = [np.asarray(state, dtype=np.float64), np.asarray(actions, dtype=np.float64)]
    except (TypeError, ValueError):
        parts = []
    if len(parts) != 2 or parts[0].size != len(STATE) or parts[1].size != len(ACTIONS):
        raise ConfigError(
            f"argument 'state', 'actions': step takes {len(STATE)} numbers "
            f"({', '.join(STATE)}) and {len(ACTIONS)} numbers ({', '.join(ACTIONS)}); got "
            f"{_kind(state)} and {_kind(actions)}"
        )
    row = np.concatenate([parts[0].ravel(), parts[1].ravel()])
    if not np.all(np.isfinite(row)):
        raise DataError(f"step takes finite values; got {row.tolist()}")
    if not device_row_ok(row):
        try:
            check_device_values(pd.DataFrame([row], columns=list(INPUTS)), "step")
        except DataError as exc:  # the loaders' message, of this row
            raise DataError(f"the row given to step: {exc.reason}", column=exc.column) from None
    return row


def checked_features(values: Any, n_features: int) -> np.ndarray:
    """Feature rows for ``predict_features``: a 2-D array of finite numbers with the
    recipe's ``n_features`` columns."""
    try:
        array = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError):
        array = np.empty(0)
    if array.ndim != 2 or array.shape[1] != n_features:
        raise ConfigError(
            f"argument 'values': predict_features takes rows of the {n_features} features "
            f"(model.recipe.feature_names); got {_kind(values)}"
        )
    if not len(array):  # the estimator's own error named a damaged model file
        raise DataError("no feature rows: predict_features needs at least one")
    if not np.all(np.isfinite(array)):
        raise DataError("predict_features takes finite values (NaN or infinity given)")
    return array


def checked_scored(n: int, source: str | None) -> None:
    """A score needs ``MIN_SCORED`` samples, as a study's test sets do (R^2 compares the
    errors with the spread of the truth about its mean)."""
    if n < MIN_SCORED:
        raise DataError(
            f"{n} sample(s) to score: a score needs at least {MIN_SCORED} (R^2 compares "
            "the errors with the truth's spread about its mean), as a study's test sets do",
            file=source,
        )


def _kind(value: Any) -> str:
    """What a value is, for a message: its type, and its shape or length."""
    name = type(value).__name__
    if isinstance(value, np.ndarray):
        return f"{name} of shape {value.shape}"
    if isinstance(value, list | tuple):
        return f"{name} of {len(value)}"
    return name
