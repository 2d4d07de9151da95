"""What is fitted on what: the study's work units and their keys.

For each participant, algorithm and home task, the home task's selected samples are cut
into ``n_folds`` folds. A *fit unit* is one fold: the model is fitted on the other folds,
scored on its held-out fold (the diagonal of the transfer matrix) and on the whole of
every other task of the participant (the off-diagonal cells), each test task selected
like the home task. A *tuning unit* comes first where a model's registry entry has a
``tune_grid`` (LWPR's ``init_D``): it chooses those parameters once per participant and
home task by inner contiguous cross-validation on the home task only, and the fit units
of that home task use the choice for every fold and test task.

A unit's key hashes everything that decides its numbers (the provenance of its
participant's data, ``exogen.data.registry.participant_provenance``; participant,
algorithm and resolved parameters, home task, fold, folds, selection, target, inputs,
seed, training restriction, tuned parameters, test tasks, test-set cap if any, and the
code that computes it: exogen's version and source and the numerical libraries' versions,
``exogen.store.identity``) and nothing else: the output directory and the R^2
averaging are not in it, since a unit stores sufficient statistics from which every score
is computed (``exogen.evaluation.metrics``).
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any

from exogen.config.study import StudyConfig
from exogen.data.registry import key_params, participant_provenance
from exogen.evaluation.plan import StudyPlan
from exogen.models.scaling import DEFAULT_MIN_STD
from exogen.samples import STEPS_PER_SECOND, Samples, Windows, history_names, is_difference
from exogen.store.identity import code_entry
from exogen.store.unit_store import unit_key
from exogen.training.sets import TrainingSet


@dataclass(frozen=True)
class Forecast:
    """What a unit predicts and against what it is measured: its horizon, the model's
    features (``inputs`` or the ``last_step`` of the outputs), the references its skill
    is measured against, whether it reports the direct prediction, and the horizons its
    one-step model is rolled out to (empty: no rollout)."""

    horizon: int = 1
    features: str = "inputs"
    horizon_param: str | None = None
    references: tuple[str, ...] = ()
    direct: bool = True
    rollout_horizons: tuple[int, ...] = ()
    history: int = 0
    history_form: str = "differences"
    input_columns: tuple[str, ...] = ()
    #: per model input, the standard deviation below which the guarded scaler only
    #: centres it (None: the scaler's own default for every input)
    scale_floor: tuple[float, ...] | None = None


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


class _ReadsPayload:
    """What every unit shares: which data it reads, and what it trains on (the
    members of its training set, ``exogen.training``)."""

    participant: int
    forecast: Forecast
    members: tuple[tuple[int, str], ...]

    @property
    def payload(self) -> tuple[int, int]:
        """The data the unit reads: its participant's samples at its horizon."""
        return (self.participant, self.forecast.horizon)


@dataclass(frozen=True)
class TuneUnit(_ReadsPayload):
    key: str
    participant: int
    algorithm: str
    home_task: str
    params: dict[str, Any]
    grid: dict[str, list[Any]]
    inner_folds: int
    seed: int
    max_train: int | None
    description: dict[str, Any] = field(repr=False)
    forecast: Forecast = field(default_factory=Forecast)
    #: the training set tuned on; empty: the participant's home task (a unit built
    #: outside a study, ``exogen.experiments.fitted``, tunes on the samples it is given)
    members: tuple[tuple[int, str], ...] = ()


@dataclass(frozen=True)
class FitUnit(_ReadsPayload):
    """One fold model: fitted on fold ``fold`` of its training set (its ``members``:
    ``train_tasks`` of ``train_participants``; ``home_task`` is the tasks' ``+``-joined
    name) and scored on ``test_tasks`` of ``participant``. With ``shots`` > 0 its one test
    task's first ``shots`` samples join the training set and are left out of its score."""

    key: str
    participant: int
    algorithm: str
    home_task: str
    train_tasks: tuple[str, ...]
    train_participants: tuple[int, ...]
    members: tuple[tuple[int, str], ...]
    fold: int
    n_folds: int
    fold_mode: str
    params: dict[str, Any]
    tuned: dict[str, Any]
    test_tasks: tuple[str, ...]
    seed: int
    max_train: int | None
    max_test: int | None
    description: dict[str, Any] = field(repr=False)
    forecast: Forecast = field(default_factory=Forecast)
    shots: int = 0
    #: refit on the shots, and also update the home-trained model online on them
    adapt: bool = False


# ---- units ------------------------------------------------------------------------------


def _base_description(plan: StudyPlan, algorithm: str, training: TrainingSet) -> dict:
    """What every unit's key holds; its ``code`` entry is left out of the unit's identity
    (``exogen.store.unit_store.identity_key``), which finds the unit again after an upgrade.
    A training set other than one task of the participant adds its members (and shots)
    and the provenance of every other participant it reads, so the units of a one-task
    training set keep the keys of a study without the field."""
    config = plan.config
    participant, home = training.participant, training.name
    extra: dict[str, Any] = {}
    if not training.own:
        others = [q for q in training.participants if q != participant]
        extra["training_set"] = {
            "members": [list(member) for member in training.members],
            "provenance": {
                str(q): unit_key(participant_provenance(plan.dataset, q)) for q in others
            },
            **(
                {"shots": training.shots, "destination": training.destination}
                if training.shots
                else {}
            ),
        }
    return {
        "code": code_entry(),
        "dataset": {
            "name": config.dataset.name,
            "params": key_params(plan.dataset, config.dataset.params),
            "provenance": unit_key(participant_provenance(plan.dataset, participant)),
        },
        "participant": participant,
        "algorithm": algorithm,
        "params": plan.resolved_params[algorithm],
        "home_task": home,
        "selection": config.selection.key_params(),
        "target": config.target,
        "inputs": list(config.input_columns),
        "seed": config.seed,
        "max_train_samples": plan.max_train(algorithm),
        **extra,
    }


def unit_horizons(plan: StudyPlan) -> tuple[int, ...]:
    """The horizons that have fit units: the direct ones, and 1 for the rollout's model."""
    config = plan.config
    direct = set(config.horizons) if "direct" in config.prediction else set()
    return tuple(sorted(direct | ({1} if "rollout" in config.prediction else set())))


def forecast_of(plan: StudyPlan, algorithm: str, horizon: int) -> Forecast:
    """The forecasting part of a unit of ``algorithm`` at ``horizon``."""
    config = plan.config
    spec = plan.registry.get_spec(algorithm)
    rolls_out = horizon == 1 and "rollout" in config.prediction
    return Forecast(
        horizon=horizon,
        features=getattr(spec, "features", "inputs"),
        horizon_param=getattr(spec, "horizon_param", None),
        references=tuple(config.references),
        direct="direct" in config.prediction and horizon in config.horizons,
        rollout_horizons=tuple(config.horizons) if rolls_out else (),
        history=config.history,
        history_form=config.history_form,
        input_columns=config.input_columns,
        scale_floor=scale_floor(config),
    )


def scale_floor(config: StudyConfig) -> tuple[float, ...] | None:
    """The guarded scaler's floor per model input: the device-unit floor for an input and
    a lagged value, that floor per step for a history difference (a channel that changes by
    less than half a unit per second is near-constant). None without differences."""
    if not config.history or config.history_form != "differences":
        return None
    names = config.input_columns + history_names(
        config.input_columns, config.history, config.history_form
    )
    per_step = DEFAULT_MIN_STD / STEPS_PER_SECOND
    return tuple(per_step if is_difference(name) else DEFAULT_MIN_STD for name in names)


def _forecast_description(plan: StudyPlan, forecast: Forecast) -> dict[str, Any]:
    """What the forecasting choices add to a unit's key: nothing for a one-step study,
    whose description stays that of a study without forecasting."""
    choices = plan.config.forecasting()
    if not choices:
        return {}
    reach = plan.config.reach()
    values: dict[str, Any] = {
        **choices,
        "horizon": forecast.horizon,
        "direct": forecast.direct,
        "reach": [reach.before, reach.after],
    }
    if not forecast.rollout_horizons:
        values.pop("rollout_stride", None)
    values["rollout_horizons"] = list(forecast.rollout_horizons)
    if forecast.scale_floor is not None:
        values["scale_floor"] = list(forecast.scale_floor)
    return {"forecast": values}


def tuning_horizons(plan: StudyPlan) -> tuple[int, ...]:
    """The horizons whose models are tuned: each one, or only the shortest when the
    tuning is shared (``tuning.per_horizon: false``)."""
    horizons = unit_horizons(plan)
    return horizons if plan.config.tuning.per_horizon else horizons[:1]


def tuned_choice(
    plan: StudyPlan,
    tuned: Mapping[tuple[int, str, str, int], Mapping[str, Any]],
    where: tuple[int, str, str],
    horizon: int,
) -> dict[str, Any]:
    """The parameters tuned for a (participant, algorithm, home task) at ``horizon``, or
    at the shortest horizon when the tuning is shared; empty when nothing was tuned."""
    tuned_at = horizon if plan.config.tuning.per_horizon else tuning_horizons(plan)[0]
    return dict(tuned.get((*where, tuned_at), {}))


def _tuned_sets(plan: StudyPlan) -> list[tuple[str, TrainingSet]]:
    """(algorithm, training set) in table order, participant first; a few-shot set
    shares the tuning of its home task, so only the sets without shots are tuned."""
    return [
        (algorithm, training)
        for participant in plan.participants
        for algorithm in plan.algorithms
        for training in plan.training_sets[participant]
        if not training.shots
    ]


def tuning_units(plan: StudyPlan) -> list[TuneUnit]:
    """One unit per training set (participant and home task, for one-task training),
    horizon and algorithm that has parameters to tune (each horizon's model is tuned on
    its own target)."""
    units = []
    inner = plan.config.tuning.inner_folds
    inner_cap = plan.config.tuning.max_train_samples
    for (algorithm, training), horizon in itertools.product(
        _tuned_sets(plan), tuning_horizons(plan)
    ):
        grid = plan.grids[algorithm]
        if not grid:
            continue
        forecast = forecast_of(plan, algorithm, horizon)
        description = {
            **_base_description(plan, algorithm, training),
            "kind": "tune",
            "grid": grid,
            "inner_folds": inner,
            # only when set: the units of a study without it keep their keys
            **({} if inner_cap is None else {"inner_max_train_samples": inner_cap}),
            **_forecast_description(plan, replace(forecast, direct=True, rollout_horizons=())),
        }
        units.append(
            TuneUnit(
                key=unit_key(description),
                participant=training.participant,
                algorithm=algorithm,
                home_task=training.name,
                members=training.members,
                params=plan.params[algorithm],
                grid=grid,
                inner_folds=inner,
                seed=plan.config.seed,
                max_train=_smallest(plan.max_train(algorithm), inner_cap),
                description=description,
                forecast=forecast,
            )
        )
    return units


def _smallest(*limits: int | None) -> int | None:
    """The tightest of several sample limits (None: no limit)."""
    return min((limit for limit in limits if limit is not None), default=None)


def fit_units(
    plan: StudyPlan, tuned: Mapping[tuple[int, str, str, int], Mapping[str, Any]]
) -> list[FitUnit]:
    """Every fold of every (participant, algorithm, training set, horizon), in table order.

    ``tuned`` maps (participant, algorithm, home task, horizon) to the parameters chosen
    by its tuning unit; combinations without tuning are absent."""
    units = []
    for participant in plan.participants:
        for algorithm, training, horizon in itertools.product(
            plan.algorithms, plan.training_sets[participant], unit_horizons(plan)
        ):
            chosen = tuned_choice(plan, tuned, (participant, algorithm, training.name), horizon)
            forecast = forecast_of(plan, algorithm, horizon)
            units += [
                _fit_unit(plan, (algorithm, training, fold), chosen, forecast)
                for fold in range(plan.config.n_folds)
            ]
    return units


def _fit_unit(
    plan: StudyPlan,
    where: tuple[str, TrainingSet, int],
    chosen: dict[str, Any],
    forecast: Forecast,
) -> FitUnit:
    """The fit unit of fold ``fold`` of ``training`` for ``algorithm``."""
    config = plan.config
    algorithm, training, fold = where
    test_tasks = (training.destination,) if training.destination else plan.tasks
    adapt = bool(training.shots) and algorithm in config.training.adapt_algorithms()
    description = {
        **_base_description(plan, algorithm, training),
        "kind": "fit",
        "fold": fold,
        "n_folds": config.n_folds,
        "folds": config.folds,
        "tuned": chosen,
        "test_tasks": sorted(test_tasks),
        **({"adapt": True} if adapt else {}),
        **_forecast_description(plan, forecast),
    }
    if config.max_test_samples is not None:
        # only when set, like the forecasting entry: an uncapped unit's
        # description is that of a study without the field
        description["max_test_samples"] = config.max_test_samples
    return FitUnit(
        key=unit_key(description),
        participant=training.participant,
        algorithm=algorithm,
        home_task=training.name,
        train_tasks=training.tasks,
        train_participants=training.participants,
        members=training.members,
        fold=fold,
        n_folds=config.n_folds,
        fold_mode=config.folds,
        params=plan.params[algorithm],
        tuned=chosen,
        test_tasks=test_tasks,
        seed=config.seed,
        max_train=plan.max_train(algorithm),
        max_test=config.max_test_samples,
        description=description,
        forecast=forecast,
        shots=training.shots,
        adapt=adapt,
    )
