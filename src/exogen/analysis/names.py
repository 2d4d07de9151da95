"""How an algorithm's name is spelled for people, for the analyses' sentences.

``exogen.models.registry.display_name`` is the one answer; it is imported when a sentence
needs it rather than with the analyses, because the registry imports every model's
library (scikit-learn, XGBoost, numba: over a second), and a command that only prints a
finished summary (``exogen study`` rerun on its own folder) names no model.
"""

from __future__ import annotations


def display_name(name: str) -> str:
    """``exogen.models.registry.display_name`` of ``name`` (``xgboost`` -> ``XGBoost``)."""
    from exogen.models.registry import display_name as spelled

    return spelled(name)
