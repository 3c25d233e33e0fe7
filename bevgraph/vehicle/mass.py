"""Component counts, masses and the motor catalogue (legacy-static-lateral.md §1-2, corrected.md 6)."""
from __future__ import annotations

from pathlib import Path

from ..data import DriveCycle, MotorMap, builtin_cycle, builtin_motor, load_table, read_cycle, read_motor
from ..errors import InputError
from ..node import node

# configuration -> (motors, gearboxes, differentials); the legacy count chain, which is right
COUNTS = {"FWD1": (1, 1, 1), "RWD1": (1, 1, 1), "FWD2": (2, 1, 1), "RWD2": (2, 1, 1),
          "AWD2": (2, 2, 2), "AWD4": (4, 2, 2)}
# configuration -> (front motors, rear motors) as intended
AXLE_MOTORS = {"FWD1": (1, 0), "FWD2": (2, 0), "RWD1": (0, 1), "RWD2": (0, 2), "AWD2": (1, 1), "AWD4": (2, 2)}


@node(None, eq="built-in map A/B/C or a user's file")
def motor_map(motor):
    """Peak-torque curve, efficiency map and catalogue data of the motor + inverter."""
    return load_table(read_motor, motor) if Path(motor).is_absolute() else builtin_motor(motor)


@node(None, eq="built-in cycle or a user's file")
def cycle(drive_cycle) -> DriveCycle:
    """The drive cycle of the range run (speed trace, repeated)."""
    return load_table(read_cycle, drive_cycle) if Path(drive_cycle).is_absolute() else builtin_cycle(drive_cycle)


def _spec(motor_map: MotorMap, key: str) -> float:
    try:
        return motor_map.specs[key]
    except KeyError:
        raise InputError(f"motor {motor_map.name} has no {key!r} in its file header; "
                         f"add it there or pin the node with --set") from None


def catalogue_node(key: str, unit: str, description: str, module: str = __name__, name: str | None = None):
    """A node (``name``, default ``key``, defined in ``module``) reading one catalogue value from
    the motor file's header."""

    def read(motor_map):
        return _spec(motor_map, key)

    read.__name__ = read.__qualname__ = name or key
    read.__doc__ = description
    read.__module__ = module
    return node(unit, eq=f"catalogue: {key} (motor file header)")(read)


motor_mass = catalogue_node("motor_mass", "kg", "Mass of one motor.")
inverter_mass = catalogue_node("inverter_mass", "kg", "Mass of one inverter.")
motor_diameter = catalogue_node("motor_diameter", "m", "Motor cylinder diameter.")
inverter_height = catalogue_node("inverter_height", "m", "Inverter box height (length x height x width).")


@node("N*m", eq="max of the peak-torque curve")
def motor_peak_torque(motor_map):
    """Peak torque of one motor."""
    return motor_map.max_torque


@node("", eq="FWD1/RWD1 1, FWD2/RWD2/AWD2 2, AWD4 4")
def motor_count(configuration):
    """Number of motors (and inverters)."""
    return float(COUNTS[configuration][0])


@node("", eq="AWD 2, else 1")
def gearbox_count(configuration):
    """Number of single-ratio gearboxes."""
    return float(COUNTS[configuration][1])


@node("", eq="AWD 2, else 1")
def differential_count(configuration):
    """Number of differentials."""
    return float(COUNTS[configuration][2])


def _matlab_either(text: str, a: str, b: str) -> bool:
    """MATLAB's ``if (c == a) | (c == b)`` on char arrays: true only if every element is."""
    return all((x == y) or (x == z) for x, y, z in zip(text, a, b))


@node("", name="front_axle_motors", profile="legacy", eq="if (c=='FWD2')|(c=='AWD4') 2, elseif (c=='FWD1')|(c=='AWD2') 1")
def front_axle_motors_char_compare(configuration):
    """Front motors as the legacy load list sees them (Q1).

    The script's char-array comparison is true only when all four characters match one of
    the two names, element by element: AWD2 falls into the FWD2/AWD4 branch (2 motors).
    Kept in legacy because the published stress and CG depend on it.
    """
    if _matlab_either(configuration, "FWD2", "AWD4"):
        return 2.0
    return 1.0 if _matlab_either(configuration, "FWD1", "AWD2") else 0.0


@node("", name="rear_axle_motors", profile="legacy", eq="if (c=='RWD1')|(c=='AWD2') 1, elseif (c=='RWD2')|(c=='AWD4') 2")
def rear_axle_motors_char_compare(configuration):
    """Rear motors as the legacy load list sees them (Q1): RWD2 falls into the 1-motor branch."""
    if _matlab_either(configuration, "RWD1", "AWD2"):
        return 1.0
    return 2.0 if _matlab_either(configuration, "RWD2", "AWD4") else 0.0


@node("", name="front_axle_motors", profile="corrected", eq="FWD1 1, FWD2 2, AWD2 1, AWD4 2, RWD 0")
def front_axle_motors_intended(configuration):
    """Motors driving the front axle."""
    return float(AXLE_MOTORS[configuration][0])


@node("", name="rear_axle_motors", profile="corrected", eq="RWD1 1, RWD2 2, AWD2 1, AWD4 2, FWD 0")
def rear_axle_motors_intended(configuration):
    """Motors driving the rear axle."""
    return float(AXLE_MOTORS[configuration][1])


@node(None, name="gearbox_high_torque", profile="legacy", eq="A, C high; B low")
def gearbox_class_per_motor(motor_map):
    """Whether the high-torque gearbox is fitted: fixed per motor in the legacy study."""
    return _spec(motor_map, "legacy_gearbox") == "high"


@node("N*m", inputs={"motor_peak_torque": "N*m"}, eq="T_cont = 0.7 · T_peak · motors / gearboxes")
def gearbox_continuous_torque(motor_peak_torque, continuous_torque_fraction, motor_count, gearbox_count):
    """Continuous input torque of one gearbox (motors sharing it add up)."""
    return continuous_torque_fraction * motor_peak_torque * motor_count / gearbox_count


@node(None, name="gearbox_high_torque", profile="corrected",
      inputs={"gearbox_continuous_torque": "N*m", "gearbox_torque_limit": "N*m"}, eq="T_cont >= 300 N·m")
def gearbox_class_by_torque(gearbox_continuous_torque, gearbox_torque_limit):
    """Whether the high-torque gearbox is needed for the continuous torque (corrected.md 6)."""
    return bool(gearbox_continuous_torque >= gearbox_torque_limit)


@node("kg", inputs={"gearbox_low_mass": "kg", "gearbox_high_mass": "kg"}, eq="high ? 45 : 28")
def gearbox_mass(gearbox_high_torque, gearbox_low_mass, gearbox_high_mass):
    """Mass of one gearbox."""
    return gearbox_high_mass if gearbox_high_torque else gearbox_low_mass


@node("m", name="gearbox_cg_offset", profile="legacy", inputs={"gearbox_low_length": "m", "gearbox_high_length": "m"},
      eq="box length / 2 (0.3 × 0.5 m box: 0.15)")
def gearbox_cg_offset_box_length(gearbox_high_torque, gearbox_low_length, gearbox_high_length):
    """Gearbox CG above the ground-clearance line as the script had it: half the box's first
    dimension (its length), not its height. Kept: the published CG height needs it."""
    return (gearbox_high_length if gearbox_high_torque else gearbox_low_length) / 2


@node("m", name="gearbox_cg_offset", profile="corrected", inputs={"gearbox_low_height": "m", "gearbox_high_height": "m"},
      eq="box height / 2")
def gearbox_cg_offset_box_height(gearbox_high_torque, gearbox_low_height, gearbox_high_height):
    """Gearbox CG above the ground-clearance line: half the packaging box's height."""
    return (gearbox_high_height if gearbox_high_torque else gearbox_low_height) / 2


@node("m**2", inputs={"rail_width": "m", "rail_height": "m", "rail_thickness": "m"}, eq="A = w·h − (w−2t)(h−2t)")
def rail_area(rail_width, rail_height, rail_thickness):
    """Cross-section area of one rectangular-tube frame rail."""
    if 2 * rail_thickness >= min(rail_width, rail_height):
        raise InputError(f"rail_thickness {rail_thickness * 1e3:g} mm leaves no hollow in a "
                         f"{rail_width * 1e3:g} x {rail_height * 1e3:g} mm tube")
    return rail_width * rail_height - (rail_width - 2 * rail_thickness) * (rail_height - 2 * rail_thickness)


@node("kg", inputs={"rail_area": "m**2", "vehicle_length": "m", "steel_density": "kg/m**3"},
      eq="m_fr = 3 · 2 · A · L108 · ρ")
def frame_mass(rail_area, vehicle_length, steel_density, frame_factor):
    """Frame mass: the two side rails over the car's length, times 3 for cross members."""
    return frame_factor * 2 * rail_area * vehicle_length * steel_density


@node("kg", inputs={"vehicle_length": "m", "vehicle_height": "m", "body_areal_mass": "kg/m**2"}, eq="L108 · H101 · 50")
def body_mass(vehicle_length, vehicle_height, body_areal_mass):
    """Body mass from the side-view box."""
    return vehicle_length * vehicle_height * body_areal_mass


@node("kg", inputs={"battery_capacity": "Wh", "battery_specific_energy": "Wh/kg"}, eq="E / 250 Wh/kg")
def battery_mass(battery_capacity, battery_specific_energy):
    """Battery pack mass."""
    return battery_capacity / battery_specific_energy


@node("m**3", inputs={"battery_capacity": "Wh", "battery_energy_density": "Wh/m**3"}, eq="E / 600 Wh/l")
def battery_volume(battery_capacity, battery_energy_density):
    """Battery pack volume (legacy computed it and never used it)."""
    return battery_capacity / battery_energy_density


@node("kg", inputs={"unsprung_corner_mass": "kg"}, eq="4 · 60 kg")
def unsprung_mass(unsprung_corner_mass):
    """Unsprung mass of the four corners."""
    return 4 * unsprung_corner_mass


@node("kg", inputs={"occupant_mass": "kg"}, eq="4 · 101 kg")
def occupants_mass(occupant_mass, occupant_count):
    """Mass of all occupants."""
    return occupant_mass * occupant_count


@node("kg", inputs={k: "kg" for k in ("occupants_mass", "cargo_mass", "infotainment_mass", "sunroof_mass",
                                        "unsprung_mass", "gearbox_mass", "differential_mass", "axle_mass",
                                        "body_mass", "frame_mass", "battery_mass", "motor_mass", "inverter_mass")},
      eq="Σ occupants, cargo, trim, unsprung, n_gb·gearbox, n_diff·diff, axles, body, frame, battery, n_m·(motor+inverter)")
def mass(occupants_mass, cargo_mass, infotainment_mass, sunroof_mass, unsprung_mass, gearbox_mass, gearbox_count,
         differential_mass, differential_count, axle_mass, body_mass, frame_mass, battery_mass, motor_mass,
         inverter_mass, motor_count):
    """Total vehicle mass (curb plus occupants and cargo)."""
    return (occupants_mass + cargo_mass + infotainment_mass + sunroof_mass + unsprung_mass
            + gearbox_mass * gearbox_count + differential_mass * differential_count + 2 * axle_mass
            + body_mass + frame_mass + battery_mass + motor_count * (motor_mass + inverter_mass))


@node("kg", inputs={"mass": "kg", "unsprung_mass": "kg"}, eq="m − m_unsprung")
def sprung_mass(mass, unsprung_mass):
    """Sprung mass."""
    return mass - unsprung_mass
