"""What every dataset is: it knows its participants and tasks and loads a task as a
canonical frame (``exogen.data.schema``).

A dataset is anything that satisfies ``DatasetSource``; the PeARL recordings are files
fetched with checksums, the synthetic MyoPro is generated from a seed. The study, the
quality report and ``exogen data info`` only ever see this interface. The datasets by
name, built-in and registered, are ``exogen.datasets.REGISTRY`` (the layer that sees every
built-in one's code).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any, Protocol, runtime_checkable

import pandas as pd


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


#: what builds a dataset from a config's ``dataset.params`` (the entries of
#: ``exogen.datasets.REGISTRY``, built-in and registered)
DatasetFactory = Callable[..., DatasetSource]


def changed_inputs(
    source: DatasetSource, old: Mapping[str, Any], new: Mapping[str, Any]
) -> list[str]:
    """What changed between two provenances of a dataset (the one a study folder
    recorded, the one read now), each named ``participant P, task T (file F)`` where the
    dataset says whose a file is (its optional ``file_owners``), else ``file F``; a
    provenance without file checksums (generated data) is compared whole."""
    before, after = old.get("sha256"), new.get("sha256")
    if not isinstance(before, Mapping) or not isinstance(after, Mapping):
        return [] if dict(old) == dict(new) else ["the dataset's provenance"]
    owners = getattr(source, "file_owners", None)
    owned: Mapping[str, tuple[int, str]] = owners() if callable(owners) else {}
    changed = sorted(f for f in {*before, *after} if before.get(f) != after.get(f))
    named = []
    for file in changed:
        status = "" if file in before and file in after else (" new" if file in after else " gone")
        who = owned.get(file)
        text = f"file {file}{status}"
        named.append(f"participant {who[0]}, task {who[1]} ({text})" if who else text)
    return named


class ReadOnce:
    """``source`` reading each task once in this process: several studies of one run
    (a choice's candidates) share the loaded, validated frames. Frames are returned as
    copies, so that a study cannot change another's; every other attribute is the
    source's own (its provenance, its file owners), so keys and messages are unchanged."""

    def __init__(self, source: DatasetSource) -> None:
        self._source = source
        self._frames: dict[tuple[int, str], pd.DataFrame] = {}

    def participants(self) -> tuple[int, ...]:
        return self._source.participants()

    def tasks(self) -> tuple[str, ...]:
        return self._source.tasks()

    def provenance(self) -> dict[str, Any]:
        return self._source.provenance()

    def load_task(self, participant: int, task: str) -> pd.DataFrame:
        key = (participant, task)
        if key not in self._frames:
            self._frames[key] = self._source.load_task(participant, task)
        frame = self._frames[key].copy()
        frame.attrs = dict(self._frames[key].attrs)
        return frame

    def __getattr__(self, name: str) -> Any:
        return getattr(self._source, name)
