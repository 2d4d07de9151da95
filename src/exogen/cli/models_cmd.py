"""``exogen models``: the registered regressors, their defaults and what is tuned."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from rich.table import Table

from exogen.cli.common import console, user_errors


def _format_params(params: Mapping[str, Any], empty: str) -> str:
    return "\n".join(f"{key}={value!r}" for key, value in params.items()) or empty


@user_errors
def models() -> None:
    """List the regressors: status, defaults (the paper's settings), tuned parameters.

    Tuned parameters are chosen by inner cross-validation on the home task."""
    from exogen.models.registry import MODELS  # imports xgboost & co.: only when asked

    table = Table(title=f"{len(MODELS)} regressors (inputs standardized on training data)")
    for column in ("name", "status", "defaults", "tuned"):
        table.add_column(column, overflow="fold")
    for spec in MODELS.values():
        status = "available" if spec.available else f"pending: {spec.pending_reason}"
        defaults = "(library defaults)" if spec.available else "(not available yet)"
        table.add_row(
            f"{spec.name}\n[dim]{spec.summary}[/]",
            status,
            _format_params(spec.defaults, defaults),
            _format_params(spec.tune_grid, "-"),
        )
    console.print(table)
