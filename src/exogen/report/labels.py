"""How the report names an algorithm: the paper's spelling where it has one (``XGBoost``,
not ``xgboost``), so that our tables and figures read like the paper's."""

from __future__ import annotations

from exogen.analysis.published import paper_name


def label(algorithm: str) -> str:
    """The paper's spelling of an algorithm where it has one, else the registry name."""
    return paper_name(algorithm) or algorithm
