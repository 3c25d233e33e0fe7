"""CLI commands of the exploration drivers (registered on the main ``bevgraph`` group)."""
from __future__ import annotations

import click


def register(group: click.Group) -> None:
    """Add the exploration commands to ``group``."""
