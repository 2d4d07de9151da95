"""The commands of the ``exogen`` app by full name, for the tests that check every one."""

from __future__ import annotations

from typing import Any

import typer


def leaf_commands(group: Any, prefix: str = "exogen") -> dict[str, Any]:
    """Every command under ``group`` by its full name (typer ships its own click)."""
    if not hasattr(group, "list_commands"):
        return {prefix: group}
    context = typer.Context(group)
    found: dict[str, Any] = {}
    for name in group.list_commands(context):
        sub = group.get_command(context, name)
        assert sub is not None
        found |= leaf_commands(sub, f"{prefix} {name}")
    return found
