"""How many samples each unit trains on, known before anything is fitted, and the model
parameters those sizes make impossible.

A fit unit trains on the other folds of its training set (each member cut into its own
folds), cut to ``max_train_samples``, plus its shots; a tuning unit's candidates on the
inner folds of the training set, cut to the tighter of ``max_train_samples`` and
``tuning.max_train_samples`` (``exogen.evaluation.work``, which computes them the same
way from the same fold indices). ``check_training_sizes`` compares the smallest of them
with every parameter that counts training samples (``exogen.config.model_params``:
``n_neighbors``), so ``knn: {n_neighbors: 1000000000}`` is one line naming the field and
the smallest training set, before the first unit runs, rather than a ``ValueError`` in
every fit.
"""

from __future__ import annotations

from collections.abc import Mapping

from exogen.config.model_params import check_sample_counts
from exogen.evaluation.folds import pooled_fold_indices
from exogen.evaluation.resolved import ResolvedStudy
from exogen.evaluation.units import FitUnit, TuneUnit, Tuning, UnitData, fit_units, tuning_units
from exogen.evaluation.work import member_folds


def _capped(n: int, limit: int | None) -> int:
    return n if limit is None else min(n, limit)


def fit_training_size(unit: FitUnit, data: UnitData) -> int:
    """The samples ``unit`` fits on (``work.fold_sets``'s training set)."""
    pooled = sum(len(train) for _, train, _ in member_folds(unit, data))
    return _capped(pooled, unit.max_train) + unit.shots


def tuning_training_size(unit: TuneUnit, data: UnitData) -> int:
    """The fewest samples a candidate of ``unit`` fits on (``work.tune_candidates``'s
    smallest inner training set)."""
    members = unit.members or ((unit.participant, unit.home_task),)
    lengths = [len(data.member(unit.participant, member)) for member in members]
    inner = pooled_fold_indices(lengths, unit.inner_folds, "contiguous")
    return min(_capped(len(train), unit.max_train) for train, _ in inner)


def check_training_sizes(
    plan: ResolvedStudy, unit_data: Mapping[tuple[int, int], UnitData]
) -> None:
    """A ``ConfigError`` for the first algorithm with a parameter its smallest training
    set (of a fit or of a tuning candidate) cannot have (see the module docstring)."""
    smallest: dict[str, tuple[int, str]] = {}
    for fit in fit_units(plan, {}):
        size = fit_training_size(fit, unit_data[fit.data_key])
        where = (
            f"the training set {fit.home_task} of participant {fit.participant} (fold "
            f"{fit.fold} of {fit.n_folds})"
        )
        if fit.algorithm not in smallest or size < smallest[fit.algorithm][0]:
            smallest[fit.algorithm] = (size, where)
    for name, (size, where) in smallest.items():
        check_sample_counts(name, _fixed(plan, name), plan.grids[name], size, where)
    for tune in tuning_units(plan):
        size = tuning_training_size(tune, unit_data[tune.data_key])
        where = (
            f"the tuning on training set {tune.home_task} of participant {tune.participant} "
            f"(its smallest of {tune.inner_folds} inner folds)"
        )
        check_sample_counts(tune.algorithm, _fixed(plan, tune.algorithm), tune.grid, size, where)


def _fixed(plan: ResolvedStudy, name: str) -> dict:
    """The parameters ``name`` fits with whatever its tuning chooses."""
    return {p: v for p, v in plan.resolved_params[name].items() if p not in plan.grids[name]}


def check_fit_sizes(
    plan: ResolvedStudy, model: tuple[str, Tuning], n_samples: int, where: str
) -> None:
    """For a model of ``algorithm`` fitted on all ``n_samples`` samples of its tasks
    (``exogen.fit_model``, with its ``tuning``; ``where`` names its training set): a
    ``ConfigError`` for a parameter its training set (cut to ``max_train_samples``) or
    its tuning's smallest inner training set (the samples in one block, as ``fit_model``
    tunes) cannot have."""
    name, tuning = model
    size = _capped(n_samples, tuning.max_train)
    check_sample_counts(name, _fixed(plan, name), tuning.grid, size, where)
    if tuning.grid:
        inner = pooled_fold_indices([n_samples], tuning.inner_folds, "contiguous")
        smallest = min(_capped(len(train), tuning.max_train) for train, _ in inner)
        where = f"the tuning's smallest of {tuning.inner_folds} inner folds"
        check_sample_counts(name, _fixed(plan, name), tuning.grid, smallest, where)
