"""The study configuration, loaded from YAML or TOML, with presets.

``StudyConfig`` is the science: everything that decides a study's numbers. Every
evaluation choice the paper leaves open (``docs/protocol.md``) is an explicit value
here: which samples (``selection``), what is predicted (``target``), from what
(``inputs``), how the home task is cut (``folds``, ``n_folds``), how R^2 is averaged over
the outputs (``r2_averaging``) and which algorithms train on fewer samples than the fold
holds (``max_train_samples``), on how many samples at most each test set is scored
(``max_test_samples``) and which exact models are replaced by a scalable twin
(``approximations``). A *preset* fills in the choices a config leaves out:

- ``paper`` (default): our interpretation of the paper's protocol: averaged trials
  (K=4, L=250), forward-delta targets, contiguous folds, uniform R^2, the 12 inputs;
- ``full``: every valid sample, the same choices otherwise, no training set cut; the
  exact GPR and SVR (O(n^3) / O(n^2) in the training samples) are replaced by their
  scalable twins ``gpr_sparse`` and ``svr_nystroem`` (``approximations``), which report
  under their own names;
- ``forecast``: every valid sample, 2 steps of history, horizons 1, 5, 10 and 20 predicted
  directly and by rollout, skill against the naive references, the references run as
  algorithms, and the costly models trained (and every test set scored) on seeded
  subsamples, so that the study fits on 2 cores (``docs/forecasting.md``).

A value written in the config always wins over the preset. ``RunOptions``
(``exogen.config.run_options``) is how a study runs (workers, backend, output folder, unit
store, CSV copy): one config file holds both, and ``load_config`` / ``load_run_options``
each read their own fields (the file itself is read by ``exogen.config.files``; the
config's dataset, selection, tuning and statistics are models of ``exogen.config.parts``).
Errors name the field, what was given and what is valid (``ConfigError``).
"""

from __future__ import annotations

import textwrap
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, Literal

import yaml
from pydantic import (
    Field,
    SerializeAsAny,
    StrictInt,
    ValidationError,
    field_validator,
    model_validator,
)

from exogen.config.files import dataset_path_from, read_config_file
from exogen.config.folds import (
    SPLITTER_MODULE,
    WHOLE,
    FoldMode,
    FoldSplitter,
    fold_count,
    parse_folds,
)
from exogen.config.parts import (
    MIN_SCORED,
    DatasetConfig,
    IntervalCalibrationConfig,
    SelectionConfig,
    StatisticsConfig,
    TuningConfig,
    repeated,
)
from exogen.config.run_options import RUN_FIELDS, RunOptions
from exogen.config.text import check_depth
from exogen.data.schema import resolve_inputs
from exogen.errors import ConfigError, ExogenError
from exogen.references import REFERENCE_NAMES
from exogen.samples import DELTA_TARGETS
from exogen.strict import Strict, describe_errors, nested_fields
from exogen.training.kind import TrainingKind
from exogen.training.kinds.single import Single
from exogen.training.registry import parse_training

#: the largest seed numpy's RandomState (and so scikit-learn's random_state) accepts
SEED_MAX = 2**32 - 1

#: what each preset changes from the ``StudyConfig`` defaults (which are preset ``paper``)
PRESETS: dict[str, dict[str, Any]] = {
    # the paper's protocol, with the naive references measured beside the six models on
    # the same samples (at rest at a segment's first row: the paper's samples unchanged)
    "paper": {
        "references": ["zero_delta", "same_step"],
        "reference_start": "at_rest",
        "unseen_answer": True,
    },
    "full": {
        "selection": {"kind": "all"},
        "approximations": {"svr": "svr_nystroem", "gpr": "gpr_sparse"},
        "tuning": {"max_train_samples": 2000},
    },
    "forecast": {
        "selection": {"kind": "all"},
        "history": 2,
        "horizons": [1, 5, 10, 20],
        "prediction": ["direct", "rollout"],
        "references": ["zero_delta", "same_step"],
        "max_train_samples": {"gpr": 500, "svr": 1000, "lwpr": 1000, "mlp": 2000},
        "max_test_samples": 2000,
        "tuning": {"per_horizon": False},
    },
}
#: the config fields that are evaluation choices (set by a preset, overridable)
CHOICE_FIELDS: tuple[str, ...] = (
    "selection",
    "target",
    "inputs",
    "folds",
    "n_folds",
    "r2_averaging",
    "max_train_samples",
    "max_test_samples",
    "approximations",
    "history",
    "history_form",
    "horizons",
    "prediction",
    "rollout_stride",
    "references",
    "reference_start",
    "residual_of",
    "training",
    "intervals",
    "interval_calibration",
)

Target = Literal["forward_delta", "backward_delta", "next_state", "next_all", "delta_all"]
Prediction = Literal["direct", "rollout"]
if TYPE_CHECKING:
    Reference = str
else:
    #: the naive references of ``exogen.references``, by name
    Reference = Literal[REFERENCE_NAMES]
#: what constant velocity extrapolates at a segment's first row, which has no step before
#: it in its segment: ``skip`` leaves such rows out of every sample (a margin of one row
#: back); ``at_rest`` keeps them and extrapolates a step of 0 there (the device at rest
#: after a pause), so that a study without history scores exactly its samples
ReferenceStart = Literal["skip", "at_rest"]
HistoryForm = Literal["differences", "lagged"]
DIRECT: tuple[Prediction, ...] = ("direct",)


class StudyConfig(Strict):
    """What decides a study's numbers; see ``docs/study.md`` for each field.

    How it is run (workers, backend, where it writes) is ``RunOptions``: changing those
    never changes a number. Build one with ``build_config`` (a preset fills in what is
    left out) or ``load_config``; the model is frozen.

    Examples
    --------
    >>> import exogen
    >>> config = exogen.build_config({"preset": "forecast", "algorithms": ["ridge"]})
    >>> config.history, config.horizons, config.references
    (2, [1, 5, 10, 20], ['zero_delta', 'same_step'])
    >>> config.training.kind
    'single'
    """

    preset: Literal["paper", "full", "forecast"] = "paper"
    dataset: DatasetConfig = Field(default_factory=DatasetConfig)
    participants: list[StrictInt] | None = None
    tasks: list[str] | None = None
    algorithms: dict[str, dict[str, Any]] | None = None
    selection: SelectionConfig = Field(default_factory=SelectionConfig)
    target: Target = "forward_delta"
    inputs: str | list[str] = "paper"
    #: a fold mode or a splitter of sklearn.model_selection (``exogen.config.folds``)
    folds: FoldMode | FoldSplitter = "contiguous"
    #: with a splitter, its number of splits (``FoldSplitter.n_splits``)
    n_folds: int = Field(5, ge=2, strict=True)
    r2_averaging: Literal["uniform", "variance_weighted"] = "uniform"
    max_train_samples: dict[str, StrictInt] = Field(default_factory=dict)
    max_test_samples: int | None = Field(None, strict=True)
    #: exact algorithm -> its registered scalable twin, run in its place (under its own name)
    approximations: dict[str, str] = Field(default_factory=dict)
    tuning: TuningConfig = Field(default_factory=TuningConfig)
    #: numpy's (and scikit-learn's random_state) range: the models receive it as it is
    seed: int = Field(0, ge=0, le=SEED_MAX, strict=True)
    history: int = Field(0, ge=0, strict=True)
    history_form: HistoryForm = "differences"
    horizons: list[Annotated[int, Field(ge=1, strict=True)]] = Field(
        default_factory=lambda: [1], min_length=1
    )
    prediction: list[Prediction] = Field(default_factory=lambda: list(DIRECT), min_length=1)
    rollout_stride: int = Field(20, ge=1, strict=True)
    references: list[Reference] = Field(default_factory=list)
    reference_start: ReferenceStart = "skip"
    #: None: every model as registered; else each regressor (not the references
    #: zero_delta, same_step, ridge) learns what this reference misses and adds it back:
    #: a residual base of ``exogen.models.residual`` (checked when the study is resolved)
    residual_of: str | None = None
    #: the kind's own model (``exogen.training``), dumped with the kind's fields
    training: SerializeAsAny[TrainingKind] = Field(default_factory=Single)
    statistics: StatisticsConfig = Field(default_factory=StatisticsConfig)
    #: levels of the split-conformal prediction intervals (``exogen.evaluation.conformal``)
    #: scored per cell, with the out-of-distribution flag; empty: none
    intervals: list[float] = Field(default_factory=list)
    #: where the intervals are calibrated: within each training task, or across the
    #: members of the training set (``IntervalCalibrationConfig``)
    interval_calibration: IntervalCalibrationConfig = Field(
        default_factory=IntervalCalibrationConfig
    )
    #: whether ``exogen study`` also answers the unseen-task question beside the study:
    #: a quick choice of a model trained on the other tasks, in ``OUT/unseen``
    #: (``exogen.experiments.unseen_answer``); it changes none of the study's numbers
    unseen_answer: bool = False

    @model_validator(mode="before")
    @classmethod
    def _folds_of_a_splitter(cls, data: Any) -> Any:
        """``folds`` as a fold mode or a ``FoldSplitter``; a splitter's number of splits
        is ``n_folds`` (an ``n_folds`` given that differs from it is refused)."""
        if not isinstance(data, Mapping) or "folds" not in data:
            return data
        folds = parse_folds(data["folds"])
        if isinstance(folds, str):
            return {**data, "folds": folds}
        given = data.get("n_folds", folds.n_splits)
        if given != folds.n_splits:
            raise ValueError(
                f"field 'n_folds': {given!r} differs from the {folds.n_splits} splits of "
                f"folds {folds}; valid: leave n_folds out (the splitter sets it) or "
                f"{folds.n_splits}"
            )
        return {**data, "folds": folds, "n_folds": folds.n_splits}

    @field_validator("training", mode="before")
    @classmethod
    def _training_kind(cls, value: Any) -> Any:
        return parse_training(value)

    @field_validator("horizons", "prediction", "references")
    @classmethod
    def _distinct(cls, values: list[Any]) -> list[Any]:
        if len(set(values)) != len(values):
            raise ValueError(f"repeated values in {values}")
        return sorted(values) if all(isinstance(v, int) for v in values) else values

    @model_validator(mode="after")
    def _forecasting_fits_the_target(self) -> StudyConfig:
        """Rollouts feed predicted states back, so they need forward deltas of the states
        and consecutive samples; references extrapolate forward deltas."""
        if "rollout" in self.prediction:
            if self.target != "forward_delta":
                raise ValueError(
                    "field 'prediction': 'rollout' needs target 'forward_delta' (got "
                    f"{self.target!r})"
                )
            drawn = isinstance(self.folds, FoldSplitter) and self.folds.draws_at_random
            if self.folds == "shuffled" or drawn:
                raise ValueError(
                    "field 'prediction': 'rollout' scores whole stretches of a held-out "
                    "block: folds must be 'contiguous', 'whole' or a splitter that keeps the "
                    f"samples' order (got {str(self.folds)!r})"
                )
            if self.selection.kind != "all":
                raise ValueError(
                    "field 'prediction': 'rollout' needs consecutive samples: selection kind "
                    f"'all' (got {self.selection.kind!r})"
                )
        if self.references and self.target not in DELTA_TARGETS:
            raise ValueError(
                f"field 'references': {self.references} extrapolate forward deltas: target "
                f"must be one of {', '.join(DELTA_TARGETS)} (got {self.target!r})"
            )
        if self.target == "backward_delta" and (self.horizons != [1] or self.history):
            raise ValueError(
                "field 'target': 'backward_delta' looks one step back: it takes horizons [1] "
                "and history 0"
            )
        return self

    @model_validator(mode="after")
    def _whole_holds_nothing_out(self) -> StudyConfig:
        """A model of the whole training set has no held-out fold to calibrate on."""
        if self.folds == WHOLE and self.intervals:
            raise ValueError(
                "field 'folds': 'whole' holds no fold out, and the intervals are calibrated "
                "on held-out folds (field 'intervals'); valid: folds 'contiguous' or "
                "'shuffled', or intervals []"
            )
        return self

    @property
    def fold_models(self) -> int:
        """How many fold models each training set has (``fold_count``)."""
        return fold_count(self.folds, self.n_folds)

    @field_validator("intervals")
    @classmethod
    def _levels(cls, values: list[float]) -> list[float]:
        outside = [v for v in values if not 0 < v < 1]
        if outside:
            raise ValueError(
                f"level {outside[0]} is not a coverage level; valid: numbers strictly between "
                "0 and 1, e.g. [0.5, 0.9]"
            )
        if len(set(values)) != len(values):
            raise ValueError(f"repeated levels in {values}")
        return sorted(values)

    @field_validator("algorithms", mode="before")
    @classmethod
    def _algorithm_list(cls, value: Any) -> Any:
        """A list of names means each with its default parameters."""
        if isinstance(value, str):
            value = [name.strip() for name in value.split(",") if name.strip()]
        if isinstance(value, list | tuple):
            names = [name for name in value if not isinstance(name, str)]
            if names:
                raise ValueError(f"a list of algorithms holds names; got {names[0]!r}")
            if repeated(value):
                raise ValueError(f"{repeated(value)[0]!r} is named twice in {list(value)}")
            return {name: {} for name in value}
        if isinstance(value, Mapping):
            stray = [n for n, p in value.items() if p is not None and not isinstance(p, Mapping)]
            if stray:
                raise ValueError(
                    f"{stray[0]!r}: the parameters of an algorithm are a mapping "
                    f"(name: value), got {value[stray[0]]!r}"
                )
            return {name: dict(params or {}) for name, params in value.items()}
        return value

    @field_validator("algorithms", "participants", "tasks")
    @classmethod
    def _not_empty(cls, value: Any) -> Any:
        if value is not None and len(value) == 0:
            raise ValueError("must not be empty (omit it, or null, to mean all)")
        return value

    @field_validator("inputs")
    @classmethod
    def _known_inputs(cls, value: str | list[str]) -> str | list[str]:
        try:
            resolve_inputs(value)
        except ExogenError as exc:
            raise ValueError(str(exc)) from None
        if not isinstance(value, str) and repeated(value):
            raise ValueError(
                f"{repeated(value)[0]!r} is named twice: a model would read one column as two"
            )
        return value

    @field_validator("max_train_samples")
    @classmethod
    def _trainable(cls, value: dict[str, int]) -> dict[str, int]:
        for algorithm, n in value.items():
            if n < MIN_SCORED:
                raise ValueError(
                    f"{algorithm}: a training set needs at least {MIN_SCORED} samples, got {n}"
                )
        return value

    @field_validator("max_test_samples")
    @classmethod
    def _scorable(cls, value: int | None) -> int | None:
        if value is not None and value < MIN_SCORED:
            raise ValueError(
                f"a test set of fewer than {MIN_SCORED} samples has no spread to score R^2 "
                f"against; valid: an integer >= {MIN_SCORED}, or null (no cap)"
            )
        return value

    # ---- derived values -------------------------------------------------------------

    @property
    def input_columns(self) -> tuple[str, ...]:
        return resolve_inputs(self.inputs)

    def overrides(self) -> dict[str, Any]:
        """The evaluation choices that differ from the preset's."""
        preset = build_config({"preset": self.preset})
        mine, theirs = self.model_dump(mode="json"), preset.model_dump(mode="json")
        return {name: mine[name] for name in CHOICE_FIELDS if mine[name] != theirs[name]}

    def label(self) -> str:
        """What this study is, in one line written into every output."""
        if self.preset == "paper":
            text = (
                "preset 'paper': OUR INTERPRETATION of the paper's protocol (docs/protocol.md "
                "section 4.3): the paper's 'four trials, averaged, interpolated' has no visible "
                "structure in the files, so each task is cut into K consecutive trials that "
                "are resampled and averaged"
            )
        elif self.preset == "full":
            text = (
                "preset 'full': every valid sample of each task, no training set cut, SVR "
                "and GPR replaced by their scalable twins svr_nystroem and gpr_sparse "
                "(exogen's protocol, beyond the paper; docs/performance.md); the other "
                "choices as in our interpretation of the paper"
            )
        else:
            text = (
                "preset 'forecast': every valid sample, 2 steps of history, horizons "
                "1/5/10/20 (50 ms to 1 s) predicted directly and by rollout, skill against "
                "persistence and constant velocity (exogen's protocol, beyond the paper)"
            )
        changed = self.overrides()
        if changed:
            text += "; overridden: " + ", ".join(f"{k}={v}" for k, v in changed.items())
        return text

    def _describe_folds(self) -> str:
        if isinstance(self.folds, FoldSplitter):
            return (
                f"{self.n_folds} folds of {self.folds} ({SPLITTER_MODULE}), its groups each "
                f"sample's {self.folds.groups} (recording, threshold block)"
            )
        if self.folds == WHOLE:
            return "the whole training set (no fold held out; scored on unseen tasks only)"
        seed = f" (seed {self.seed})" if self.folds == "shuffled" else ""
        return f"{self.n_folds} {self.folds} folds{seed}"

    def _described_calibration(self) -> dict[str, Any]:
        """The interval calibration among the choices, when set otherwise than the
        default (the choices of a study that leaves it out stay as they were)."""
        if not self.intervals or self.interval_calibration == IntervalCalibrationConfig():
            return {}
        return {"interval_calibration": self.interval_calibration.model_dump()}

    def choices(self) -> dict[str, Any]:
        """The evaluation choices, as plain values (for provenance and the summary)."""
        return {
            "preset": self.preset,
            "selection": self.selection.describe(),
            "target": self.target,
            "inputs": list(self.input_columns),
            "folds": self._describe_folds(),
            "r2_averaging": self.r2_averaging,
            "max_train_samples": dict(self.max_train_samples),
            "max_test_samples": _describe_test_cap(self.max_test_samples),
            "approximations": dict(self.approximations),
            "tuning": self.tuning.describe(),
            **({"residual_of": self.residual_of} if self.residual_of else {}),
            **({"intervals": list(self.intervals)} if self.intervals else {}),
            **self._described_calibration(),
            # only beyond one home task: a one-task study's choices stay as they were
            **({"training": self.training.key_params()} if self.training.kind != "single" else {}),
        }


def config_yaml(config: StudyConfig, options: RunOptions, label: str | None = None) -> str:
    """The config and run options as one YAML file, headed by the label (comment lines;
    ``label``, or the config's); ``load_config`` and ``load_run_options`` read it back."""
    text = config.label() if label is None else label
    header = "".join(f"# {line}\n" for line in textwrap.wrap(text, 88))
    values = {**config.model_dump(mode="json"), **options.model_dump(mode="json")}
    return header + yaml.safe_dump(values, sort_keys=False)


def _describe_test_cap(cap: int | None) -> str:
    if cap is None:
        return "none: every test set (held-out fold, other task) is scored whole"
    return (
        f"{cap}: every test set (held-out fold or other task) larger than {cap} samples is "
        "replaced by a seeded random subsample of that size, in time order, the same for "
        "every model of a participant"
    )


def build_config(raw: Mapping[str, Any] | None = None, *, source: str = "config") -> StudyConfig:
    """A validated config from plain values: the preset fills in the choices left out.

    Parameters
    ----------
    raw : mapping, optional
        Config fields (``docs/study.md``); may also hold run options (a config file holds
        both), which are left to ``build_run_options``.
    source : str
        What the values came from, named in every error.

    Returns
    -------
    StudyConfig

    Raises
    ------
    ConfigError
        One line naming the field, what was given and what is valid.

    Examples
    --------
    >>> import exogen
    >>> config = exogen.build_config({"algorithms": "knn,ridge", "tasks": ["H", "V"]})
    >>> config.preset, list(config.algorithms), config.selection.kind
    ('paper', ['knn', 'ridge'], 'averaged_trials')
    >>> exogen.build_config({"n_folds": 1})
    Traceback (most recent call last):
    ...
    exogen.errors.ConfigError: config: field 'n_folds': Input should be greater than ... 2 ...
    """
    science, _ = _split(raw, source)
    preset = science.get("preset", "paper")
    if not isinstance(preset, str) or preset not in PRESETS:
        raise ConfigError(
            f"{source}: field 'preset': unknown preset {preset!r}; valid: {', '.join(PRESETS)}"
        )
    merged = {**PRESETS[preset], **science}
    for nested in ("selection", "tuning"):  # a partial sub-config completes the preset's
        if isinstance(science.get(nested), Mapping):
            merged[nested] = {**PRESETS[preset].get(nested, {}), **science[nested]}
    if "references" not in science and merged.get("target", "forward_delta") not in DELTA_TARGETS:
        merged["references"] = []  # the preset's references step aside for other targets
    try:
        return StudyConfig(**merged)
    except ValidationError as exc:
        raise ConfigError(f"{source}: " + "; ".join(describe_config_errors(exc))) from None


def build_run_options(
    raw: Mapping[str, Any] | None = None, *, source: str = "config"
) -> RunOptions:
    """Validated run options from plain values (the config's fields are left out)."""
    _, run = _split(raw, source)
    try:
        return RunOptions(**run)
    except ValidationError as exc:
        raise ConfigError(f"{source}: " + "; ".join(describe_config_errors(exc))) from None


def _split(raw: Mapping[str, Any] | None, source: str) -> tuple[dict, dict]:
    """``raw`` as (config fields, run-option fields); any other field is an error."""
    check_depth(raw, source)
    raw = dict(raw or {})
    unknown = [
        name for name in raw if name not in StudyConfig.model_fields | RunOptions.model_fields
    ]
    if unknown:
        valid = ", ".join([*StudyConfig.model_fields, *RUN_FIELDS])
        raise ConfigError(f"{source}: field {unknown[0]!r} is not a config field; valid: {valid}")
    science = {k: v for k, v in raw.items() if k not in RUN_FIELDS}
    return science, {k: v for k, v in raw.items() if k in RUN_FIELDS}


def load_config(path: str | Path, overrides: Mapping[str, Any] | None = None) -> StudyConfig:
    """Read a YAML (``.yaml``/``.yml``) or TOML (``.toml``) config; ``overrides`` win.

    A relative ``dataset.params.path`` is relative to the file's folder.

    Examples
    --------
    >>> import exogen
    >>> config = exogen.load_config("examples/paper.yaml", {"algorithms": ["knn"]})
    >>> config.preset, list(config.algorithms)
    ('paper', ['knn'])
    """
    raw = dataset_path_from(read_config_file(path), Path(path))
    return build_config({**raw, **(overrides or {})}, source=f"config file {path}")


def load_run_options(path: str | Path, overrides: Mapping[str, Any] | None = None) -> RunOptions:
    """The run options of a config file (``n_jobs``, ``out``, ...); ``overrides`` win.

    Examples
    --------
    >>> import exogen
    >>> options = exogen.load_run_options("examples/paper.yaml", {"n_jobs": 1})
    >>> options.n_jobs, options.backend
    (1, 'joblib')
    """
    raw = read_config_file(path)
    return build_run_options({**raw, **(overrides or {})}, source=f"config file {path}")


def describe_config_errors(exc: ValidationError) -> list[str]:
    """One phrase per error of a study config or run options."""
    return describe_errors(exc, lambda loc: nested_fields(StudyConfig, loc) or list(RUN_FIELDS))
