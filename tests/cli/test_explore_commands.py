"""The exploration commands refuse contradictory or unwritable options before any work
(issue 10, items 4, 5 and 12), and say what their rankings enforce."""
from __future__ import annotations

import pandas as pd
import pytest

from bevgraph.explore.summary import summarize

GRID = ("--grid", "configuration=RWD2", "--grid", "battery_capacity=40kWh")


@pytest.mark.parametrize("args, message", [
    (("--resume", "--overwrite"), "--resume and --overwrite contradict each other"),
    (("--grid", "configuration=AWD2"), "configuration is swept twice"),
    (("--set", "configuration=AWD2"), "--set configuration fixes a swept input"),
])
def test_sweep_refuses_contradictions(cli, tmp_path, args, message):
    out = tmp_path / "s.csv"
    code, stdout, err = cli("sweep", *GRID, *args, "--out", out)
    assert code == 2 and err.count("\n") == 1 and message in err, err
    assert not out.exists()


@pytest.mark.parametrize("command", [
    ("sweep", *GRID), ("size-rail", "--width", "40..50:10mm", "--aspect", "2..2:1", "--thickness", "1..1:1mm"),
    ("optimize", "--configuration", "RWD2", "--motor", "A", "--screen", "2", "--maxfev", "3"),
])
def test_outputs_are_checked_before_the_work(cli, tmp_path, command):
    code, _, err = cli(*command, "--out", tmp_path / "missing" / "out.csv")
    assert code == 2 and "does not exist" in err and err.count("\n") == 1
    folder = tmp_path / "a-folder.csv"
    folder.mkdir()
    code, _, err = cli(*command, "--out", folder)
    assert code == 2 and "is a directory" in err  # click says so for --out


def test_sweep_says_how_many_designs_in_singular(cli, tmp_path):
    code, out, err = cli("sweep", *GRID, "--out", tmp_path / "s.csv")
    assert code == 0, err
    assert out.startswith("sweep: 1 design in ") and "designs" not in out.split("(")[0]


def test_legacy_summary_flags_the_placeholder_and_names_its_checks():
    frame = pd.DataFrame({
        "design": [0, 1, 2], "motor": ["A", "B", "C"], "profit": [3e9, 2e9, 1e9],
        "accel_0_100": [1.0, 6.0, 7.0], "top_speed": [80.0, 200.0, 190.0],
        "rail_stress_ok": [True, True, True], "feasible": [True, True, True],
        "failed_check": ["", "", ""], "error": ["", "", ""]})
    meta = {"profile": "legacy", "inputs": ["motor"], "checks": ["rail_stress_ok"], "units": {"profit": "USD"}}
    text = summarize(frame, meta, top=3, by=[])
    assert "feasible: passes the 1 requirement check of the legacy profile (rail_stress_ok)" in text
    assert "1 of them never reach 100 km/h (their accel_0_100 is the legacy 1 s placeholder)" in text
    ranked = text.split("best 2 feasible designs by profit")[1].splitlines()
    assert ranked[4].split()[:2] == ["1", "B"]  # the 3e9 design that never reaches 100 km/h is not first
