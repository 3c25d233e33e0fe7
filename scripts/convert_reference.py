"""Convert the legacy study's MATLAB reference files into bevgraph's plain-text data files.

Usage: python scripts/convert_reference.py [REFERENCE_DIR] [DATA_DIR]
(defaults: ../shared/reference and data/). The .mat files are never committed; the text files
they become are. Values are written with 17 significant digits, so the conversion is exact.
"""
from __future__ import annotations

import sys
from pathlib import Path

from bevgraph.vehicle.tables import read_mat_cycle, read_mat_motor, write_cycle, write_motor

MOTORS = {"A": "MotorA_Data.mat", "B": "MotorB_Data.mat", "C": "MotorC_Data.mat"}
# catalogue data of ../shared/spec/problem.md (SI units); an inverter box is length x height x width
# (A 0.531 x 0.422 x 0.175 m); legacy_gearbox is the study's fixed gearbox class
SPECS = {
    "A": dict(motor_mass=85.0, inverter_mass=35.0, pair_cost=7500.0, motor_diameter=0.39,
              inverter_height=0.422, legacy_gearbox="high"),
    "B": dict(motor_mass=41.0, inverter_mass=16.0, pair_cost=5200.0, motor_diameter=0.276,
              inverter_height=0.393, legacy_gearbox="low"),
    "C": dict(motor_mass=55.0, inverter_mass=12.0, pair_cost=5500.0, motor_diameter=0.28,
              inverter_height=0.2, legacy_gearbox="high"),
}
CYCLES = {"us06": "US06_Drive_Cycle.mat"}


def main(argv: list[str]) -> int:
    ref = Path(argv[1]) if len(argv) > 1 else Path(__file__).resolve().parents[1] / ".." / "shared" / "reference"
    out = Path(argv[2]) if len(argv) > 2 else Path(__file__).resolve().parents[1] / "data"
    for name, fname in MOTORS.items():
        motor = read_mat_motor(ref / fname, name=name, specs=SPECS[name])
        write_motor(motor, out / "motors" / f"{name}.txt", source=fname)
    for name, fname in CYCLES.items():
        cycle = read_mat_cycle(ref / fname, name=name)
        write_cycle(cycle, out / "cycles" / f"{name}.txt", source=fname)
    print(f"wrote {len(MOTORS)} motor maps and {len(CYCLES)} cycle(s) to {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv))
