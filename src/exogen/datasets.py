"""Datasets by name: the built-in ones (``BUILTIN``) and those a user registers
(``register_dataset``), in one registry (``REGISTRY``, the pattern of ``exogen.registry``),
each opened with what it needs from the layers below: a folder dataset reads Model files
through the preprocessing pipeline, so that ``get_dataset``, ``load_dataset`` and a study's
config open the same folder alike.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from exogen.data import folder, pearl, synthetic
from exogen.data.registry import DatasetFactory, DatasetSource
from exogen.data.schema import TASK
from exogen.errors import ConfigError
from exogen.preprocess.folder_models import folder_dataset
from exogen.registry import Registry

#: the datasets that come with exogen, by name
BUILTIN: dict[str, DatasetFactory] = {
    pearl.NAME: pearl.pearl_dataset,
    synthetic.NAME: synthetic.SyntheticDataset,
    folder.NAME: folder_dataset,
}
#: every dataset by name: the built-in ones and those a user registers
REGISTRY: Registry[DatasetFactory] = Registry("dataset", BUILTIN)


def register_dataset(name: str, factory: DatasetFactory) -> DatasetFactory:
    """Make one's own dataset available under ``name`` to configs (``dataset.name``),
    ``get_dataset``, ``load_dataset`` and studies.

    The factory is called with a config's ``dataset.params`` as keyword arguments and
    returns a ``DatasetSource`` (``exogen.data.registry``): ``participants()``,
    ``tasks()``, ``load_task(participant, task)`` returning a validated canonical frame,
    and ``provenance()``, which must identify the data exactly: it is in every unit key
    (the factory's own code is not; a factory outside exogen counts as running the code of
    every built-in dataset, ``exogen.store.identity``). It lives in this process: a study
    loads its data in the process that runs it.

    Parameters
    ----------
    name : str
        The name a config gives; not a built-in dataset's (registering a name again
        replaces one's own earlier registration).
    factory : callable
        Keyword parameters -> ``DatasetSource`` (a class is one).

    Returns
    -------
    callable
        ``factory``, so that ``register_dataset`` can be applied to a function's definition.

    Examples
    --------
    >>> import exogen
    >>> from exogen.data.synthetic import SyntheticDataset
    >>> def one_participant(seed=0):
    ...     return SyntheticDataset(participants=1, blocks=2, seed=seed)
    >>> _ = exogen.register_dataset("one_participant", one_participant)
    >>> exogen.dataset_names()[-1]
    'one_participant'
    >>> exogen.get_dataset("one_participant", seed=3).participants()
    (1,)
    >>> exogen.register_dataset("synthetic", one_participant)
    Traceback (most recent call last):
    ...
    exogen.errors.ConfigError: dataset name 'synthetic' is a built-in dataset's; choose ...
    >>> exogen.unregister_dataset("one_participant")  # registered for this process only
    >>> "one_participant" in exogen.dataset_names()
    False
    """
    if not callable(factory):
        raise ConfigError(f"dataset {name!r}: the factory {factory!r} is not callable")
    return REGISTRY.register(name, factory)


def unregister_dataset(name: str) -> None:
    """Forget one's own dataset: a config naming it is refused again, with the valid names.
    A built-in dataset's name, or one never registered, changes nothing.

    Parameters
    ----------
    name : str
        The name given to ``register_dataset``.

    Examples
    --------
    >>> import exogen
    >>> from exogen.data.synthetic import SyntheticDataset
    >>> _ = exogen.register_dataset("mine", SyntheticDataset)
    >>> exogen.unregister_dataset("mine")
    >>> exogen.get_dataset("mine")
    Traceback (most recent call last):
    ...
    exogen.errors.ConfigError: field 'dataset.name': unknown dataset 'mine'; valid: ...
    """
    REGISTRY.unregister(name)


def dataset_names() -> tuple[str, ...]:
    """The names a config's ``dataset.name`` may take.

    Examples
    --------
    >>> import exogen
    >>> exogen.dataset_names()[:3]
    ('pearl-myopro-2023', 'synthetic', 'folder')
    """
    return tuple(REGISTRY)


def resolve_dataset(
    name: str, params: Mapping[str, Any] | None = None, *, field: str = "dataset.name"
) -> DatasetSource:
    """The dataset named ``name``, built with ``params``: the one check of a dataset
    name. An unknown name is a ``ConfigError`` naming ``field`` (where the name came from:
    a config field, a CLI flag) and the valid names; bad parameters are a ``ConfigError``
    naming the dataset."""
    if name not in REGISTRY:
        raise ConfigError(
            f"field {field!r}: unknown dataset {name!r}; valid: {', '.join(REGISTRY)}"
        )
    params = dict(params or {})
    try:
        return REGISTRY[name](**params)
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
