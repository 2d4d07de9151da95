"""Datasets by name: the built-in ones and those a user registers
(``exogen.data.registry.register_dataset``), each opened with what it needs from the layers
below: a folder dataset reads Model files through the preprocessing pipeline, so that
``get_dataset``, ``load_dataset`` and a study's config open the same folder alike.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from exogen.data import folder, pearl, synthetic
from exogen.data.registry import DATASETS, DatasetFactory, DatasetSource
from exogen.errors import ConfigError
from exogen.preprocess.folder_models import processed_from_model_files


def _folder(path: str) -> folder.FolderDataset:
    """The folder dataset at ``path`` (the ``dataset.params.path`` of a config)."""
    return folder.FolderDataset(path, model_converter=processed_from_model_files)


#: the datasets that come with exogen, by name
BUILTIN: dict[str, DatasetFactory] = {
    pearl.NAME: pearl.pearl_dataset,
    synthetic.NAME: synthetic.SyntheticDataset,
    folder.NAME: _folder,
}


def _factories() -> dict[str, DatasetFactory]:
    return {**BUILTIN, **DATASETS}


def dataset_names() -> tuple[str, ...]:
    """The names a config's ``dataset.name`` may take."""
    return tuple(_factories())


def resolve_dataset(
    name: str, params: Mapping[str, Any] | None = None, *, field: str = "dataset.name"
) -> DatasetSource:
    """The dataset named ``name``, built with ``params``: the one check of a dataset
    name. An unknown name is a ``ConfigError`` naming ``field`` (where the name came from:
    a config field, a CLI flag) and the valid names; bad parameters are a ``ConfigError``
    naming the dataset."""
    factories = _factories()
    if name not in factories:
        raise ConfigError(
            f"field {field!r}: unknown dataset {name!r}; valid: {', '.join(factories)}"
        )
    params = dict(params or {})
    try:
        return factories[name](**params)
    except TypeError as exc:
        raise ConfigError(f"dataset {name!r}: bad parameters {params}: {exc}") from None


def get_dataset(name: str, **params: Any) -> DatasetSource:
    """``resolve_dataset`` with the parameters as keywords and the default field."""
    return resolve_dataset(name, params)


def open_dataset(name_or_path: str | Path, **params: Any) -> DatasetSource:
    """A dataset by name or by folder: an existing directory is read as a folder dataset
    (``exogen.data.folder``, docs/datasets.md), anything else is a name."""
    if Path(name_or_path).is_dir():
        return resolve_dataset("folder", {**params, "path": str(name_or_path)}, field="path")
    return resolve_dataset(str(name_or_path), params, field="name_or_path")


#: the Python API's name for ``open_dataset``
load_dataset = open_dataset
