"""Understeer gradient and the skidpad (legacy-static-lateral.md §9, §11; corrected.md 13-14)."""
from __future__ import annotations

from ..node import node


@node("deg/(m/s**2)", name="kus", profile="legacy", inputs={"mass": "kg", "cornering_stiffness_front": "N/deg",
      "cornering_stiffness_rear": "N/deg"}, eq="Kus = (1 − x) m / (2 C_af) − x m / (2 C_ar) (Q7)")
def kus_mass_over_stiffness(cg_ratio, mass, cornering_stiffness_front, cornering_stiffness_rear):
    """Understeer gradient as the script had it: mass in kg, so deg per m/s² (Q7)."""
    return (1 - cg_ratio) * mass / (2 * cornering_stiffness_front) - cg_ratio * mass / (2 * cornering_stiffness_rear)


@node("deg/gee", name="kus", profile="corrected", inputs={"mass": "kg", "gravity": "m/s**2", "cg_a": "m", "cg_b": "m",
      "wheelbase": "m", "cornering_stiffness_front": "N/deg", "cornering_stiffness_rear": "N/deg"},
      eq="K = W_f / C_αf − W_r / C_αr (axle loads, axle stiffness)")
def kus_axle_loads(mass, gravity, cg_a, cg_b, wheelbase, cornering_stiffness_front, cornering_stiffness_rear):
    """Understeer gradient in deg/g from the static axle loads and axle cornering stiffnesses."""
    weight = mass * gravity
    front, rear = weight * cg_b / wheelbase, weight * cg_a / wheelbase
    return front / (2 * cornering_stiffness_front) - rear / (2 * cornering_stiffness_rear)
