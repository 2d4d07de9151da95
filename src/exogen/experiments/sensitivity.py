"""The study over a grid of evaluation choices: does the published result hold?

Every *variant* is a normal study (``run_study``) of the base config with other values of
the choices in ``AXES``: folds, target, selection, inputs, and the forecasting choices
history (steps of history in the inputs) and horizon (a variant of horizon h is the study
of horizons [h], scored on its h-step direct predictions). All variants share the base's
unit store, so a unit is never computed twice, across variants or across reruns (a
variant whose units are all stored costs only its loading and scoring).

Layout of ``OUT`` (the base config's ``out``):

- ``OUT/`` is the default variant's study directory, exactly what ``exogen study --out
  OUT`` writes for the base config (so ``exogen report OUT`` works, and shows the
  sensitivity section);
- ``OUT/sensitivity/<variant>/`` is each other variant's study directory;
- ``OUT/sensitivity/`` also holds the sensitivity table, the per-variant summary, the
  effect of each choice and the diagnosis tables (named by ``exogen.layout.SensitivityDir``).

The grid is a union of blocks, each the product of its axis values. Variants too costly
at full size are restricted by the study's own fields, per selection kind
(``restrictions``): ``max_train_samples`` (a seeded subsample of each training fold) and
``max_test_samples`` (a seeded subsample of each test set); each variant's summary, the
table and the report state them. The defaults are measured to fit the PeARL grid into 45
minutes on 2 cores (``docs/sensitivity.md``).
"""

from __future__ import annotations

import json
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path
from typing import Any, cast

import pandas as pd
from pydantic import ValidationError

from exogen.analysis.diagnosis import (
    output_cells,
    output_summary,
    pair_shift,
    shift_table,
    shift_transfer_correlation,
)
from exogen.analysis.matrices import participants, tasks
from exogen.analysis.sensitivity import (
    NAMED_AXES,
    STEP_AXES,
    Choice,
    VariantResults,
    axis_effects,
    closest_text,
    score_variant,
    variant_summary,
)
from exogen.atomic import replace_folder_atomically, write_atomic
from exogen.config.parts import SelectionKind
from exogen.config.run_options import RunOptions
from exogen.config.sensitivity import (
    SensitivityConfig,
)
from exogen.config.study import StudyConfig, describe_config_errors
from exogen.data.registry import DatasetSource, participant_provenance
from exogen.datasets import resolve_dataset
from exogen.errors import ConfigError
from exogen.evaluation.resolved import ModelRegistry, resolve_study, select
from exogen.execution.execute import ProgressCallback
from exogen.experiments.study import StudyOutcome, run_study
from exogen.layout import SensitivityDir, StudyDir
from exogen.parquet import write_parquet
from exogen.samples import DELTA_TARGETS, build_samples

# ---- variants -------------------------------------------------------------------------


@dataclass(frozen=True)
class Variant:
    """One study of the grid."""

    name: str
    choices: dict[str, Choice]
    config: StudyConfig
    options: RunOptions
    default: bool

    @property
    def directory(self) -> Path:
        return self.options.output_dir(self.config)

    def restricted(self) -> str:
        """How its fits and test sets are cut, in words ("none" if not at all)."""
        parts = []
        if self.config.max_train_samples:
            limits = ", ".join(f"{a} {n}" for a, n in self.config.max_train_samples.items())
            parts.append(f"seeded training subsample per fold of at most: {limits}")
        if self.config.max_test_samples is not None:
            parts.append(
                f"each test set scored on a seeded subsample of at most "
                f"{self.config.max_test_samples} samples"
            )
        return "; ".join(parts) or "none"


def _inputs_name(inputs: str | list[str]) -> str:
    return inputs if isinstance(inputs, str) else "custom(" + "+".join(inputs) + ")"


def base_choices(base: StudyConfig) -> dict[str, Choice]:
    """The default variant's choices; its horizon is the base's shortest (the one its
    scores read; 1 unless the base sets ``horizons`` otherwise)."""
    return {
        "folds": str(base.folds),  # a fold mode: a grid's base has no splitter
        "target": base.target,
        "selection": base.selection.kind,
        "inputs": _inputs_name(base.inputs),
        "history": base.history,
        "horizon": min(base.horizons),
    }


def variant_name(choices: Mapping[str, Choice], base: Mapping[str, Choice]) -> str:
    """``<folds>-<target>-<selection>-<inputs>``, then ``-history<k>`` and ``-horizon<h>``
    only where the variant's value differs from the base's (``base``: ``base_choices``),
    so the names of a grid without those axes are those it always had."""
    name = "-".join(str(choices[axis]) for axis in NAMED_AXES)
    for axis in STEP_AXES:
        if choices[axis] != base[axis]:
            name += f"-{axis}{choices[axis]}"
    return name


def variant_config(config: SensitivityConfig, choices: Mapping[str, Choice]) -> StudyConfig:
    """The base study with these choices and its selection's restriction.

    A horizon h other than the base's makes the study of horizons [h], scored at h
    (``horizon_rows``)."""
    base = config.base
    defaults = base_choices(base)
    values = base.model_dump()
    values["folds"] = choices["folds"]
    values["target"] = choices["target"]
    if choices["target"] not in DELTA_TARGETS:  # the references extrapolate deltas only
        values["references"] = []
    if choices["inputs"] != defaults["inputs"]:
        values["inputs"] = choices["inputs"]
    values["history"] = choices["history"]
    if choices["horizon"] != defaults["horizon"]:
        values["horizons"] = [int(choices["horizon"])]
    values["selection"] = {**values["selection"], "kind": choices["selection"]}
    restriction = config.restrictions.get(cast(SelectionKind, choices["selection"]))
    if restriction is not None:
        values["max_train_samples"] = {**base.max_train_samples, **restriction.max_train_samples}
        if restriction.max_test_samples is not None:
            values["max_test_samples"] = restriction.max_test_samples
    try:
        return StudyConfig(**values)
    except ValidationError as exc:
        raise ConfigError(
            f"variant {variant_name(choices, defaults)}: " + "; ".join(describe_config_errors(exc))
        ) from None


def base_folder(config: SensitivityConfig) -> StudyDir:
    """The default variant's study folder (``OUT``)."""
    return StudyDir(config.run.output_dir(config.base))


def variants(config: SensitivityConfig) -> list[Variant]:
    """The default variant (the base, in ``out``) first, then every other combination of
    the grid once, in grid order (each in ``out/sensitivity/<name>``), all sharing the
    base's unit store."""
    default_choices = base_choices(config.base)
    store = config.run.unit_store_dir(config.base)
    base_options = config.run.model_copy(update={"unit_store": store})
    grid_folder = base_folder(config).sensitivity
    result = [
        Variant(
            variant_name(default_choices, default_choices),
            default_choices,
            variant_config(config, default_choices),
            base_options,
            True,
        )
    ]
    seen = {result[0].name}
    for block in config.grid:
        for choices in block.combinations(default_choices):
            name = variant_name(choices, default_choices)
            if name in seen:
                continue
            seen.add(name)
            out = grid_folder.variant(name).path
            options = base_options.model_copy(update={"out": out})
            result.append(Variant(name, choices, variant_config(config, choices), options, False))
    return result


# ---- running --------------------------------------------------------------------------


class CachedSource:
    """A dataset whose tasks are loaded once for all variants."""

    def __init__(self, source: DatasetSource) -> None:
        self.source = source
        self.name = source.name
        self.identified_by_content = getattr(source, "identified_by_content", False)
        self._load = cache(source.load_task)

    def participants(self) -> tuple[int, ...]:
        return self.source.participants()

    def tasks(self) -> tuple[str, ...]:
        return self.source.tasks()

    def load_task(self, participant: int, task: str) -> pd.DataFrame:
        return self._load(participant, task)

    def provenance(self) -> dict[str, Any]:
        return self.source.provenance()

    def participant_provenance(self, participant: int) -> dict[str, Any]:
        return participant_provenance(self.source, participant)


@dataclass(frozen=True)
class SensitivityOutcome:
    """What a finished sensitivity run produced (also on disk, see the module docstring)."""

    table: pd.DataFrame
    summary: pd.DataFrame
    effects: pd.DataFrame
    closest: list[str]
    record: dict[str, Any]
    out: Path


@dataclass
class _Collected:
    """What the variants give, gathered in grid order for the tables."""

    rows: list[pd.DataFrame] = field(default_factory=list)
    cells: list[pd.DataFrame] = field(default_factory=list)
    outputs: list[pd.DataFrame] = field(default_factory=list)
    correlations: list[pd.DataFrame] = field(default_factory=list)
    records: list[dict[str, Any]] = field(default_factory=list)
    shift_by_selection: dict[str, pd.DataFrame] = field(default_factory=dict)


def run_sensitivity(
    config: SensitivityConfig,
    *,
    dataset: DatasetSource | None = None,
    registry: ModelRegistry | None = None,
    progress: ProgressCallback | None = None,
) -> SensitivityOutcome:
    """Run every variant (finishing what a previous run left), then write the tables.

    ``progress`` is called after every unit, its ``stage`` naming the variant.

    Examples
    --------
    >>> import exogen
    >>> from exogen.config.sensitivity import build_sensitivity_config
    >>> grid = {"folds": ["contiguous", "shuffled"], "target": ["forward_delta"],
    ...         "selection": ["all"], "inputs": ["paper"]}
    >>> config = build_sensitivity_config(
    ...     {
    ...         "dataset": {"name": "synthetic", "params": {"participants": 1, "blocks": 2}},
    ...         "algorithms": ["knn"], "tasks": ["H", "V"], "selection": {"kind": "all"},
    ...         "n_jobs": 1, "out": "runs/doc-grid",
    ...         "sensitivity": {"grid": [grid], "restrictions": {}},
    ...     }
    ... )
    >>> outcome = exogen.run_sensitivity(config)
    >>> sorted(outcome.table["variant"].unique())
    ['contiguous-forward_delta-all-paper', 'shuffled-forward_delta-all-paper']
    """
    started = time.perf_counter()
    grid = variants(config)
    source = CachedSource(
        dataset
        if dataset is not None
        else resolve_dataset(
            config.base.dataset.name, config.base.dataset.params, field="base.dataset.name"
        )
    )
    _check_plans(grid, source, registry)
    folder = base_folder(config).sensitivity
    folder.path.mkdir(parents=True, exist_ok=True)
    collected = _Collected()
    for number, variant in enumerate(grid, start=1):
        stage = f"variant {number}/{len(grid)}: {variant.name}" + (
            " (default)" if variant.default else ""
        )
        outcome = run_study(
            variant.config,
            variant.options,
            dataset=source,
            registry=registry,
            progress=progress,
            stage=stage,
        )
        _collect(collected, variant, outcome, source)
    return _finish(config, collected, folder, time.perf_counter() - started)


def _check_plans(
    grid: list[Variant], source: DatasetSource, registry: ModelRegistry | None
) -> None:
    """Resolve every variant (names, model parameters) before the grid folder is touched:
    a bad value fails at once, not after the variants before it ran and the old grid's
    tables were removed."""
    for variant in grid:
        try:
            resolve_study(variant.config, dataset=source, registry=registry)
        except ConfigError as exc:
            raise ConfigError(f"variant {variant.name}: {exc}") from None


def _collect(
    collected: _Collected, variant: Variant, outcome: StudyOutcome, source: DatasetSource
) -> None:
    """Score one finished variant and keep its diagnosis tables, both from its direct
    predictions at its own horizon."""
    scored = VariantResults(
        variant.name, variant.choices, variant.restricted(), variant.default, outcome.results
    )
    results = scored.scored
    collected.rows.append(score_variant(scored))
    tag = {"variant": variant.name}
    collected.cells.append(output_cells(results).assign(**tag))
    collected.outputs.append(output_summary(results).assign(**tag))
    # one selection per kind in a grid (the base's parameters, another kind)
    kind = variant.config.selection.kind
    shifts = collected.shift_by_selection
    if kind not in shifts:
        shifts[kind] = _shift(source, variant.config, participants(results), tasks(results))
    pairs = pair_shift(shifts[kind], variant.config.input_columns)
    collected.correlations.append(shift_transfer_correlation(pairs, results).assign(**tag))
    collected.records.append(
        {
            "name": variant.name,
            "default": variant.default,
            "choices": variant.choices,
            "restricted": variant.restricted(),
            "label": variant.config.label(),
            "directory": str(variant.directory),
            # the identity of the variant's study (``exogen.config.identity``)
            "study_id": outcome.summary["study"],
            "units": outcome.summary["units"],
            "wall_seconds": outcome.summary["wall_seconds"],
        }
    )


def _finish(
    config: SensitivityConfig, collected: _Collected, folder: SensitivityDir, seconds: float
) -> SensitivityOutcome:
    """Write the tables across the variants, built beside the old ones and moved onto
    them together at the end: until then the previous grid's tables stay whole."""
    table = pd.concat(collected.rows, ignore_index=True)
    summary = variant_summary(table)
    effects = axis_effects(table)
    closest = closest_text(summary)
    shift = pd.concat(
        [frame.assign(selection=key) for key, frame in collected.shift_by_selection.items()],
        ignore_index=True,
    )
    records = collected.records
    units = {kind: sum(r["units"][kind] for r in records) for kind in ("computed", "reused")}
    record = {
        "config": config.model_dump(mode="json"),
        "variants": records,
        "closest": closest,
        "units": units,
        "wall_seconds": seconds,
    }
    with replace_folder_atomically(folder.path, whole=False) as building:
        _write_tables(SensitivityDir(building), table, summary, effects, shift, collected)
        write_atomic(SensitivityDir(building).record, json.dumps(record, indent=2).encode())
    return SensitivityOutcome(table, summary, effects, closest, record, base_folder(config).path)


def _shift(
    source: DatasetSource, config: StudyConfig, who: list[int], which: list[str]
) -> pd.DataFrame:
    """Input shift of every task pair, on the samples this selection gives (all 12 inputs;
    the pair measures then keep a variant's own inputs)."""
    samples = {
        (p, t): select(
            build_samples(source.load_task(p, t), inputs="paper"), config.selection, config.seed
        )
        for p in who
        for t in which
    }
    return shift_table(samples)


def _write_tables(
    folder: SensitivityDir,
    table: pd.DataFrame,
    summary: pd.DataFrame,
    effects: pd.DataFrame,
    shift: pd.DataFrame,
    collected: _Collected,
) -> None:
    """Every table across the variants, into ``folder`` (the staging folder)."""
    _write(folder.table, table)
    _write(folder.table_csv, table)
    _write(folder.variants_csv, summary)
    _write(folder.effects_csv, effects)
    _write(folder.output_cells, pd.concat(collected.cells, ignore_index=True))
    _write(folder.output_summary_csv, pd.concat(collected.outputs, ignore_index=True))
    _write(folder.shift, shift)
    _write(folder.shift_csv, shift)
    _write(folder.correlation_csv, pd.concat(collected.correlations, ignore_index=True))


def _write(path: Path, frame: pd.DataFrame) -> None:
    if path.suffix == ".parquet":
        write_parquet(frame, path)
    else:
        frame.to_csv(path, index=False)
