"""Datasets by name: each one knows its participants and tasks and loads a task as a
canonical frame (``exogen.data.schema``).

A dataset is anything that satisfies ``DatasetSource``; the PeARL recordings are files
fetched with checksums, the synthetic MyoPro is generated from a seed. The study, the
quality report and ``exogen data info`` only ever see this interface.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

import pandas as pd

from exogen.errors import ConfigError


@runtime_checkable
class DatasetSource(Protocol):
    """What every dataset offers. ``load_task`` returns a canonical, validated frame."""

    name: str

    def participants(self) -> tuple[int, ...]: ...

    def tasks(self) -> tuple[str, ...]: ...

    def load_task(self, participant: int, task: str) -> pd.DataFrame: ...

    def provenance(self) -> dict[str, Any]:
        """What identifies the data exactly (checksums, seed and parameters)."""
        ...


def participant_provenance(source: DatasetSource, participant: int) -> dict[str, Any]:
    """What identifies one participant's data: the dataset's ``participant_provenance``
    (optional: a folder dataset names only that participant's files, so that editing one
    file recomputes only its participant's units), else its whole provenance."""
    own = getattr(source, "participant_provenance", None)
    return own(participant) if callable(own) else source.provenance()


def key_params(source: DatasetSource, params: Mapping[str, Any]) -> dict[str, Any]:
    """The dataset parameters a unit key holds: none for a dataset whose provenance alone
    identifies its data (``identified_by_content``: a folder's checksums, wherever the
    folder is), else all of them."""
    return {} if getattr(source, "identified_by_content", False) else dict(params)


DatasetFactory = Callable[..., DatasetSource]
DATASETS: dict[str, DatasetFactory] = {}


def register_dataset(name: str) -> Callable[[DatasetFactory], DatasetFactory]:
    """Decorator: make a dataset factory available under ``name``."""

    def decorate(factory: DatasetFactory) -> DatasetFactory:
        DATASETS[name] = factory
        return factory

    return decorate


def _load_builtin_datasets() -> None:
    # Importing the modules fills DATASETS; kept here so that the registry has one
    # entry point and no import cycles.
    from exogen.data import folder, pearl, synthetic  # noqa: F401


def dataset_names() -> tuple[str, ...]:
    _load_builtin_datasets()
    return tuple(DATASETS)


def resolve_dataset(
    name: str, params: Mapping[str, Any] | None = None, *, field: str = "dataset.name"
) -> DatasetSource:
    """The dataset registered as ``name``, built with ``params``: the one check of a
    dataset name. An unknown name is a ``ConfigError`` naming ``field`` (where the name
    came from: a config field, a CLI flag) and the valid names; bad parameters are a
    ``ConfigError`` naming the dataset."""
    _load_builtin_datasets()
    if name not in DATASETS:
        raise ConfigError(
            f"field {field!r}: unknown dataset {name!r}; valid: {', '.join(DATASETS)}"
        )
    params = dict(params or {})
    try:
        return DATASETS[name](**params)
    except TypeError as exc:
        raise ConfigError(f"dataset {name!r}: bad parameters {params}: {exc}") from None


def get_dataset(name: str, **params: Any) -> DatasetSource:
    """``resolve_dataset`` with the parameters as keywords and the default field."""
    return resolve_dataset(name, params)


def open_dataset(name_or_path: str | Path, **params: Any) -> DatasetSource:
    """A dataset by name or by folder: an existing directory is read as a folder dataset
    (``exogen.data.folder``, docs/datasets.md), anything else is a registered name."""
    if Path(name_or_path).is_dir():
        return resolve_dataset("folder", {**params, "path": str(name_or_path)}, field="path")
    return resolve_dataset(str(name_or_path), params, field="name_or_path")
