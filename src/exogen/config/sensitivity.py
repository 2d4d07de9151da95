"""The config of ``exogen sensitivity``: a study config plus its ``sensitivity`` block.

A grid file is a study config (every field of ``exogen study``'s, at the top level: the
base study) with a ``sensitivity:`` block holding the ``grid`` of evaluation choices and
the ``restrictions`` per selection kind (``docs/sensitivity.md``). The shape of earlier
versions, the study under ``base:`` and the grid and restrictions at the top level, still
reads, with a one-line note (``SensitivityConfig.notes``).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import Field, ValidationError, field_validator

from exogen.config.files import dataset_path_from, read_config_file
from exogen.config.folds import FOLD_MODES, FoldSplitter
from exogen.config.parts import SelectionKind
from exogen.config.run_options import RunOptions
from exogen.config.study import StudyConfig, Target, build_config, build_run_options
from exogen.data.schema import INPUT_SETS
from exogen.errors import ConfigError
from exogen.strict import Strict, describe_errors, nested_fields

#: a value of a grid axis: a named choice, or a number of steps
Choice = str | int
#: the block of a grid file that is not a study field
BLOCK = "sensitivity"
#: the fields of that block
BLOCK_FIELDS = ("grid", "restrictions")

FoldMode = Literal["contiguous", "shuffled"]
History = Annotated[int, Field(ge=0, strict=True)]
Horizon = Annotated[int, Field(ge=1, strict=True)]


class GridBlock(Strict):
    """The product of these values is part of the grid; ``history`` and ``horizon`` left
    out mean the base's (``base_choices``)."""

    folds: list[FoldMode] = Field(min_length=1)
    target: list[Target] = Field(min_length=1)
    selection: list[SelectionKind] = Field(min_length=1)
    inputs: list[str] = Field(min_length=1)
    history: list[History] | None = Field(None, min_length=1)
    horizon: list[Horizon] | None = Field(None, min_length=1)

    @field_validator("inputs")
    @classmethod
    def _named_sets(cls, values: list[str]) -> list[str]:
        for value in values:
            if value not in INPUT_SETS:
                raise ValueError(f"unknown input set {value!r}; valid: {', '.join(INPUT_SETS)}")
        return values

    def combinations(self, base: Mapping[str, Choice]) -> list[dict[str, Choice]]:
        """Every combination of the block, ``base`` filling in history and horizon."""
        histories = self.history if self.history is not None else [base["history"]]
        horizons = self.horizon if self.horizon is not None else [base["horizon"]]
        return [
            {"folds": f, "target": t, "selection": s, "inputs": i, "history": k, "horizon": h}
            for s in self.selection
            for t in self.target
            for i in self.inputs
            for f in self.folds
            for k in histories
            for h in horizons
        ]


class Restriction(Strict):
    """How the variants of one selection kind are cut (the study fields of the same name;
    they update the base's ``max_train_samples`` and replace its ``max_test_samples``)."""

    max_train_samples: dict[str, int] = Field(default_factory=dict)
    max_test_samples: int | None = Field(None, ge=1)


#: the grid of the choices the paper leaves open (docs/protocol.md): 24 variants, and
#: the 12-feature targets with the paper's selection (8 more)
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
DEFAULT_RESTRICTIONS: dict[SelectionKind, Restriction] = {
    "all": Restriction(
        max_train_samples={"gpr": 250, "svr": 500, "lwpr": 500, "mlp": 500},
        max_test_samples=1000,
    )
}


class SensitivityConfig(Strict):
    """A base study and the grid of evaluation choices around it (``docs/sensitivity.md``)."""

    base: StudyConfig = Field(default_factory=lambda: build_config({}))
    run: RunOptions = Field(default_factory=RunOptions)
    grid: list[GridBlock] = Field(default_factory=lambda: list(DEFAULT_GRID), min_length=1)
    restrictions: dict[SelectionKind, Restriction] = Field(
        default_factory=lambda: dict(DEFAULT_RESTRICTIONS)
    )
    #: what reading the file noted (an earlier shape read as today's), one line each
    notes: tuple[str, ...] = ()


def build_sensitivity_config(
    raw: Mapping[str, Any] | None = None,
    base_overrides: Mapping[str, Any] | None = None,
    *,
    source: str = "sensitivity config",
) -> SensitivityConfig:
    """A validated config from plain values: the study fields (preset filling in what
    they leave out) and the ``sensitivity`` block; ``base_overrides`` win over the study
    fields (command-line flags). The earlier shape (``base:``) reads with a note."""
    study_raw, block, notes = _split_shape(dict(raw or {}), source)
    merged = {**study_raw, **(base_overrides or {})}
    base = build_config(merged, source=source)
    if isinstance(base.folds, FoldSplitter):
        raise ConfigError(
            f"{source}: field 'folds': the grid names its variants by fold mode, and "
            f"{base.folds} has no name among them; valid for a grid's base: "
            f"{', '.join(FOLD_MODES)}"
        )
    run = build_run_options(merged, source=source)
    try:
        return SensitivityConfig(base=base, run=run, notes=notes, **block)
    except ValidationError as exc:
        raise ConfigError(f"{source}: " + "; ".join(_describe(exc))) from None


def _split_shape(
    raw: dict[str, Any], source: str
) -> tuple[dict[str, Any], dict[str, Any], tuple[str, ...]]:
    """(study fields, the sensitivity block, notes) of either shape of a grid file."""
    block = raw.pop(BLOCK, None) or {}
    if not isinstance(block, Mapping):
        raise ConfigError(f"{source}: field {BLOCK!r} must be a mapping (grid, restrictions)")
    block = dict(block)
    unknown = [name for name in block if name not in BLOCK_FIELDS]
    if unknown:
        raise ConfigError(
            f"{source}: field '{BLOCK}.{unknown[0]}' is not a config field; valid: "
            + ", ".join(BLOCK_FIELDS)
        )
    earlier = [name for name in ("base", *BLOCK_FIELDS) if name in raw]
    if not earlier:
        return raw, block, ()
    block |= {name: raw.pop(name) for name in BLOCK_FIELDS if name in raw}
    study = raw.pop("base", None) or {}
    if not isinstance(study, Mapping):
        raise ConfigError(f"{source}: field 'base' must be a mapping (a study config)")
    note = (
        f"{source}: field {earlier[0]!r} is the earlier shape of a grid file, read as today's: "
        f"the study fields at the top level and '{BLOCK}: {{grid, restrictions}}'"
    )
    return {**dict(study), **raw}, block, (note,)


def load_sensitivity_config(
    path: str | Path, base_overrides: Mapping[str, Any] | None = None
) -> SensitivityConfig:
    """Read a YAML or TOML grid file; a relative dataset path is relative to the file.

    Examples
    --------
    >>> import exogen
    >>> config = exogen.load_sensitivity_config("examples/forecast_grid.yaml")
    >>> config.base.preset, len(config.grid), config.notes
    ('forecast', 1, ())
    """
    raw = read_config_file(path)
    if isinstance(raw.get("base"), Mapping):
        raw["base"] = dataset_path_from(raw["base"], Path(path))
    raw = dataset_path_from(raw, Path(path))
    return build_sensitivity_config(raw, base_overrides, source=f"config file {path}")


def _describe(exc: ValidationError) -> list[str]:
    return describe_errors(exc, lambda loc: nested_fields(SensitivityConfig, loc))
