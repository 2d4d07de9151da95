"""Fit one model with a study's preprocessing, keep it in a file, and apply it.

``fit_model`` trains what a study's fold model is, on all of one participant's chosen
tasks instead of a fold of one: the config's dataset, inputs, history, target, selection
and training restriction, built by the study's own code (``resolve_study``, ``study_samples``,
``forecast_of``, ``build_unit_model``), so a fitted model sees exactly the features a
study's fold model sees. Several tasks are pooled, each selected on its own as a study
selects it. A parameter the registry tunes and the call does not fix is chosen as a
study chooses it, by inner contiguous cross-validation, here on the pooled samples.

``FittedModel.predict`` feeds it a canonical frame (``exogen.data``) and returns one row
per frame row: NaN and a reason where the row lacks the history the model reads.
``save`` and ``load_model`` use ``exogen.experiments.model_file``. A ``FittedModel`` is
also a scikit-learn regressor of feature rows (``exogen.experiments.fitted_api``).
"""

from __future__ import annotations

import datetime
import hashlib
import json
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from sklearn.exceptions import NotFittedError

from exogen.config.study import StudyConfig
from exogen.data.processed import load_processed
from exogen.data.registry import DatasetSource
from exogen.data.schema import BLOCK, RECORDING, ROW
from exogen.errors import DataError
from exogen.evaluation.cross_task import Difficulty
from exogen.evaluation.ood import OodReference
from exogen.evaluation.resolved import (
    ModelRegistry,
    ResolvedStudy,
    resolve_study,
    study_samples,
)
from exogen.evaluation.sizes import check_fit_sizes
from exogen.evaluation.units import ModelBuild, Tuning, forecast_of
from exogen.evaluation.work import (
    best_candidate,
    build_unit_model,
    derived_seed,
    restrict,
    tune_candidates,
)
from exogen.experiments.entry_checks import (
    check_task_values,
    checked_dataset,
    checked_features,
    checked_frame,
    checked_levels,
    checked_path,
)
from exogen.experiments.fit_setup import fit_config, fit_horizon
from exogen.experiments.fit_trust import (
    REASON,
    StepTrust,
    calibrate_fitted,
    calibration_of,
    difficulty_of,
    interval_columns,
    missing_step,
    row_trust,
    step_trust,
)
from exogen.experiments.fitted_api import (
    NO_RECORD,
    EstimatorApi,
    feature_rows,
    is_task_frame,
    require_record,
)
from exogen.experiments.model_file import (
    FORMAT,
    FORMAT_VERSION,
    read_model_file,
    read_trust_members,
    write_model_file,
)
from exogen.experiments.predicted_states import state_columns
from exogen.experiments.streaming import Stream
from exogen.models.recipe import RECIPE_FIELDS, ModelRecipe
from exogen.samples import Samples, output_quantities, pool
from exogen.store.unit_store import canonical
from exogen.version import __version__, package_versions


class ReadOnlyMetadata(dict[str, Any]):
    """A model's metadata as a ``dict`` that refuses every change (JSON still writes it):
    the metadata is derived from the model's recipe and training record, which only a
    new fit changes."""

    def _refused(self, *args: Any, **kwargs: Any) -> Any:
        raise TypeError(
            "a model's metadata is read-only: it says what the model is (its recipe and "
            "training record); fit a model again to change it"
        )

    __setitem__ = __delitem__ = __ior__ = _refused
    clear = pop = popitem = setdefault = update = _refused

    def __reduce__(self) -> tuple[Any, ...]:  # a copy or a pickle is a plain dict
        return (dict, (dict(self),))


#: called with a line of what the fit is doing
Progress = Callable[[str], None]


# the fields are set once (EstimatorApi.__setattr__), as a frozen dataclass's are, while
# scikit-learn's tools may set attributes of their own; hashed as a frozen one is
@dataclass(unsafe_hash=True)
class FittedModel(EstimatorApi):
    """A fitted pipeline and what it needs to be applied: its ``recipe`` (what it reads
    and predicts: inputs, history, target, horizon, the reference whose residual it
    learns, if any) and its training record (algorithm, parameters, participant, tasks,
    samples, config, data). ``metadata`` is both, read-only: what ``save`` writes is
    derived from them, never from an edited copy. As a scikit-learn regressor its
    parameters are ``estimator`` and ``recipe`` (``exogen.experiments.fitted_api``).

    Examples
    --------
    >>> import exogen
    >>> config = exogen.build_config(
    ...     {"dataset": {"name": "synthetic", "params": {"participants": 1, "blocks": 2}}}
    ... )
    >>> model = exogen.fit_model(
    ...     "knn", participant=1, tasks=["H", "V"], config=config, params={"n_neighbors": 5}
    ... )
    >>> frame = exogen.get_dataset("synthetic", participants=1, blocks=2).load_task(1, "E")
    >>> predictions = model.predict(frame)  # one row per frame row
    >>> len(predictions) == len(frame), model.metadata["outputs"][:2]
    (True, ['elbow_angle_delta', 'elbow_velocity_delta'])
    >>> from sklearn.base import clone, is_regressor
    >>> is_regressor(model), clone(model).get_params()["recipe"] == model.recipe
    (True, True)
    """

    estimator: Any
    recipe: ModelRecipe
    #: the training record as JSON text (the metadata but the recipe): nothing can edit it
    #: (``NO_RECORD``: an unfitted copy, ``sklearn.base.clone``)
    record_json: str = field(default=NO_RECORD, repr=False)
    #: the training inputs' nearest-neighbour reference (None: fitted without intervals)
    ood: OodReference | None = None
    #: the learned difficulty sigma(x) of the intervals (None: widths of constant scale)
    difficulty: Difficulty | None = None
    #: the stream of ``step`` (mutable state inside a record of fixed fields, never compared)
    _streams: dict[str, Stream] = field(default_factory=dict, init=False, repr=False, compare=False)

    @property
    def metadata(self) -> Mapping[str, Any]:
        """What the model file says about the model (JSON values, read-only; each read a
        fresh copy): the training record with the recipe (``ModelRecipe.to_dict``) after
        the tuning."""
        record = json.loads(self.record_json)
        names = list(record)
        at = names.index("tuning") + 1 if "tuning" in names else len(names)
        head, tail = names[:at], names[at:]
        return ReadOnlyMetadata(
            {
                **{k: record[k] for k in head},
                **self.recipe.to_dict(),
                **{k: record[k] for k in tail},
            }
        )

    @property
    def outputs(self) -> tuple[str, ...]:
        return self.recipe.outputs

    def predict(self, X: Any) -> Any:
        """Of a canonical task frame: one row per row of the frame, its ``row``, a column
        per output, per output the state it predicts, the recorded one and the residual
        (``predicted_<quantity>``, ``recorded_<quantity>``, ``residual_<quantity>``;
        ``exogen.experiments.predicted_states``), and ``reason``, empty where predicted,
        else why the row is NaN. Of feature rows (a 2-D array of the columns
        ``metadata["features"]`` names, in order): an array, one column per output."""
        if not is_task_frame(X, self.recipe):
            return self.predict_features(feature_rows(X, self.recipe, "predict"))
        return state_columns(self._applied(X)[0], X, self.recipe)

    def predict_interval(self, frame: pd.DataFrame, levels: Sequence[float]) -> pd.DataFrame:
        """``predict``'s table (its states included) with the conformal interval of every
        output at each level (``lower_<level>_<output>``, ``upper_<level>_<output>``) and
        the OOD score and flag (``ood_score``, ``ood``: True where unlike the training
        inputs), and for a model whose widths follow a learned difficulty, each row's
        difficulty per output, its score and flag (``difficulty_<output>``,
        ``difficulty_score``, ``difficult``); a model fitted without ``intervals`` is a
        one-line ``ConfigError`` (``exogen.experiments.fit_trust``)."""
        metadata = self.metadata
        calibration = calibration_of(metadata, checked_levels(levels))
        table, values, position, predicted = self._applied(frame)
        trust = row_trust(metadata, (self.ood, self.difficulty), calibration, values)
        return state_columns(
            interval_columns(table, position, predicted, trust), frame, self.recipe
        )

    def _applied(
        self, frame: pd.DataFrame
    ) -> tuple[pd.DataFrame, np.ndarray, np.ndarray, np.ndarray]:
        """``predict``'s table, and the features, table positions and predictions of the
        rows predicted."""
        recipe = self.recipe
        signals = [*recipe.inputs, *output_quantities(recipe.target), RECORDING, BLOCK]
        # the checks of every entry (and of every loader): a frame built by hand gets them
        checked_frame(frame, signals, "predict")
        check_task_values(frame, "predict")
        rows, values = recipe.frame_features(frame)
        table = pd.DataFrame(np.nan, index=range(len(frame)), columns=list(self.outputs))
        position = pd.Index(frame[ROW]).get_indexer(rows)
        predicted = self._predicted(values) if len(position) else np.empty((0, len(self.outputs)))
        if len(position):
            table.iloc[position, :] = predicted
        reasons = np.full(len(frame), _missing_history(recipe.rows_before), dtype=object)
        reasons[position] = ""
        table.insert(0, ROW, frame[ROW].to_numpy())
        table[REASON] = reasons
        return table, values, position, predicted

    def _predicted(self, values: np.ndarray) -> np.ndarray:
        """The estimator's predictions of finite ``values`` (the loader refused any other),
        one column per output; an estimator that fails on them, or gives another shape,
        was damaged or edited in its file: a ``DataError``."""
        try:
            predicted = np.asarray(self.estimator.predict(values), dtype=np.float64)
        except NotFittedError:  # a ValueError too, and no sign of a damaged file
            raise NotFittedError(
                "the model is an unfitted copy (sklearn.base.clone): fit it first, fit(X, y)"
            ) from None
        except (ValueError, FloatingPointError, OverflowError) as exc:
            raise DataError(
                f"the model cannot predict finite inputs ({' '.join(str(exc).split())}): "
                "its file was damaged or edited; fit it again"
            ) from None
        expected = (len(values), len(self.outputs))
        if predicted.reshape(len(values), -1).shape != expected:
            raise DataError(
                f"the model predicts {predicted.shape} values for {expected[0]} rows of "
                f"{expected[1]} outputs: its file was damaged or edited; fit it again"
            )
        return predicted.reshape(expected)

    def predict_file(self, path: str | Path, levels: Sequence[float] = ()) -> pd.DataFrame:
        """``predict`` on a Processed-format CSV, validated as a dataset's files are (the
        frame is labelled with the model's participant and first task; labels are never
        read by the model); with ``levels``, ``predict_interval``."""
        require_record(self, "predict_file")  # the file's rows are labelled as its training data
        if levels:
            calibration_of(self.metadata, checked_levels(levels))  # refused before reading
        frame = self.load_recording(checked_path(path, "predict_file"))
        return self.predict_interval(frame, levels) if levels else self.predict(frame)

    def load_recording(self, path: str | Path) -> pd.DataFrame:
        """A Processed-format CSV as the canonical frame ``predict`` reads, validated as
        a dataset's files are, labelled with the model's participant and first task."""
        meta = self.metadata
        require_record(self, "load_recording")
        return load_processed(
            checked_path(path, "load_recording"),
            participant=meta["participant"],
            task=meta["tasks"][0],
            task_codes=meta["tasks"],
        )  # a file that is not UTF-8 text is a DataError of the loader (exogen.data.csv_text)

    def save(self, path: str | Path) -> Path:
        """Write the model file (skops, with the metadata) atomically; its path."""
        path = checked_path(path, "save")
        ood = self.ood.as_pipeline() if self.ood is not None else None
        require_record(self, "save")
        difficulty = self.difficulty.to_plain() if self.difficulty is not None else None
        write_model_file(path, self.estimator, dict(self.metadata), (ood, difficulty))
        return path

    def predict_features(self, values: np.ndarray) -> np.ndarray:
        """The predictions of feature rows laid out as the recipe says
        (``recipe.feature_names``; what ``predict`` builds from a frame): one row per
        row, one column per output.

        Examples
        --------
        >>> import numpy as np
        >>> import exogen
        >>> config = exogen.build_config(
        ...     {"dataset": {"name": "synthetic", "params": {"participants": 1, "blocks": 2}}}
        ... )
        >>> model = exogen.fit_model("ridge", participant=1, tasks=["H"], config=config)
        >>> model.predict_features(np.zeros((3, model.recipe.n_features))).shape
        (3, 4)
        """
        return self._predicted(checked_features(values, self.recipe.n_features))

    def step(self, state: Any, actions: Any) -> np.ndarray:
        """Streaming prediction: give one row (``state``: the 4 states; ``actions``: the
        8 thresholds and efforts, ``exogen.experiments.streaming.ACTIONS``), get the
        prediction after it (NaN until the history is full). The model keeps the rows it
        needs; ``reset`` starts a new history. One stream per model: not thread-safe.

        Examples
        --------
        >>> import numpy as np
        >>> import exogen
        >>> config = exogen.build_config(
        ...     {"dataset": {"name": "synthetic", "params": {"participants": 1}}, "history": 1}
        ... )
        >>> model = exogen.fit_model("ridge", participant=1, tasks=["H"], config=config)
        >>> bool(np.isnan(model.step(np.zeros(4), np.zeros(8))).all())  # no history yet
        True
        >>> model.step(np.ones(4), np.zeros(8)).shape
        (4,)
        """
        return self._stream().step(state, actions)

    def step_with_trust(self, state: Any, actions: Any, level: float = 0.9) -> StepTrust:
        """``step``, with the row's interval at ``level``, OOD score and flag and, for a
        model whose widths follow a learned difficulty, its difficulty and flag
        (``exogen.experiments.fit_trust.StepTrust``). Give each row to one of the two:
        both take it into the same history."""
        metadata = self.metadata  # parsed once per row: a control loop's hot path
        calibration = calibration_of(metadata, checked_levels([level]))
        values = self._stream().push(state, actions)
        if values is None:
            return missing_step(len(self.outputs), self.difficulty is not None)
        trust = row_trust(metadata, (self.ood, self.difficulty), calibration, values)
        return step_trust(self._predicted(values), trust)

    def _stream(self) -> Stream:
        stream = self._streams.get("step")
        if stream is None:
            stream = self._streams.setdefault("step", Stream(self._predicted, self.recipe))
        return stream

    def export_onnx(self, path: str | Path) -> Path:
        """Write the model as an ONNX graph (ridge and KNN; the ``onnx`` extra) for a
        controller outside Python: input ``features`` (float64 rows laid out as the
        recipe says), output ``outputs``; ``exogen.experiments.onnx_export``.
        Its path."""
        require_record(self, "export_onnx")
        from exogen.atomic import write_atomic
        from exogen.experiments.onnx_export import to_onnx

        path = checked_path(path, "export_onnx")
        write_atomic(path, to_onnx(self.estimator, self.metadata["algorithm"], self.recipe))
        return path

    def reset(self) -> None:
        """Forget the rows ``step`` was given (a new recording or threshold block).

        Examples
        --------
        >>> import numpy as np
        >>> import exogen
        >>> config = exogen.build_config(
        ...     {"dataset": {"name": "synthetic", "params": {"participants": 1}}, "history": 1}
        ... )
        >>> model = exogen.fit_model("ridge", participant=1, tasks=["H"], config=config)
        >>> _ = model.step(np.zeros(4), np.zeros(8))
        >>> model.reset()  # the next row starts a new history
        >>> bool(np.isnan(model.step(np.ones(4), np.zeros(8))).all())
        True
        """
        self._streams.pop("step", None)


def _missing_history(rows_before: int) -> str:
    return (
        f"incomplete history: the model reads {rows_before} earlier row(s) of the same "
        "recording and threshold block"
    )


def load_model(path: str | Path) -> FittedModel:
    """The model saved at ``path`` (refused, with a ``DataError``, if the file is not an
    exogen model file of this format version or would build an untrusted type).

    Examples
    --------
    >>> import exogen
    >>> config = exogen.build_config(
    ...     {"dataset": {"name": "synthetic", "params": {"participants": 1, "blocks": 2}}}
    ... )
    >>> model = exogen.fit_model(
    ...     "knn", participant=1, tasks=["H", "V"], config=config, params={"n_neighbors": 5}
    ... )
    >>> model.save("runs/knn.skops")
    PosixPath('runs/knn.skops')
    >>> exogen.load_model("runs/knn.skops").metadata["algorithm"]
    'knn'
    """
    path = checked_path(path, "load_model")
    estimator, metadata = read_model_file(path)
    ood, plain_difficulty = read_trust_members(path)
    reference = OodReference.from_pipeline(ood) if ood is not None else None
    difficulty = difficulty_of(path, plain_difficulty)
    record = {k: v for k, v in metadata.items() if k not in RECIPE_FIELDS}
    return _fitted(estimator, ModelRecipe.from_dict(metadata), record, reference, difficulty)


def _fitted(
    estimator: Any,
    recipe: ModelRecipe,
    record: Mapping[str, Any],
    ood: OodReference | None,
    difficulty: Difficulty | None = None,
) -> FittedModel:
    """A ``FittedModel`` holding ``record`` (JSON values) as text, so that nothing edits
    it after the fact."""
    return FittedModel(estimator, recipe, json.dumps(dict(record)), ood, difficulty)


def fit_model(
    algorithm: str,
    *,
    participant: int,
    tasks: Sequence[str],
    params: Mapping[str, Any] | None = None,
    config: StudyConfig | None = None,
    dataset: DatasetSource | None = None,
    horizon: int | None = None,
    registry: ModelRegistry | None = None,
    progress: Progress | None = None,
) -> FittedModel:
    """Train ``algorithm`` (with ``params`` over the registry's defaults) on the pooled
    ``tasks`` of ``participant``, preprocessed as ``config`` (default: preset paper)
    says, at ``horizon`` (needed when the config has several). ``dataset`` and
    ``registry`` replace the config's (tests inject small ones); ``progress`` receives
    a line per step. Every name and value is checked before anything is trained.

    Returns
    -------
    FittedModel
        The fitted pipeline and its metadata; ``save`` writes the model file.

    Examples
    --------
    >>> import exogen
    >>> config = exogen.build_config(
    ...     {"dataset": {"name": "synthetic", "params": {"participants": 1, "blocks": 2}}}
    ... )
    >>> model = exogen.fit_model(
    ...     "knn", participant=1, tasks=["H", "V"], config=config, params={"n_neighbors": 5}
    ... )
    >>> model.metadata["algorithm"], model.metadata["tasks"]
    ('knn', ['H', 'V'])
    """
    report = progress if progress is not None else _silent
    checked_dataset(dataset, "fit_model")
    resolved = fit_config(config, algorithm, params, participant, tasks)
    plan = resolve_study(resolved, dataset=dataset, registry=registry)
    horizon = fit_horizon(resolved, horizon)
    report(f"loading participant {participant}, tasks {', '.join(plan.tasks)}")
    frames = {(participant, task): plan.dataset.load_task(participant, task) for task in plan.tasks}
    samples = study_samples(plan, frames)
    parts = [samples[(participant, task, horizon)] for task in plan.tasks]
    build, tuning = _model_of(plan, algorithm, horizon)
    where = f"the training set of participant {participant} ({'+'.join(plan.tasks)})"
    check_fit_sizes(plan, (algorithm, tuning), sum(map(len, parts)), where)
    candidates: list[dict[str, Any]] = []
    if tuning.grid:
        report(f"tuning {', '.join(tuning.grid)} by inner {tuning.inner_folds}-fold CV")
        candidates = tune_candidates((build, tuning), pool(parts), plan.registry)
    tuned = best_candidate(candidates) if candidates else {}
    kept = restrict(pool(parts), tuning.max_train, derived_seed(*tuning.seed_parts, "fit"))
    report(f"fitting {algorithm} on {len(kept)} samples")
    estimator = build_unit_model(plan.registry, build, tuned)
    estimator.fit(build.recipe.sample_features(kept), kept.Y)
    record = _record(plan, (build, candidates), (kept, sum(map(len, parts))), frames)
    if not resolved.intervals:
        return _fitted(estimator, build.recipe, record, None)
    across = resolved.interval_calibration.crosses(len(parts))
    way = f"across the {len(parts)} tasks" if across else f"on {resolved.n_folds} folds"
    if across and resolved.interval_calibration.scale == "learned":
        way += ", the width learned per row"
    report(f"calibrating intervals {resolved.intervals} {way}")
    options = (resolved.n_folds, resolved.intervals, resolved.interval_calibration)
    calibrated = calibrate_fitted(build, (plan.registry, tuned, tuning.max_train), parts, options)
    record["calibration"] = calibrated.record
    ood = OodReference.fit(build.recipe.sample_features(kept))
    return _fitted(estimator, build.recipe, record, ood, calibrated.difficulty)


def _silent(line: str) -> None:
    """No progress wanted."""


def _model_of(plan: ResolvedStudy, algorithm: str, horizon: int) -> tuple[ModelBuild, Tuning]:
    """How the study's code builds and tunes the model: the plan's recipe at
    ``horizon``, its grid tuned on the pooled tasks (named as a study names a training
    set of them, for the seeds)."""
    config = plan.config
    home = "+".join(plan.tasks)
    build = ModelBuild(
        algorithm, plan.params[algorithm], config.seed, forecast_of(plan, algorithm, horizon)
    )
    tuning = Tuning(
        plan.grids[algorithm],
        config.tuning.inner_folds,
        plan.max_train(algorithm),
        (config.seed, plan.participants[0], home),
    )
    return build, tuning


def _record(
    plan: ResolvedStudy,
    model: tuple[ModelBuild, Sequence[Mapping[str, Any]]],
    training: tuple[Samples, int],
    frames: Mapping[tuple[int, str], pd.DataFrame],
) -> dict[str, Any]:
    """How and on what the model was trained (JSON values; the metadata but the
    recipe): see ``FittedModel``."""
    (build, candidates), (kept, available) = model, training
    config = plan.config
    tuned = best_candidate(candidates) if candidates else {}
    return {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "exogen_version": __version__,
        "libraries": package_versions(),
        "created": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "algorithm": build.algorithm,
        "params": canonical(build.params),
        "resolved_params": canonical({**plan.resolved_params[build.algorithm], **tuned}),
        "tuned": canonical(tuned),
        "tuning": canonical(list(candidates)),
        "participant": plan.participants[0],
        "tasks": list(plan.tasks),
        "n_train": len(kept),
        "n_train_available": available,
        "selection": config.selection.key_params(),
        "seed": config.seed,
        "dataset": {
            "name": plan.dataset.name,
            "params": canonical(config.dataset.params),
            "provenance": canonical(plan.provenance),
        },
        "training_data": [_data_entry(key, frame) for key, frame in frames.items()],
        "config": config.model_dump(mode="json"),
    }


def _data_entry(key: tuple[int, str], frame: pd.DataFrame) -> dict[str, Any]:
    """Where one training task came from: its source, the sha256 of that file when it is
    one, and its row count."""
    source = str(frame.attrs.get("source", ""))
    path = Path(source)
    digest = hashlib.sha256(path.read_bytes()).hexdigest() if path.is_file() else None
    return {
        "participant": key[0],
        "task": key[1],
        "source": source,
        "sha256": digest,
        "rows": len(frame),
    }
