"""Every model parameter of a study config checked against what its estimator accepts,
before anything is fitted.

scikit-learn estimators declare the valid values of each parameter in
``_parameter_constraints`` but check them only when ``fit`` starts: in a study that is
minutes into the run, inside a worker, and the error is a traceback that names no config
field. exogen's own estimators declare theirs the same way, and the registry declares
them for a library that does not (``ModelSpec.constraints``, XGBoost). Here each value a
config gives (``algorithms.<name>.<param>``) and each tuning candidate
(``tuning.grids.<name>.<param>``) is checked with scikit-learn's own validator, and a
value outside is a ``ConfigError`` naming the field, what is valid and what was given.

Python counts ``True`` as the integer 1, and so does scikit-learn's validator: here a
boolean is accepted only by a parameter that declares booleans valid (``n_neighbors:
true`` is an error, not one neighbour).

Some values are valid alone but not for the data: a nearest-neighbour model averages
``n_neighbors`` training samples, so a training set of fewer fails in ``fit`` (after
every file was loaded, in a worker). ``check_sample_counts`` compares them with the
smallest training set a study or a fit will have, once the samples are built and before
anything is fitted.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from sklearn.utils._param_validation import (
    InvalidParameterError,
    Options,
    make_constraint,
    validate_parameter_constraints,
)

from exogen.errors import ConfigError

#: constraints under which a boolean is a valid value
_BOOLEAN_CONSTRAINTS = ("boolean", "no_validation", bool)


def check_model_params(
    name: str,
    spec: Any,
    estimator: Any,
    given: Mapping[str, Any],
    grid: Mapping[str, Sequence[Any]],
) -> None:
    """Raise a ``ConfigError`` naming the first parameter of ``given`` (the config's
    ``algorithms.<name>``) or candidate of ``grid`` (``tuning.grids.<name>``) that
    ``estimator`` (the built regressor of ``spec``) does not accept."""
    constraints = declared_constraints(spec, estimator)
    caller = type(estimator).__name__
    for param, value in given.items():
        _check_value(f"algorithms.{name}.{param}", constraints.get(param), value, caller)
    for param, values in grid.items():
        for value in values:
            _check_value(f"tuning.grids.{name}.{param}", constraints.get(param), value, caller)


def declared_constraints(spec: Any, estimator: Any) -> Mapping[str, Sequence[Any]]:
    """The estimator's own ``_parameter_constraints``, else those its spec declares for
    it (none at all: nothing is checked before ``fit``)."""
    own = getattr(type(estimator), "_parameter_constraints", None)
    if own is not None:
        return own
    return getattr(spec, "constraints", None) or {}


def _check_value(field: str, constraints: Sequence[Any] | None, value: Any, caller: str) -> None:
    if constraints is None:  # not declared: the estimator checks it when it fits
        return
    valid = describe(constraints)
    takes_booleans = any(
        isinstance(c, str | type) and c in _BOOLEAN_CONSTRAINTS for c in constraints
    )
    if isinstance(value, bool) and not takes_booleans:
        raise ConfigError(f"field {field!r}: must be {valid}, not a boolean (got {value!r})")
    try:
        validate_parameter_constraints({"value": list(constraints)}, {"value": value}, caller)
    except InvalidParameterError:
        raise ConfigError(f"field {field!r}: must be {valid} (got {value!r})") from None


def describe(constraints: Sequence[Any]) -> str:
    """The valid values in words, as scikit-learn spells them ("an int in the range [1,
    inf)"), leaving out the constraints it hides from users; a set of options sorted
    (scikit-learn shows it in the set's order, which changes from run to run)."""
    shown = [_phrase(c) for c in map(make_constraint, constraints) if not c.hidden]
    if len(shown) <= 1:
        return "".join(shown)
    return f"{', '.join(shown[:-1])} or {shown[-1]}"


def _phrase(constraint: Any) -> str:
    if isinstance(constraint, Options):
        return f"one of {', '.join(map(repr, sorted(constraint.options, key=str)))}"
    return str(constraint)


#: parameters whose value counts training samples, in exogen's estimators and
#: scikit-learn's alike (a nearest-neighbour model's k): a fit needs at least that many
SAMPLE_COUNT_PARAMS: tuple[str, ...] = ("n_neighbors",)


def check_sample_counts(
    name: str,
    params: Mapping[str, Any],
    grid: Mapping[str, Sequence[Any]],
    n_samples: int,
    where: str,
) -> None:
    """Raise a ``ConfigError`` naming the first of ``name``'s parameters (``params``: the
    resolved ones, defaults included; ``grid``: the tuning candidates) that counts more
    training samples than the ``n_samples`` of the smallest training set (``where`` says
    which it is)."""
    values = [(f"algorithms.{name}.{p}", p, params.get(p)) for p in SAMPLE_COUNT_PARAMS]
    values += [
        (f"tuning.grids.{name}.{p}", p, value)
        for p in SAMPLE_COUNT_PARAMS
        for value in grid.get(p, ())
    ]
    for field, param, value in values:
        if isinstance(value, int) and not isinstance(value, bool) and value > n_samples:
            raise ConfigError(
                f"field {field!r}: {param}={value} needs at least {value} training samples, "
                f"but {where} has {n_samples}; valid: at most {n_samples} (or more data)"
            )
