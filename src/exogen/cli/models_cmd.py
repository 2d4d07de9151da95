"""``exogen models``: the registered regressors and references, their defaults and what is
tuned."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from rich.markup import escape
from rich.table import Table

from exogen.cli.common import console, user_errors


def _format_params(params: Mapping[str, Any], empty: str) -> str:
    return "\n".join(f"{key}={value!r}" for key, value in params.items()) or empty


@user_errors
def models() -> None:
    """List the regressors: defaults (the paper's settings) and tuned parameters.

    Tuned parameters are chosen by inner cross-validation on the home task."""
    from exogen.models.registry import MODELS  # imports xgboost & co.: only when asked

    kinds = [spec.kind for spec in MODELS.values()]
    title = (
        f"{kinds.count('regressor')} regressors and {kinds.count('reference')} references "
        "(what a learned model must beat; run when a study measures skill)"
    )
    table = Table(title=title)
    for column in ("name", "kind", "defaults", "tuned"):
        table.add_column(column, overflow="fold")
    for spec in MODELS.values():
        table.add_row(
            f"{spec.name} ({spec.display_name})\n[dim]{escape(spec.summary)}[/]",
            spec.kind,
            escape(_format_params(spec.defaults, "(library defaults)")),
            escape(_format_params(spec.tune_grid, "-")),
        )
    console.print(table)
