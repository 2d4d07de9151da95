"""How the report names an algorithm: its display name (``XGBoost``, not ``xgboost``),
the paper's spelling, from the model registry; one place for it."""

from __future__ import annotations

from exogen.models.registry import display_name


def label(algorithm: str) -> str:
    """The display name of an algorithm (a name the registry does not know, as it is)."""
    return display_name(algorithm)
