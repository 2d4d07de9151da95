"""The study over a grid of evaluation choices: does the published result hold?

Every *variant* is a normal study (``run_study``) of the base config with other values of
the choices in ``AXES``: folds, target, selection, inputs. All variants share the base's
unit store, so a unit is never computed twice, across variants or across reruns (a
variant whose units are all stored costs only its loading and scoring).

Layout of ``OUT`` (the base config's ``out``):

- ``OUT/`` is the default variant's study directory, exactly what ``exogen study --out
  OUT`` writes for the base config (so ``exogen report OUT`` works, and shows the
  sensitivity section);
- ``OUT/sensitivity/<variant>/`` is each other variant's study directory;
- ``OUT/sensitivity/`` also holds the sensitivity table, the per-variant summary, the
  effect of each choice and the diagnosis tables (names in ``exogen.analysis.sensitivity``).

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
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any, Literal

import pandas as pd
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator
from rich.console import Console

from exogen.analysis import sensitivity as files
from exogen.analysis.diagnosis import (
    output_cells,
    output_summary,
    pair_shift,
    shift_table,
    shift_transfer_correlation,
)
from exogen.analysis.matrices import participants, tasks
from exogen.analysis.sensitivity import (
    AXES,
    VariantResults,
    axis_effects,
    closest_text,
    score_variant,
    variant_summary,
)
from exogen.atomic import replace_atomically, write_atomic
from exogen.data.registry import DatasetSource, dataset_names, get_dataset
from exogen.data.schema import INPUT_SETS
from exogen.errors import ConfigError
from exogen.evaluation.config import (
    SelectionKind,
    StudyConfig,
    Target,
    build_config,
    read_config_file,
)
from exogen.evaluation.protocol import ModelRegistry, select
from exogen.evaluation.runner import run_study
from exogen.samples import build_samples

FoldMode = Literal["contiguous", "shuffled"]
#: files this module derives under OUT/sensitivity (removed when a run starts)
DERIVED_FILES = (
    files.TABLE_FILE,
    files.TABLE_CSV,
    files.VARIANTS_CSV,
    files.EFFECTS_CSV,
    files.RECORD_FILE,
    files.OUTPUT_CELLS_FILE,
    files.OUTPUT_SUMMARY_CSV,
    files.SHIFT_FILE,
    files.SHIFT_CSV,
    files.CORRELATION_CSV,
)


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class GridBlock(_Strict):
    """The product of these values is part of the grid."""

    folds: list[FoldMode] = Field(min_length=1)
    target: list[Target] = Field(min_length=1)
    selection: list[SelectionKind] = Field(min_length=1)
    inputs: list[str] = Field(min_length=1)

    @field_validator("inputs")
    @classmethod
    def _named_sets(cls, values: list[str]) -> list[str]:
        for value in values:
            if value not in INPUT_SETS:
                raise ValueError(f"unknown input set {value!r}; valid: {', '.join(INPUT_SETS)}")
        return values

    def combinations(self) -> list[dict[str, str]]:
        return [
            {"folds": f, "target": t, "selection": s, "inputs": i}
            for s in self.selection
            for t in self.target
            for i in self.inputs
            for f in self.folds
        ]


class Restriction(_Strict):
    """How the variants of one selection kind are cut (the study fields of the same name;
    they update the base's ``max_train_samples`` and replace its ``max_test_samples``)."""

    max_train_samples: dict[str, int] = Field(default_factory=dict)
    max_test_samples: int | None = Field(None, ge=1)


#: the paper's grid of STUDY.md section 5: 24 variants, and the 12-feature targets with
#: the paper's selection (8 more)
DEFAULT_GRID: tuple[GridBlock, ...] = (
    GridBlock(
        folds=["contiguous", "shuffled"],
        target=["forward_delta", "backward_delta", "next_state"],
        selection=["averaged_trials", "all"],
        inputs=["paper", "no_integrated_angles"],
    ),
    GridBlock(
        folds=["contiguous", "shuffled"],
        target=["next_all", "delta_all"],
        selection=["averaged_trials"],
        inputs=["paper", "no_integrated_angles"],
    ),
)
#: what keeps the all-samples variants of the PeARL grid within 45 minutes on 2 cores
#: (unit costs measured in docs/sensitivity.md): GPR's marginal-likelihood fit grows as
#: n^3 and SVR/GPR/KNN predictions as n_train x n_test; KNN and XGBoost train on every
#: sample of the fold
DEFAULT_RESTRICTIONS: dict[str, Restriction] = {
    "all": Restriction(
        max_train_samples={"gpr": 250, "svr": 500, "lwpr": 500, "mlp": 500},
        max_test_samples=1000,
    )
}


class SensitivityConfig(_Strict):
    """A base study and the grid of evaluation choices around it (``docs/sensitivity.md``)."""

    base: StudyConfig = Field(default_factory=lambda: build_config({}))
    grid: list[GridBlock] = Field(default_factory=lambda: list(DEFAULT_GRID), min_length=1)
    restrictions: dict[SelectionKind, Restriction] = Field(
        default_factory=lambda: dict(DEFAULT_RESTRICTIONS)
    )


def build_sensitivity_config(
    raw: Mapping[str, Any] | None = None,
    base_overrides: Mapping[str, Any] | None = None,
    *,
    source: str = "sensitivity config",
) -> SensitivityConfig:
    """A validated config from plain values; ``base`` is a study config (preset filling in
    what it leaves out) and ``base_overrides`` win over it (command-line flags)."""
    raw = dict(raw or {})
    base_raw = raw.pop("base", None) or {}
    if not isinstance(base_raw, Mapping):
        raise ConfigError(f"{source}: field 'base' must be a mapping (a study config)")
    base = build_config({**base_raw, **(base_overrides or {})}, source=f"{source}, field 'base'")
    try:
        return SensitivityConfig(base=base, **raw)
    except ValidationError as exc:
        raise ConfigError(f"{source}: " + "; ".join(_describe(exc))) from None


def load_sensitivity_config(
    path: str | Path, base_overrides: Mapping[str, Any] | None = None
) -> SensitivityConfig:
    """Read a YAML or TOML sensitivity config (fields ``base``, ``grid``, ``restrictions``)."""
    return build_sensitivity_config(
        read_config_file(path), base_overrides, source=f"config file {path}"
    )


def _describe(exc: ValidationError) -> list[str]:
    messages = []
    for error in exc.errors():
        field = ".".join(str(part) for part in error["loc"]) or "config"
        if error["type"] == "extra_forbidden":
            messages.append(
                f"field {field!r} is not a sensitivity config field; valid: base, grid, "
                "restrictions (and in a grid block: folds, target, selection, inputs; in a "
                "restriction: max_train_samples, max_test_samples)"
            )
        else:
            reason = error["msg"].removeprefix("Value error, ")
            messages.append(f"field {field!r}: {reason} (got {error.get('input')!r})")
    return messages


# ---- variants -------------------------------------------------------------------------


@dataclass(frozen=True)
class Variant:
    """One study of the grid."""

    name: str
    choices: dict[str, str]
    config: StudyConfig
    default: bool

    @property
    def directory(self) -> Path:
        return self.config.output_dir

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


def base_choices(base: StudyConfig) -> dict[str, str]:
    return {
        "folds": base.folds,
        "target": base.target,
        "selection": base.selection.kind,
        "inputs": _inputs_name(base.inputs),
    }


def variant_name(choices: Mapping[str, str]) -> str:
    return "-".join(choices[axis] for axis in AXES)


def variant_config(
    config: SensitivityConfig, choices: Mapping[str, str], out: Path | None
) -> StudyConfig:
    """The base study with these choices, its selection's restriction and ``out``."""
    base = config.base
    values = base.model_dump()
    values["folds"] = choices["folds"]
    values["target"] = choices["target"]
    if choices["inputs"] != _inputs_name(base.inputs):
        values["inputs"] = choices["inputs"]
    values["selection"] = {**values["selection"], "kind": choices["selection"]}
    restriction = config.restrictions.get(choices["selection"])
    if restriction is not None:
        values["max_train_samples"] = {**base.max_train_samples, **restriction.max_train_samples}
        if restriction.max_test_samples is not None:
            values["max_test_samples"] = restriction.max_test_samples
    if out is not None:
        values["out"] = out
        values["unit_store"] = base.unit_store_dir
    try:
        return StudyConfig(**values)
    except ValidationError as exc:
        raise ConfigError(
            f"variant {variant_name(choices)}: " + "; ".join(_describe(exc))
        ) from None


def variants(config: SensitivityConfig) -> list[Variant]:
    """The default variant (the base, in ``out``) first, then every other combination of
    the grid once, in grid order (each in ``out/sensitivity/<name>``)."""
    default_choices = base_choices(config.base)
    root = config.base.output_dir / files.SENSITIVITY_DIR
    result = [
        Variant(
            variant_name(default_choices),
            default_choices,
            variant_config(config, default_choices, None),
            True,
        )
    ]
    seen = {result[0].name}
    for block in config.grid:
        for choices in block.combinations():
            name = variant_name(choices)
            if name in seen:
                continue
            seen.add(name)
            result.append(
                Variant(name, choices, variant_config(config, choices, root / name), False)
            )
    return result


# ---- running --------------------------------------------------------------------------


class CachedSource:
    """A dataset whose tasks are loaded once for all variants."""

    def __init__(self, source: DatasetSource) -> None:
        self.source = source
        self.name = source.name
        self._load = cache(source.load_task)

    def participants(self) -> tuple[int, ...]:
        return self.source.participants()

    def tasks(self) -> tuple[str, ...]:
        return self.source.tasks()

    def load_task(self, participant: int, task: str) -> pd.DataFrame:
        return self._load(participant, task)

    def provenance(self) -> dict[str, Any]:
        return self.source.provenance()


def _dataset(base: StudyConfig) -> DatasetSource:
    if base.dataset.name not in dataset_names():
        raise ConfigError(
            f"field 'base.dataset.name': unknown dataset {base.dataset.name!r}; "
            f"valid: {', '.join(dataset_names())}"
        )
    return get_dataset(base.dataset.name, **base.dataset.params)


@dataclass(frozen=True)
class SensitivityOutcome:
    """What a finished sensitivity run produced (also on disk, see the module docstring)."""

    table: pd.DataFrame
    summary: pd.DataFrame
    effects: pd.DataFrame
    closest: list[str]
    record: dict[str, Any]
    out: Path


def run_sensitivity(
    config: SensitivityConfig,
    *,
    dataset: DatasetSource | None = None,
    registry: ModelRegistry | None = None,
    console: Console | None = None,
    show_progress: bool = True,
) -> SensitivityOutcome:
    """Run every variant (finishing what a previous run left), then write the tables."""
    started = time.perf_counter()
    console = console if console is not None else Console(stderr=True)
    grid = variants(config)
    out = config.base.output_dir
    folder = out / files.SENSITIVITY_DIR
    folder.mkdir(parents=True, exist_ok=True)
    for name in DERIVED_FILES:
        (folder / name).unlink(missing_ok=True)
    source = CachedSource(dataset if dataset is not None else _dataset(config.base))

    rows, cells, outputs, correlations, records = [], [], [], [], []
    shift_by_selection: dict[str, pd.DataFrame] = {}
    for number, variant in enumerate(grid, start=1):
        console.print(
            f"variant {number}/{len(grid)}: {variant.name}"
            + (" (default)" if variant.default else ""),
            highlight=False,
            markup=False,
        )
        outcome = run_study(
            variant.config,
            dataset=source,
            registry=registry,
            console=console,
            show_progress=show_progress,
        )
        results = outcome.results
        scored = VariantResults(
            variant.name, variant.choices, variant.restricted(), variant.default, results
        )
        rows.append(score_variant(scored))
        tag = {"variant": variant.name}
        cells.append(output_cells(results).assign(**tag))
        outputs.append(output_summary(results).assign(**tag))
        # one selection per kind in a grid (the base's parameters, another kind)
        kind = variant.config.selection.kind
        if kind not in shift_by_selection:
            shift_by_selection[kind] = _shift(
                source, variant.config, participants(results), tasks(results)
            )
        pairs = pair_shift(shift_by_selection[kind], variant.config.input_columns)
        correlations.append(shift_transfer_correlation(pairs, results).assign(**tag))
        records.append(
            {
                "name": variant.name,
                "default": variant.default,
                "choices": variant.choices,
                "restricted": variant.restricted(),
                "label": variant.config.label(),
                "directory": str(variant.directory),
                "units": outcome.summary["units"],
                "wall_seconds": outcome.summary["wall_seconds"],
            }
        )

    table = pd.concat(rows, ignore_index=True)
    summary = variant_summary(table)
    effects = axis_effects(table)
    closest = closest_text(summary)
    shift = pd.concat(
        [frame.assign(selection=key) for key, frame in shift_by_selection.items()],
        ignore_index=True,
    )
    units = {kind: sum(r["units"][kind] for r in records) for kind in ("computed", "reused")}
    record = {
        "config": config.model_dump(mode="json"),
        "variants": records,
        "closest": closest,
        "units": units,
        "wall_seconds": time.perf_counter() - started,
    }
    _write(folder, "parquet", files.TABLE_FILE, table)
    _write(folder, "csv", files.TABLE_CSV, table)
    _write(folder, "csv", files.VARIANTS_CSV, summary)
    _write(folder, "csv", files.EFFECTS_CSV, effects)
    _write(folder, "parquet", files.OUTPUT_CELLS_FILE, pd.concat(cells, ignore_index=True))
    _write(folder, "csv", files.OUTPUT_SUMMARY_CSV, pd.concat(outputs, ignore_index=True))
    _write(folder, "parquet", files.SHIFT_FILE, shift)
    _write(folder, "csv", files.SHIFT_CSV, shift)
    _write(folder, "csv", files.CORRELATION_CSV, pd.concat(correlations, ignore_index=True))
    # last: its presence means the sensitivity run is complete
    write_atomic(folder / files.RECORD_FILE, json.dumps(record, indent=2).encode("utf-8"))
    return SensitivityOutcome(table, summary, effects, closest, record, out)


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


def _write(folder: Path, kind: str, name: str, frame: pd.DataFrame) -> None:
    if kind == "parquet":
        replace_atomically(folder / name, lambda path: frame.to_parquet(path, index=False))
    else:
        replace_atomically(folder / name, lambda path: frame.to_csv(path, index=False))
