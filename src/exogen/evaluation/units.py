"""What is fitted on what: the study's work units and their keys.

For each participant, algorithm and home task, the home task's selected samples are cut
into ``n_folds`` folds. A *fit unit* is one fold: the model is fitted on the other folds,
scored on its held-out fold (the diagonal of the transfer matrix) and on the whole of
every other task of the participant (the off-diagonal cells), each test task selected
like the home task. A *tuning unit* comes first where a model's registry entry has a
``tune_grid`` (LWPR's ``init_D``): it chooses those parameters once per participant and
home task by inner contiguous cross-validation on the home task only, and the fit units
of that home task use the choice for every fold and test task.

A unit's key hashes its description, which is built from the unit's own typed fields
(``KEY_FIELDS`` of its class: the data it reads, ``DataIdentity``; participant, algorithm
and resolved parameters, training set, fold, folds, seed, training restriction, tuned
parameters, test tasks, test-set cap, forecasting choices) and the code that computes it
(exogen's source and the numerical libraries' versions, ``exogen.store.identity``), and
nothing else. ``CONFIG_IN_KEY`` and ``CONFIG_NOT_IN_KEY`` say, for every field of the study
config, where it enters the keys or why it cannot change a unit's numbers (the R^2
averaging, for one: a unit stores sufficient statistics from which every score is
computed, ``exogen.evaluation.metrics``); a test checks that together they name every
field.
"""

from __future__ import annotations

import functools
import itertools
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from types import MappingProxyType
from typing import Any, ClassVar

from exogen.config.folds import WHOLE, FoldSplitter
from exogen.data.registry import key_params, participant_provenance
from exogen.evaluation.cross_task import CrossTask, cross_task_of
from exogen.evaluation.resolved import ResolvedStudy
from exogen.models.recipe import ModelRecipe
from exogen.samples import Samples, Windows
from exogen.store.identity import code_entry
from exogen.store.unit_store import (
    canonical,
    canonical_text,
    described,
    key_of_parts,
    unit_key,
)
from exogen.training.sets import TrainingSet

#: every study config field that enters the unit keys, and the unit fields that hold it
CONFIG_IN_KEY: dict[str, str] = {
    "dataset": "data (dataset, dataset_params, provenance)",
    "participants": "participant; data.provenance",
    "tasks": "home_task, members, test_tasks",
    "algorithms": "algorithm, resolved_params",
    "approximations": "algorithm (the twin), resolved_params",
    "selection": "data.selection",
    "target": "data.target",
    "inputs": "data.inputs, forecast.recipe.inputs",
    "folds": "fold_mode (a splitter: its class path and parameters)",
    "n_folds": "n_folds, fold",
    "max_train_samples": "max_train",
    "max_test_samples": "max_test",
    "tuning": "grid, inner_folds, max_train (tuning units); tuned (fit units)",
    "seed": "seed",
    "history": "forecast.recipe.history, data.margin",
    "history_form": "forecast.recipe.history_form, forecast.recipe.scale_floor",
    "horizons": "forecast.recipe.horizon, forecast.rollout_horizons, data.margin",
    "prediction": "forecast.direct, forecast.rollout_horizons",
    "rollout_stride": "forecast.rollout_stride",
    "references": "forecast.references, data.margin",
    "reference_start": "forecast.reference_start (described only when at_rest), data.margin",
    "residual_of": "forecast.recipe.residual_of (regressors only), forecast.recipe, data.margin",
    "training": "members, home_task, shots, adapt, test_tasks",
    "intervals": "forecast.intervals (fit units only; described only when set)",
    "interval_calibration": "forecast.cross_task (fit units; described only when set)",
}
#: the study config fields no unit key holds, and why they cannot change a unit's numbers
CONFIG_NOT_IN_KEY: dict[str, str] = {
    "preset": "only fills in the other fields, which are in the keys as resolved",
    "r2_averaging": "a unit stores sufficient statistics; the table averages them",
    "statistics": "the intervals are computed from the results table by the analyses",
    "unseen_answer": "a second study beside this one (OUT/unseen), with its own units",
}


@dataclass(frozen=True)
class Forecast:
    """What a unit's model is fed and predicts (its ``recipe``, with the horizon), how
    the algorithm receives the horizon (``horizon_param``), and how it is measured: the
    references its skill is measured against, whether it reports the direct prediction,
    and the horizons its one-step model is rolled out to (empty: no rollout)."""

    recipe: ModelRecipe
    horizon_param: str | None = None
    references: tuple[str, ...] = ()
    direct: bool = True
    rollout_horizons: tuple[int, ...] = ()
    #: a rollout starts every ``rollout_stride`` rows (0: the unit rolls nothing out)
    rollout_stride: int = 0
    #: the levels of the conformal intervals the unit scores, with the OOD flag (empty:
    #: none; ``exogen.evaluation.conformal``)
    intervals: tuple[float, ...] = ()
    #: what constant velocity extrapolates at a segment's first row
    #: (``StudyConfig.reference_start``; it decides the samples' last step)
    reference_start: str = "skip"
    #: the direct intervals' calibration across the training set (None: within each task)
    cross_task: CrossTask | None = None

    @property
    def horizon(self) -> int:
        return self.recipe.horizon


#: Forecast fields added after units were first stored, with their defaults: a unit
#: describes them only when set, so that the units of a study without them keep the
#: identity they had (the recipe's key fields do the same, ``ModelRecipe.key_fields``)
_DESCRIBED_WHEN_SET: dict[str, Any] = dict(intervals=[], reference_start="skip", cross_task=None)


@functools.lru_cache(maxsize=1024)
def _described_forecast(forecast: Forecast) -> tuple[dict[str, Any], str]:
    """The forecast as its unit's description holds it: the recipe's key fields and the
    scoring choices (see ``_DESCRIBED_WHEN_SET``), and its JSON text (a ``Forecast`` is
    frozen and hashable: one per algorithm and horizon of a study)."""
    values = canonical(
        {
            **forecast.recipe.key_fields(),
            "horizon_param": forecast.horizon_param,
            "references": forecast.references,
            "direct": forecast.direct,
            "rollout_horizons": forecast.rollout_horizons,
            "rollout_stride": forecast.rollout_stride,
            "intervals": forecast.intervals,
            "reference_start": forecast.reference_start,
            "cross_task": forecast.cross_task,
        }
    )
    kept = {
        k: v
        for k, v in values.items()
        if k not in _DESCRIBED_WHEN_SET or v != _DESCRIBED_WHEN_SET[k]
    }
    return kept, canonical_text(kept)


@dataclass(frozen=True)
class ModelBuild:
    """How a unit's model is built (``exogen.evaluation.work.build_unit_model``): the
    algorithm with the parameters given, its seed, and how it is fed and receives its
    horizon. A unit has one; a model fitted outside a study (``exogen.fit_model``)
    builds its own."""

    algorithm: str
    params: Mapping[str, Any]
    seed: int
    forecast: Forecast

    @property
    def recipe(self) -> ModelRecipe:
        return self.forecast.recipe


@dataclass(frozen=True)
class Tuning:
    """How the parameters of a grid are chosen (``exogen.evaluation.work.
    tune_candidates``): by inner contiguous CV, each inner training part cut to
    ``max_train`` samples by a seed derived from ``seed_parts``."""

    grid: Mapping[str, list[Any]]
    inner_folds: int
    max_train: int | None
    #: (seed, participant, training set name): what the inner folds' seeds derive from
    seed_parts: tuple[Any, ...]


@dataclass(frozen=True)
class UnitData:
    """What a unit reads: its participant's selected samples by task, at its horizon,
    and the rollout windows by task (for a unit that rolls out)."""

    samples: Mapping[str, Samples]
    windows: Mapping[str, Windows] = field(default_factory=dict)
    #: (participant, task) -> samples of the other participants, for the units that
    #: train on their recordings (training ``cross_participant``); empty otherwise
    others: Mapping[tuple[int, str], Samples] = field(default_factory=dict)

    def member(self, participant: int, member: tuple[int, str]) -> Samples:
        """The samples of a training-set member, for a unit scoring ``participant``."""
        owner, task = member
        return self.samples[task] if owner == participant else self.others[member]


@dataclass(frozen=True)
class DataIdentity:
    """What decides the samples a unit reads, besides its participant and horizon: the
    dataset with the provenance of every participant read (``(participant, sha256 of its
    provenance)``), the selection, the target, the inputs, and the rows each sample needs
    around it in its segment (``margin``: before, after)."""

    dataset: str
    dataset_params: Mapping[str, Any]
    provenance: tuple[tuple[int, str], ...]
    selection: Mapping[str, Any]
    target: str
    inputs: tuple[str, ...]
    margin: tuple[int, int]


class _Unit:
    """What every unit shares: which data it reads, what it trains on (the members of
    its training set, ``exogen.training``), and its key.

    A unit's *description* is built from its own typed fields, the ones its class names
    in ``KEY_FIELDS`` (every other field is in ``NOT_IN_KEY`` with the reason; a test
    checks that each field is in one of them), plus its kind and the code that computes
    it (``exogen.store.identity``). Its key is the description's sha256, so a field that
    ``exogen.evaluation.work`` reads is a field the key holds."""

    KIND: ClassVar[str]
    KEY_FIELDS: ClassVar[tuple[str, ...]]
    #: the modules that compute a unit of this kind, whose import closure is the code its
    #: key holds (``exogen.store.identity``): ``work`` runs it, ``resolved`` builds the
    #: samples it reads; its dataset's modules are added
    CODE: ClassVar[tuple[str, ...]] = ("exogen.evaluation.work", "exogen.evaluation.resolved")
    NOT_IN_KEY: ClassVar[dict[str, str]] = {
        "params": "the parameters as given; the key holds them resolved (resolved_params)",
    }
    #: fields described in a canonical order (the order of the test tasks is not a choice)
    SORTED_IN_KEY: ClassVar[tuple[str, ...]] = ()
    #: key fields in which the units of one training set differ (the rest is shared)
    OWN_IN_KEY: ClassVar[tuple[str, ...]] = ()

    participant: int
    algorithm: str
    params: dict[str, Any]
    seed: int
    forecast: Forecast
    members: tuple[tuple[int, str], ...]

    def __post_init__(self) -> None:
        # the key names the code at the unit's creation, as the store will record it
        _ = self.key

    @property
    def data_key(self) -> tuple[int, int]:
        """Which ``UnitData`` of the study it reads: its participant's, at its horizon."""
        return (self.participant, self.forecast.horizon)

    @property
    def build(self) -> ModelBuild:
        """How its model is built."""
        return ModelBuild(self.algorithm, self.params, self.seed, self.forecast)

    @functools.cached_property
    def _parts(self) -> dict[str, tuple[Any, str]]:
        """Each entry of the description with its JSON text. The fold units of a training
        set differ only in their fold, so the other entries are described once for all
        of them (``_shared_parts``)."""
        own = {name: described(getattr(self, name), name) for name in self.OWN_IN_KEY}
        return {**self._shared_parts(), **own}

    def _shared_parts(self) -> dict[str, tuple[Any, str]]:
        """The entries but ``OWN_IN_KEY``, from ``_SHARED`` when another unit of this kind
        holds the very same (immutable) objects in every one of them."""
        names = [name for name in self.KEY_FIELDS if name not in self.OWN_IN_KEY]
        values = (self.KIND, *(getattr(self, name) for name in names))
        entry = _SHARED.get(tuple(map(id, values)))
        if entry is not None and all(a is b for a, b in zip(entry[0], values, strict=True)):
            return entry[1]
        parts = {
            name: described(
                sorted(getattr(self, name)) if name in self.SORTED_IN_KEY else getattr(self, name),
                name,
            )
            for name in names
            if name != "forecast"
        }
        parts["forecast"] = _described_forecast(self.forecast)
        data: DataIdentity | None = getattr(self, "data", None)
        parts["code"] = described(code_entry(self.CODE, data.dataset if data else None), "code")
        parts["kind"] = described(self.KIND, "kind")
        if len(_SHARED) >= _SHARED_LIMIT:
            _SHARED.clear()
        _SHARED[tuple(map(id, values))] = (values, parts)
        return parts

    @functools.cached_property
    def description(self) -> dict[str, Any]:
        """The unit as plain JSON values: what its key hashes (see the class)."""
        return {name: self._parts[name][0] for name in sorted(self._parts)}

    @functools.cached_property
    def key(self) -> str:
        return key_of_parts({name: text for name, (_, text) in self._parts.items()})


#: (the ids of a unit's shared key values) -> (those values, their described parts): the
#: values are held, so that their ids are not reused while the entry lives
_SHARED: dict[tuple[int, ...], tuple[tuple[Any, ...], dict[str, tuple[Any, str]]]] = {}
_SHARED_LIMIT = 4096


#: the fields of every unit that enter its key
_COMMON_KEY = (
    "data",
    "participant",
    "algorithm",
    "resolved_params",
    "home_task",
    "members",
    "seed",
    "max_train",
    "forecast",
)


@dataclass(frozen=True)
class TuneUnit(_Unit):
    """The choice of the parameters in ``grid`` for one training set, by inner contiguous
    cross-validation on it (``exogen.evaluation.work.run_tune_unit``). Its ``forecast``
    is the horizon's, predicted directly (a rollout shares its one-step model's tuning)."""

    KIND: ClassVar[str] = "tune"
    KEY_FIELDS: ClassVar[tuple[str, ...]] = (*_COMMON_KEY, "grid", "inner_folds")

    participant: int
    algorithm: str
    home_task: str
    params: dict[str, Any]
    resolved_params: dict[str, Any]
    grid: dict[str, list[Any]]
    inner_folds: int
    seed: int
    #: the most training samples of an inner fold (the tighter of the algorithm's
    #: ``max_train_samples`` and ``tuning.max_train_samples``)
    max_train: int | None
    data: DataIdentity
    forecast: Forecast
    #: the training set tuned on
    members: tuple[tuple[int, str], ...]

    @property
    def tuning(self) -> Tuning:
        """How its grid is chosen."""
        seeds = (self.seed, self.participant, self.home_task)
        return Tuning(self.grid, self.inner_folds, self.max_train, seeds)


@dataclass(frozen=True)
class FitUnit(_Unit):
    """One fold model: fitted on fold ``fold`` of its training set (its ``members``;
    ``home_task`` is their tasks' ``+``-joined name) and scored on ``test_tasks`` of
    ``participant``. With ``shots`` > 0 its one test task's first ``shots`` samples join
    the training set and are left out of its score."""

    KIND: ClassVar[str] = "fit"
    KEY_FIELDS: ClassVar[tuple[str, ...]] = (
        *_COMMON_KEY,
        "fold",
        "n_folds",
        "fold_mode",
        "tuned",
        "test_tasks",
        "max_test",
        "shots",
        "adapt",
    )
    SORTED_IN_KEY: ClassVar[tuple[str, ...]] = ("test_tasks",)
    OWN_IN_KEY: ClassVar[tuple[str, ...]] = ("fold",)

    participant: int
    algorithm: str
    home_task: str
    members: tuple[tuple[int, str], ...]
    fold: int
    n_folds: int
    #: a fold mode, or the splitter (described as its class path and parameters)
    fold_mode: str | FoldSplitter
    params: dict[str, Any]
    resolved_params: dict[str, Any]
    tuned: dict[str, Any]
    test_tasks: tuple[str, ...]
    seed: int
    max_train: int | None
    max_test: int | None
    data: DataIdentity
    forecast: Forecast
    shots: int = 0
    #: refit on the shots, and also update the home-trained model online on them
    adapt: bool = False

    @property
    def train_tasks(self) -> tuple[str, ...]:
        """The members' tasks, each once, in member order."""
        return TrainingSet(self.participant, self.members).tasks

    @property
    def train_participants(self) -> tuple[int, ...]:
        return TrainingSet(self.participant, self.members).participants


# ---- units ------------------------------------------------------------------------------


def data_identity(plan: ResolvedStudy, training: TrainingSet) -> DataIdentity:
    """What decides the samples the units of ``training`` read (see ``DataIdentity``)."""
    config = plan.config
    read = sorted({training.participant, *training.participants})
    margin = plan.margin
    return DataIdentity(
        dataset=config.dataset.name,
        dataset_params=key_params(plan.dataset, config.dataset.params),
        provenance=tuple((q, unit_key(participant_provenance(plan.dataset, q))) for q in read),
        selection=config.selection.key_params(),
        target=config.target,
        inputs=config.input_columns,
        margin=(margin.before, margin.after),
    )


def _identities(plan: ResolvedStudy) -> dict[TrainingSet, DataIdentity]:
    """``data_identity`` of every training set of the study (each computed once)."""
    return {
        training: data_identity(plan, training)
        for sets in plan.training_sets.values()
        for training in sets
    }


def unit_horizons(plan: ResolvedStudy) -> tuple[int, ...]:
    """The horizons that have fit units: the direct ones, and 1 for the rollout's model."""
    config = plan.config
    direct = set(config.horizons) if "direct" in config.prediction else set()
    return tuple(sorted(direct | ({1} if "rollout" in config.prediction else set())))


def forecast_of(plan: ResolvedStudy, algorithm: str, horizon: int, members: int = 1) -> Forecast:
    """The forecasting part of a unit of ``algorithm`` at ``horizon``: the plan's recipe,
    and how the unit is scored (its intervals across a training set of ``members``)."""
    config = plan.config
    rolls_out = horizon == 1 and "rollout" in config.prediction
    direct = "direct" in config.prediction and horizon in config.horizons
    return Forecast(
        recipe=plan.recipes[(algorithm, horizon)],
        horizon_param=getattr(plan.registry.get_spec(algorithm), "horizon_param", None),
        references=tuple(config.references),
        direct=direct,
        rollout_horizons=tuple(config.horizons) if rolls_out else (),
        rollout_stride=config.rollout_stride if rolls_out else 0,
        intervals=tuple(config.intervals),
        reference_start=config.reference_start,
        cross_task=cross_task_of(config.interval_calibration, members, config.intervals, direct),
    )


def tuning_horizons(plan: ResolvedStudy) -> tuple[int, ...]:
    """The horizons whose models are tuned: each one, or only the shortest when the
    tuning is shared (``tuning.per_horizon: false``)."""
    horizons = unit_horizons(plan)
    return horizons if plan.config.tuning.per_horizon else horizons[:1]


def tuned_choice(
    plan: ResolvedStudy,
    tuned: Mapping[tuple[int, str, str, int], Mapping[str, Any]],
    where: tuple[int, str, str],
    horizon: int,
) -> dict[str, Any]:
    """The parameters tuned for a (participant, algorithm, home task) at ``horizon``, or
    at the shortest horizon when the tuning is shared; empty when nothing was tuned."""
    tuned_at = horizon if plan.config.tuning.per_horizon else tuning_horizons(plan)[0]
    return dict(tuned.get((*where, tuned_at), {}))


def _tuned_sets(plan: ResolvedStudy) -> list[tuple[str, TrainingSet]]:
    """(algorithm, training set) in table order, participant first; a few-shot set
    shares the tuning of its home task, so only the sets without shots are tuned."""
    return [
        (algorithm, training)
        for participant in plan.participants
        for algorithm in plan.algorithms
        for training in plan.training_sets[participant]
        if not training.shots
    ]


def tuning_units(plan: ResolvedStudy) -> list[TuneUnit]:
    """One unit per training set (participant and home task, for one-task training),
    horizon and algorithm that has parameters to tune (each horizon's model is tuned on
    its own target)."""
    units = []
    data = _identities(plan)
    inner = plan.config.tuning.inner_folds
    inner_cap = plan.config.tuning.max_train_samples
    for (algorithm, training), horizon in itertools.product(
        _tuned_sets(plan), tuning_horizons(plan)
    ):
        grid = plan.grids[algorithm]
        if not grid:
            continue
        forecast = forecast_of(plan, algorithm, horizon)
        units.append(
            TuneUnit(
                participant=training.participant,
                algorithm=algorithm,
                home_task=training.name,
                members=training.members,
                params=plan.params[algorithm],
                resolved_params=plan.resolved_params[algorithm],
                grid=grid,
                inner_folds=inner,
                seed=plan.config.seed,
                max_train=_smallest(plan.max_train(algorithm), inner_cap),
                data=data[training],
                forecast=replace(
                    forecast, direct=True, rollout_horizons=(), rollout_stride=0, intervals=()
                ),
            )
        )
    return units


def read_only(values: Mapping[str, Any]) -> Mapping[str, Any]:
    """A read-only view of a copy of ``values``: the units that share it describe it once
    (``exogen.store.unit_store.described``), and none can change it under another."""
    return MappingProxyType(dict(values))


def _smallest(*limits: int | None) -> int | None:
    """The tightest of several sample limits (None: no limit)."""
    return min((limit for limit in limits if limit is not None), default=None)


def fit_units(
    plan: ResolvedStudy, tuned: Mapping[tuple[int, str, str, int], Mapping[str, Any]]
) -> list[FitUnit]:
    """Every fold of every (participant, algorithm, training set, horizon), in table order.

    ``tuned`` maps (participant, algorithm, home task, horizon) to the parameters chosen
    by its tuning unit; combinations without tuning are absent."""
    units = []
    data = _identities(plan)
    resolved = {name: read_only(plan.resolved_params[name]) for name in plan.algorithms}
    for participant in plan.participants:
        for algorithm, training, horizon in itertools.product(
            plan.algorithms, plan.training_sets[participant], unit_horizons(plan)
        ):
            where = (participant, algorithm, training.name)
            group = _FoldGroup(
                algorithm=algorithm,
                training=training,
                resolved=resolved[algorithm],
                tuned=read_only(tuned_choice(plan, tuned, where, horizon)),
                forecast=forecast_of(plan, algorithm, horizon, len(training.members)),
                data=data[training],
            )
            units += [_fit_unit(plan, group, fold) for fold in range(plan.config.fold_models)]
    return units


@dataclass(frozen=True)
class _FoldGroup:
    """What the fold units of one algorithm, training set and horizon share; its
    mappings are read-only views, so that each is described once for all of them."""

    algorithm: str
    training: TrainingSet
    resolved: Mapping[str, Any]
    tuned: Mapping[str, Any]
    forecast: Forecast
    data: DataIdentity


def _fit_unit(plan: ResolvedStudy, group: _FoldGroup, fold: int) -> FitUnit:
    """The fit unit of fold ``fold`` of the group's training set."""
    config, training, algorithm = plan.config, group.training, group.algorithm
    test_tasks = (training.destination,) if training.destination else plan.tasks
    if config.folds == WHOLE:  # nothing of a member is held out: score the others only
        test_tasks = tuple(t for t in test_tasks if t not in training.own_tasks())
    adapt = bool(training.shots) and algorithm in config.training.adapt_algorithms()
    return FitUnit(
        participant=training.participant,
        algorithm=algorithm,
        home_task=training.name,
        members=training.members,
        fold=fold,
        n_folds=config.fold_models,
        fold_mode=config.folds,
        params=plan.params[algorithm],
        resolved_params=group.resolved,  # type: ignore[arg-type]
        tuned=group.tuned,  # type: ignore[arg-type]
        test_tasks=test_tasks,
        seed=config.seed,
        max_train=plan.max_train(algorithm),
        max_test=config.max_test_samples,
        data=group.data,
        forecast=group.forecast,
        shots=training.shots,
        adapt=adapt,
    )
