"""The one pint registry of bevgraph, value parsing and unit conversion factors.

Units are checked and converted once, at the graph's edges; the node functions see plain
floats and arrays (OpenMDAO style), so no pint arithmetic runs inside the physics.
"""
from __future__ import annotations

import math
from functools import lru_cache
from typing import Iterable

import pint

from .errors import UnitError

def _registry() -> pint.UnitRegistry:
    try:  # pint's own definition cache: start-up 30 ms instead of 180 ms
        return pint.UnitRegistry(autoconvert_offset_to_baseunit=True, cache_folder=":auto:")
    except OSError:  # an unwritable cache folder only costs time
        return pint.UnitRegistry(autoconvert_offset_to_baseunit=True)


ureg = _registry()
Quantity = ureg.Quantity

_DISPLAY: list[tuple[str, str]] = [("**2", "²"), ("**3", "³"), ("**4", "⁴"), ("*", "·")]


def define_units(definitions: Iterable[tuple[str, str | None]]) -> None:
    """Add a model package's own units to the registry: ``(pint definition, display symbol)``
    pairs, e.g. ``("EUR = [currency] = euro", "€")``. Defining the same unit again is a no-op."""
    for definition, symbol in definitions:
        name = definition.split("=", 1)[0].strip()
        if name not in ureg:
            ureg.define(definition)
        if symbol is not None and (name, symbol) not in _DISPLAY:
            _DISPLAY.append((name, symbol))
            fmt_unit.cache_clear()


@lru_cache(maxsize=None)
def parse_unit(text: str) -> pint.Unit:
    """A pint unit from text; '' and '1' are dimensionless."""
    if text in ("", "1", "-", "dimensionless"):
        return ureg.dimensionless
    try:
        return ureg.Unit(text)
    except (pint.errors.UndefinedUnitError, pint.errors.DefinitionSyntaxError, AttributeError,
            ValueError, TypeError, AssertionError):
        raise UnitError(f"unknown unit {text!r}") from None


@lru_cache(maxsize=None)
def conversion_factor(from_unit: str, to_unit: str) -> float:
    """Multiplier taking a magnitude in ``from_unit`` to ``to_unit``; UnitError if incompatible."""
    src, dst = parse_unit(from_unit), parse_unit(to_unit)
    if src.dimensionality != dst.dimensionality:
        raise UnitError(f"cannot convert {fmt_unit(from_unit)} to {fmt_unit(to_unit)} "
                        f"({src.dimensionality} vs {dst.dimensionality})")
    return float(Quantity(1.0, src).to(dst).magnitude)


def same_dimension(a: str, b: str) -> bool:
    return parse_unit(a).dimensionality == parse_unit(b).dimensionality


def parse_quantity(text: str | float | int, unit: str) -> float:
    """Parse ``'40kWh'``, ``'40 kWh'``, ``'40000 Wh'`` or ``2`` into a float in ``unit``.

    A bare number is taken as already in ``unit``. Raises UnitError for a wrong dimension or
    an unreadable value; NaN is refused here, ranges are checked by the caller.
    """
    if isinstance(text, bool):
        raise UnitError(f"expected a number in {fmt_unit(unit)}, got {text!r}")
    if isinstance(text, (int, float)):
        value = float(text)
    else:
        raw = str(text).strip()
        try:
            value = float(raw)
        except ValueError:
            try:
                q = Quantity(raw)
            except Exception:  # pint raises many types for garbage; all mean "unreadable"
                raise UnitError(f"cannot read {raw!r} as a quantity in {fmt_unit(unit)}") from None
            if not isinstance(q, pint.Quantity):
                value = float(q)
            else:
                got = str(q.units)
                if not same_dimension(got, unit):
                    raise UnitError(f"{raw!r} is in {q.units:~P}, which is not convertible to {fmt_unit(unit) or 'a pure number'}")
                value = float(q.to(parse_unit(unit)).magnitude)
    if math.isnan(value):
        raise UnitError("NaN is not a value")
    return value


@lru_cache(maxsize=None)
def fmt_unit(unit: str | None) -> str:
    """Display form of a declared unit string ('' for dimensionless or none)."""
    if unit in (None, "", "1", "-", "dimensionless"):
        return ""
    out = unit
    for a, b in _DISPLAY:
        out = out.replace(a, b)
    return out


def to_si(value: float, unit: str) -> float:
    """Magnitude in SI base units (for cache keys)."""
    u = parse_unit(unit)
    return float(Quantity(value, u).to_base_units().magnitude)
