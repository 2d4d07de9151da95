"""How a training set is cut into folds, as a config says it: a fold mode by name, or a
scikit-learn cross-validation splitter.

The names (``FoldMode``) are the study's own protocol (``exogen.evaluation.folds``). A
splitter is any cross-validator of ``sklearn.model_selection`` (``GroupKFold(3)``,
``KFold(4)``, ``TimeSeriesSplit(3)``, ...), given as the object in Python or, in a config
file, as the mapping ``{splitter: sklearn.model_selection.GroupKFold, params: {n_splits:
3}}``. Either becomes a ``FoldSplitter``: the class path, every parameter of its
constructor and the grouping it is given, as plain values. That is how the config's YAML
writes it, how the unit keys describe it (two equal splitters, the same keys) and what the
folds are cut with (the splitter is rebuilt from it, so a key describes exactly what ran).
Only classes of ``sklearn.model_selection`` are accepted: a config file names the class,
importing whatever a file names would run any code, and a study folder's config must read
back as it was written.

A splitter that needs groups (``FoldSplitter.needs_groups``) is given ``FOLD_GROUPS``:
each sample's segment, the (recording, threshold block) it belongs to
(``exogen.samples.Samples.segment``), so that ``GroupKFold`` holds whole threshold blocks
out; the YAML writes it as ``groups: segment``. After ``averaged_trials`` every sample of
a task is in one segment, so no grouping splitter can cut it (refused when the study is
resolved).
"""

from __future__ import annotations

import importlib
import inspect
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Literal, get_args

FoldMode = Literal["contiguous", "shuffled", "whole"]
FOLD_MODES: tuple[str, ...] = get_args(FoldMode)
#: the fold mode that holds nothing out: one model of the whole training set, scored
#: only on the tasks it never saw
WHOLE = "whole"
#: the only module a splitter's class may come from
SPLITTER_MODULE = "sklearn.model_selection"
#: the samples' grouping a splitter receives as ``groups``: the ``Samples`` field of each
#: sample's segment, its (recording, threshold block); the one grouping there is
FOLD_GROUPS = "segment"
GROUPINGS: tuple[str, ...] = (FOLD_GROUPS,)
#: the forms field ``folds`` takes, as every error names them
VALID_FOLDS = (
    f"valid: {', '.join(repr(m) for m in FOLD_MODES)}, a splitter of {SPLITTER_MODULE} "
    "(e.g. GroupKFold(3), KFold(4), TimeSeriesSplit(3)) or, in a config file, its mapping "
    f"{{splitter: {SPLITTER_MODULE}.GroupKFold, params: {{n_splits: 3}}}}"
)
_PLAIN = (bool, int, float, str, type(None))


@dataclass(frozen=True)
class FoldSplitter:
    """A cross-validation splitter of ``sklearn.model_selection`` as plain values: its
    class path, every parameter of its constructor (sorted by name) and the samples'
    grouping it is given (``groups``, a ``Samples`` field). Build one with
    ``parse_folds``; ``make`` rebuilds the splitter."""

    splitter: str
    params: dict[str, Any] = field(default_factory=dict)
    groups: str = FOLD_GROUPS

    def make(self) -> Any:
        """A new splitter of this class with these parameters."""
        return _splitter_class(self.splitter)(**self.params)

    @property
    def n_splits(self) -> int:
        """How many folds it cuts (its ``get_n_splits()``)."""
        return int(self.make().get_n_splits())

    @property
    def needs_groups(self) -> bool:
        """Whether its ``split`` reads groups (scikit-learn's metadata request of it names
        ``groups``: ``GroupKFold``, ``LeaveOneGroupOut``, ...); the others are not given
        any (scikit-learn warns that it ignores them)."""
        return self.make().get_metadata_routing().split.requests.get("groups") is True

    @property
    def draws_at_random(self) -> bool:
        """Whether it draws its folds (a ``random_state`` that is used: ``shuffle`` not
        False), rather than cutting them in the samples' order."""
        return "random_state" in self.params and self.params.get("shuffle", True) is not False

    def __str__(self) -> str:
        args = ", ".join(f"{name}={value!r}" for name, value in self.params.items())
        return f"{self.splitter.rsplit('.', 1)[-1]}({args})"


def fold_count(mode: str | FoldSplitter, n_folds: int) -> int:
    """How many fold models a training set has: ``n_folds``, or one for ``whole``."""
    return 1 if mode == WHOLE else n_folds


def parse_folds(value: Any) -> str | FoldSplitter:
    """Field ``folds`` as given (a fold mode, a splitter object, its mapping) as a fold
    mode or a ``FoldSplitter``; a ``ValueError`` naming the field and the valid forms."""
    if isinstance(value, str):
        if value not in FOLD_MODES:
            raise ValueError(f"field 'folds': unknown fold mode {value!r}; {VALID_FOLDS}")
        return value
    if isinstance(value, FoldSplitter):
        return value
    if isinstance(value, Mapping):
        return _from_mapping(value)
    if isinstance(value, type):
        raise ValueError(
            f"field 'folds': the class {value.__name__} is given, not a splitter; valid: an "
            f"instance, e.g. {value.__name__}(3)"
        )
    if callable(getattr(value, "split", None)) and callable(getattr(value, "get_n_splits", None)):
        return _from_object(value)
    name = getattr(value, "__qualname__", None) or repr(value)
    raise ValueError(f"field 'folds': {name} is not a fold mode or a splitter; {VALID_FOLDS}")


def _from_mapping(value: Mapping[str, Any]) -> FoldSplitter:
    """``{splitter: <class path>, params: {...}}``: the splitter built and read back, so
    that every parameter left out is described by its default."""
    if set(value) - {"splitter", "params", "groups"} or not isinstance(value.get("splitter"), str):
        raise ValueError(
            f"field 'folds': a splitter mapping holds 'splitter' (a class path) and "
            f"optionally 'params' and 'groups', got {dict(value)!r}; {VALID_FOLDS}"
        )
    if value.get("groups", FOLD_GROUPS) not in GROUPINGS:
        raise ValueError(
            f"field 'folds.groups': unknown grouping {value['groups']!r}; valid: "
            f"{', '.join(GROUPINGS)} (each sample's recording and threshold block)"
        )
    path, params = value["splitter"], value.get("params") or {}
    if not isinstance(params, Mapping):
        raise ValueError(f"field 'folds.params': a mapping of parameters, got {params!r}")
    cls = _splitter_class(path)
    try:
        splitter = cls(**params)
    except (TypeError, ValueError) as exc:
        valid = ", ".join(_parameter_names(cls)) or "none"
        raise ValueError(
            f"field 'folds.params': {path} refuses {dict(params)!r} ({exc}); its parameters: "
            f"{valid}"
        ) from None
    return _from_object(splitter, value.get("groups", FOLD_GROUPS))


def _from_object(splitter: Any, groups: str = FOLD_GROUPS) -> FoldSplitter:
    """A splitter object as a ``FoldSplitter``, checked: a class of ``SPLITTER_MODULE``,
    plain parameters, a number of splits known without the data, reproducible folds."""
    cls = type(splitter)
    path = f"{SPLITTER_MODULE}.{cls.__name__}"
    _splitter_class(path, cls)
    params = {name: _parameter(splitter, name) for name in sorted(_parameter_names(cls))}
    odd = [name for name, v in params.items() if not isinstance(v, _PLAIN)]
    if odd:
        raise ValueError(
            f"field 'folds': parameter {odd[0]!r} of {cls.__name__} is {params[odd[0]]!r}; "
            "valid: plain values (numbers, strings, booleans, null) that a config file can "
            "hold and a unit key can describe"
        )
    folds = FoldSplitter(path, params, groups)
    try:
        _ = folds.n_splits
    except (TypeError, ValueError):
        raise ValueError(
            f"field 'folds': {folds} cannot tell how many folds it cuts before it sees the "
            "data, and every training set of a study has the same folds; valid: a splitter "
            "with n_splits, e.g. GroupKFold(3), KFold(4), TimeSeriesSplit(3)"
        ) from None
    if folds.draws_at_random and params["random_state"] is None:
        raise ValueError(
            f"field 'folds': {folds} draws different folds on every run, so a stored unit "
            "could not be reproduced; valid: an integer random_state (e.g. the study's seed)"
        )
    return folds


def _splitter_class(path: str, given: type | None = None) -> type:
    """The class at ``path``, which must be a cross-validator of ``SPLITTER_MODULE``
    (and ``given``, when the object was given)."""
    module_name, _, name = path.rpartition(".")
    found = None
    if module_name == SPLITTER_MODULE:
        found = getattr(importlib.import_module(SPLITTER_MODULE), name, None)
    splits = callable(getattr(found, "split", None)) and hasattr(found, "get_n_splits")
    if not (isinstance(found, type) and splits and (given is None or found is given)):
        what = given.__module__ + "." + given.__qualname__ if given else path
        raise ValueError(
            f"field 'folds': {what} is not a cross-validation splitter of "
            f"{SPLITTER_MODULE}; {VALID_FOLDS}"
        )
    return found


def _parameter_names(cls: type) -> list[str]:
    """The named parameters of the class's constructor (what its ``repr`` shows)."""
    kinds = (inspect.Parameter.VAR_POSITIONAL, inspect.Parameter.VAR_KEYWORD)
    signature = inspect.signature(cls.__init__)  # type: ignore[misc]
    return [
        p.name for p in signature.parameters.values() if p.name != "self" and p.kind not in kinds
    ]


def _parameter(splitter: Any, name: str) -> Any:
    """A constructor parameter's value, read as scikit-learn's own ``repr`` of a splitter
    reads it: the attribute of that name, or the entry of the arguments a repeated
    splitter (``RepeatedKFold``) passes on to the splitter it repeats."""
    if hasattr(splitter, name):
        return getattr(splitter, name)
    return getattr(splitter, "cvargs", {}).get(name)
