"""Nodes: plain functions plus metadata (Hamilton style), and the graph's inputs.

A computed node is a function whose parameter names are its dependencies. ``@node`` attaches
the metadata and returns the function unchanged, so every physics function stays callable
with plain floats in its tests::

    @node("kg", inputs={"rail_area": "m**2", "vehicle_length": "m"},
          eq="m_fr = 6·A·L·ρ")
    def frame_mass(rail_area, vehicle_length, steel_density): ...

``inputs`` names the unit the function wants for each dependency; the engine converts once
at the edge. A dependency without a declared unit must be dimensionless or unit-less data.
Design variables and parameters are ``Input`` nodes with a unit, default, bounds or choices.
"""
from __future__ import annotations

import inspect
import math
from dataclasses import dataclass, field
from types import ModuleType
from typing import Any, Callable, Iterable

from .errors import InputError, UnitError
from .units import fmt_unit, parse_quantity, parse_unit


@dataclass(eq=False)
class Node:
    """One quantity of the graph: computed (``func``) or an input (``func is None``)."""

    name: str
    unit: str | None                      # None: unit-less data (tables, traces, flags, text)
    description: str = ""
    equation: str = ""
    func: Callable | None = None
    deps: tuple[str, ...] = ()
    input_units: dict[str, str] = field(default_factory=dict)
    profile: str | None = None            # None: the same in every profile
    aliases: tuple[str, ...] = ()
    expensive: bool = False
    version: str = "1"
    tags: tuple[str, ...] = ()
    group: str = ""                       # the subsystem (module) that defines it
    # inputs only
    default: Any = None
    choices: tuple[str, ...] | None = None
    bounds: tuple[float | None, float | None] = (None, None)
    parser: Callable[[Any], Any] | None = None   # custom parser for data-valued inputs

    @property
    def is_input(self) -> bool:
        return self.func is None

    @property
    def kind(self) -> str:
        if self.is_input:
            return "choice" if (self.choices or self.parser) else "input"
        return "expensive" if self.expensive else "computed"

    @property
    def variant(self) -> str:
        """Which implementation this is, e.g. ``rail_max_moment_faithful [legacy]``."""
        if self.func is None:
            return "input"
        label = self.func.__name__
        return f"{label} [{self.profile}]" if self.profile else label

    def parse(self, raw: Any) -> Any:
        """Validate and convert a user value (text, number) to this input's stored value."""
        if self.parser is not None:
            return self.parser(raw)
        if self.choices is not None:
            text = str(raw).strip()
            for choice in self.choices:
                if text.lower() == choice.lower():
                    return choice
            raise InputError(f"{self.name}: {text!r} is not one of {', '.join(self.choices)}")
        if self.unit is None:
            return raw
        if isinstance(raw, bool) and self.unit in ("", "1"):
            return raw
        try:
            value = parse_quantity(raw, self.unit)
        except UnitError as exc:
            raise UnitError(f"{self.name}: {exc}") from None
        return self.check_range(value)

    def check_range(self, value: float) -> float:
        if not math.isfinite(value):
            raise InputError(f"{self.name}: {value} is not a finite value")
        lo, hi = self.bounds
        unit = fmt_unit(self.unit)
        if (lo is not None and value < lo) or (hi is not None and value > hi):
            rng = f"{'-inf' if lo is None else f'{lo:g}'} .. {'inf' if hi is None else f'{hi:g}'} {unit}".rstrip()
            raise InputError(f"{self.name}: {value:g} {unit} is out of range ({rng})".replace("  ", " "))
        return value


def node(unit: str | None = None, *, name: str | None = None, inputs: dict[str, str] | None = None,
         eq: str = "", desc: str | None = None, profile: str | None = None,
         aliases: Iterable[str] = (), expensive: bool = False, version: str = "1",
         tags: Iterable[str] = ()) -> Callable[[Callable], Callable]:
    """Mark a function as a graph node; see the module docstring."""

    def wrap(fn: Callable) -> Callable:
        deps = tuple(inspect.signature(fn).parameters)
        declared = dict(inputs or {})
        unknown = set(declared) - set(deps)
        if unknown:
            raise TypeError(f"{fn.__name__}: units declared for non-parameters {sorted(unknown)}")
        for u in [unit, *declared.values()]:
            if u is not None:
                parse_unit(u)  # fail at import on a typo, not at run time
        doc = inspect.getdoc(fn) or ""
        fn.bevgraph_node = Node(
            name=name or fn.__name__, unit=unit, description=desc or doc.split("\n\n")[0].replace("\n", " "),
            equation=eq, func=fn, deps=deps, input_units=declared, profile=profile,
            aliases=tuple(aliases), expensive=expensive, version=version, tags=tuple(tags))
        return fn

    return wrap


def Input(name: str, unit: str | None, default: Any = None, desc: str = "", *,
          aliases: Iterable[str] = (), choices: Iterable[str] | None = None,
          bounds: tuple[float | None, float | None] = (None, None), tags: Iterable[str] = (),
          parser: Callable[[Any], Any] | None = None, profile: str | None = None) -> Node:
    """Declare a design variable or parameter (its value comes from a model file or --set)."""
    n = Node(name=name, unit=unit, description=desc, aliases=tuple(aliases),
             choices=tuple(choices) if choices is not None else None, bounds=bounds,
             tags=tuple(tags), parser=parser, profile=profile)
    n.default = None if default is None else n.parse(default)
    return n


def collect(*modules: ModuleType) -> list[Node]:
    """Every node a module defines: decorated functions and its ``INPUTS`` list."""
    found: list[Node] = []
    for mod in modules:
        group = mod.__name__.rsplit(".", 1)[-1]
        mine = list(getattr(mod, "INPUTS", ()))
        for obj in vars(mod).values():
            meta = getattr(obj, "bevgraph_node", None)
            if isinstance(meta, Node) and getattr(obj, "__module__", None) == mod.__name__:
                mine.append(meta)
        for n in mine:
            n.group = group
        found.extend(mine)
    return found
