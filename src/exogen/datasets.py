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
    """The names a config's ``dataset.name`` may take.

    Examples
    --------
    >>> import exogen
    >>> exogen.dataset_names()[:3]
    ('pearl-myopro-2023', 'synthetic', 'folder')
    """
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
    """The dataset named ``name``, built with the keyword parameters of its factory.

    Parameters
    ----------
    name : str
        One of ``dataset_names()``.
    **params
        The factory's parameters (``docs/synthetic.md``, ``docs/datasets.md``).

    Returns
    -------
    DatasetSource
        ``participants()``, ``tasks()``, ``load_task(participant, task)`` (a validated
        canonical frame) and ``provenance()``.

    Examples
    --------
    >>> import exogen
    >>> source = exogen.get_dataset("synthetic", participants=1, blocks=2)
    >>> source.participants(), source.tasks()
    ((1,), ('H', 'V', 'LR', 'RL', 'E', 'P'))
    >>> len(source.load_task(1, "H"))
    392
    """
    return resolve_dataset(name, params)


def open_dataset(name_or_path: str | Path, **params: Any) -> DatasetSource:
    """A dataset by name or by folder: an existing directory is read as a folder dataset
    (``exogen.data.folder``, docs/datasets.md), anything else is a name.

    Examples
    --------
    >>> import exogen
    >>> exogen.load_dataset("synthetic", participants=2).participants()
    (1, 2)
    """
    if Path(name_or_path).is_dir():
        return resolve_dataset("folder", {**params, "path": str(name_or_path)}, field="path")
    return resolve_dataset(str(name_or_path), params, field="name_or_path")


#: the Python API's name for ``open_dataset``
load_dataset = open_dataset
