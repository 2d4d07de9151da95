"""Datasets by name: the built-in ones and those a user registers
(``exogen.data.registry.register_dataset``), each opened with what it needs from the layers
below: a folder dataset reads Model files through the preprocessing pipeline, so that
``get_dataset``, ``load_dataset`` and a study's config open the same folder alike.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from exogen.data import folder, pearl, synthetic
from exogen.data.registry import DATASETS, DatasetFactory, DatasetSource
from exogen.data.schema import TASK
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
    (``exogen.data.folder``, docs/datasets.md), anything else is a name."""
    if Path(name_or_path).is_dir():
        return resolve_dataset("folder", {**params, "path": str(name_or_path)}, field="path")
    return resolve_dataset(str(name_or_path), params, field="name_or_path")


class Dataset:
    """A dataset opened for a notebook: every method of its ``DatasetSource``
    (``participants``, ``tasks``, ``load_task``, ``provenance``, ...), and ``frame``, the
    whole dataset (or a part) as one tidy frame.

    Examples
    --------
    >>> import exogen
    >>> data = exogen.load_dataset("synthetic", participants=1)
    >>> data.name, data.tasks()[:2], type(data.source).__name__
    ('synthetic', ('H', 'V'), 'SyntheticDataset')
    """

    def __init__(self, source: DatasetSource):
        self.source = source
        self.name = source.name

    def __getattr__(self, name: str) -> Any:
        """The source's own attributes (``participant_provenance``, ``identified_by_content``,
        a folder's ``root``, ...)."""
        if name == "source":  # not yet set (unpickling)
            raise AttributeError(name)
        return getattr(self.source, name)

    def __repr__(self) -> str:
        return f"Dataset({self.source!r})"

    def participants(self) -> tuple[int, ...]:
        return self.source.participants()

    def tasks(self) -> tuple[str, ...]:
        return self.source.tasks()

    def load_task(self, participant: int, task: str) -> pd.DataFrame:
        return self.source.load_task(participant, task)

    def provenance(self) -> dict[str, Any]:
        return self.source.provenance()

    def frame(
        self,
        participants: Sequence[int] | None = None,
        tasks: Sequence[str] | None = None,
    ) -> pd.DataFrame:
        """The canonical frames of ``participants`` x ``tasks`` (default: all), one below
        the other, participant by participant: one row per recorded row, with its
        ``participant`` and ``task`` columns (``row`` counts within its task).

        Examples
        --------
        >>> import exogen
        >>> data = exogen.load_dataset("synthetic", participants=2, blocks=2)
        >>> frame = data.frame()
        >>> frame.groupby(["participant", "task"], observed=True).size().head(3).tolist()
        [392, 392, 392]
        >>> len(frame) == sum(len(data.load_task(p, t)) for p in (1, 2) for t in data.tasks())
        True
        """
        chosen_p = tuple(participants) if participants is not None else self.participants()
        chosen_t = tuple(tasks) if tasks is not None else self.tasks()
        for value, valid, field in (
            (chosen_p, self.participants(), "participants"),
            (chosen_t, self.tasks(), "tasks"),
        ):
            unknown = [v for v in value if v not in valid]
            if unknown or not value:
                raise ConfigError(
                    f"field {field!r}: {unknown or 'none'} not in dataset {self.name!r}; "
                    f"valid: {', '.join(map(str, valid))}"
                )
        parts = [self.load_task(p, t) for p in chosen_p for t in chosen_t]
        frame = pd.concat(parts, ignore_index=True)
        frame[TASK] = pd.Categorical(frame[TASK].astype(str), categories=list(self.tasks()))
        frame.attrs = {"source": f"dataset {self.name}"}
        return frame


def load_dataset(name_or_path: str | Path, **params: Any) -> Dataset:
    """A dataset by name or by folder (as ``open_dataset``), with ``frame``.

    Parameters
    ----------
    name_or_path : str or Path
        One of ``dataset_names()``, or a folder of recordings (``docs/datasets.md``).
    **params
        The dataset factory's parameters.

    Examples
    --------
    >>> import exogen
    >>> data = exogen.load_dataset("synthetic", participants=2)
    >>> data.participants()
    (1, 2)
    >>> data.frame(tasks=["H"])["participant"].unique().tolist()
    [1, 2]
    """
    return Dataset(open_dataset(name_or_path, **params))
