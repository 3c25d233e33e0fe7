"""The BEV model: one module per subsystem, each a set of graph nodes."""
from __future__ import annotations

from functools import lru_cache

from ..node import Node, collect
from . import cg, cost, dynamics, frame_rail, inputs, layout, mass, performance, profit, suspension

MODULES = (inputs, mass, frame_rail, cg, cost, suspension, layout, dynamics, performance, profit)


@lru_cache(maxsize=1)
def _nodes() -> tuple[Node, ...]:
    return tuple(collect(*MODULES))


def all_nodes() -> list[Node]:
    """Every node definition (all profiles' variants) of the BEV model."""
    return list(_nodes())
