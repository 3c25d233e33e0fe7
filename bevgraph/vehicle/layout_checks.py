"""Side-view layout requirements of the problem statement (corrected profile).

The legacy study never computed these (legacy-static-lateral.md §13). The ramp angles use the
tyre-tangent construction: a ramp touching the tyre and the lowest body point (the ground
clearance line) at the bumper or at mid-wheelbase.
"""
from __future__ import annotations

import math

from ..engine.node import node, requires


def ramp_angle(run: float, clearance: float, tyre_radius: float) -> float:
    """Angle [deg] of a ramp through a body point ``run`` [m] ahead of the wheel centre at
    height ``clearance`` [m], tangent to the tyre of ``tyre_radius`` [m] standing on the ground."""
    d = math.hypot(run, tyre_radius - clearance)
    if d <= tyre_radius:  # the body point is inside the tyre's reach: any ramp touches the tyre first
        return 90.0
    return math.degrees(math.asin(tyre_radius / d) - math.atan2(tyre_radius - clearance, run))


_GEOMETRY = {"ground_clearance": "m", "tyre_diameter": "m"}


@node("deg", profile="corrected", inputs={**_GEOMETRY, "front_overhang": "m"}, eq="tyre-tangent ramp to the front overhang at H156")
def approach_angle(front_overhang, ground_clearance, tyre_diameter):
    """Approach angle."""
    return ramp_angle(front_overhang, ground_clearance, tyre_diameter / 2)


@node("deg", profile="corrected", inputs={**_GEOMETRY, "rear_overhang": "m"}, eq="tyre-tangent ramp to the rear overhang at H156")
def departure_angle(rear_overhang, ground_clearance, tyre_diameter):
    """Departure angle."""
    return ramp_angle(rear_overhang, ground_clearance, tyre_diameter / 2)


@node("deg", profile="corrected", inputs={**_GEOMETRY, "wheelbase": "m"}, eq="2 × tyre-tangent ramp to mid-wheelbase at H156")
def breakover_angle(wheelbase, ground_clearance, tyre_diameter):
    """Ramp breakover angle."""
    return 2 * ramp_angle(wheelbase / 2, ground_clearance, tyre_diameter / 2)


@node("deg", profile="corrected", inputs={"approach_angle": "deg", "min_ramp_angle": "deg"},
      eq="α_approach − α_min",
      requirement=requires("approach_angle_ok", ">= 0", "Approach angle at least 12°."))
def approach_angle_margin(approach_angle, min_ramp_angle):
    """How far the approach angle exceeds its 12° minimum."""
    return approach_angle - min_ramp_angle


@node("deg", profile="corrected", inputs={"departure_angle": "deg", "min_ramp_angle": "deg"},
      eq="α_departure − α_min",
      requirement=requires("departure_angle_ok", ">= 0", "Departure angle at least 12°."))
def departure_angle_margin(departure_angle, min_ramp_angle):
    """How far the departure angle exceeds its 12° minimum."""
    return departure_angle - min_ramp_angle


@node("deg", profile="corrected", inputs={"breakover_angle": "deg", "min_breakover_angle": "deg"},
      eq="α_breakover − α_breakover,min",
      requirement=requires("breakover_angle_ok", ">= 0", "Ramp breakover angle at least 10°."))
def breakover_angle_margin(breakover_angle, min_breakover_angle):
    """How far the ramp breakover angle exceeds its 10° minimum."""
    return breakover_angle - min_breakover_angle


@node("mm", profile="corrected", inputs={"ground_clearance": "mm", "min_ground_clearance": "mm"},
      eq="H156 − H156_min",
      requirement=requires("ground_clearance_ok", ">= 0", "Ground clearance at least 130 mm fully laden."))
def ground_clearance_margin(ground_clearance, min_ground_clearance):
    """Ground clearance to spare. The whole model is the laden car (its mass carries the four
    occupants and the cargo, i.e. GVWR), so H156 is read as the laden ride height."""
    return ground_clearance - min_ground_clearance


@node("mm", profile="corrected", inputs={"wheelbase": "mm", "required_wheelbase": "mm"},
      eq="0.5 mm − |L101 − L101_req|",
      requirement=requires("wheelbase_ok", ">= 0", "Wheelbase as the problem fixes it."))
def wheelbase_margin(wheelbase, required_wheelbase):
    """How close the wheelbase is to the fixed 2700 mm (positive within half a millimetre)."""
    return 0.5 - abs(wheelbase - required_wheelbase)


@node("", profile="corrected", inputs={"cargo_mass": "kg", "required_cargo_mass": "kg",
      "cargo_space": "m**3", "cargo_volume": "m**3"}, eq="min(m_c / m_c,req, V_space / V_req) − 1",
      requirement=requires("cargo_ok", ">= 0", "Carries 28 kg and 0.30 m³ of cargo."))
def cargo_margin(cargo_mass, required_cargo_mass, cargo_space, cargo_volume):
    """Relative cargo capacity to spare (mass and volume, the tighter one)."""
    return min(cargo_mass / required_cargo_mass, cargo_space / cargo_volume) - 1.0


@node("mm", profile="corrected",
      inputs={"vehicle_length": "mm", "front_overhang": "mm", "wheelbase": "mm", "rear_overhang": "mm"},
      eq="1 mm − |L104 + L101 + L105 − L108|",
      requirement=requires("layout_length_ok", ">= 0", "The side-view layout is consistent: the beam's rear overhang is the one the departure angle uses."))
def layout_length_margin(vehicle_length, front_overhang, wheelbase, rear_overhang):
    """How well the overhangs and wheelbase add up to the overall length (positive within 1 mm)."""
    return 1.0 - abs(front_overhang + wheelbase + rear_overhang - vehicle_length)
