"""Conclusion tables of a results table: the best feasible designs overall and per group.

Like the legacy study's per-configuration conclusion tables: the top designs by profit, then
the best design of every configuration and of every configuration and motor, with the
count of designs and why the others are infeasible.
"""
from __future__ import annotations

from collections import Counter
from typing import Any, Sequence

from ..engine.errors import InputError
from ..engine.report import fmt_value
from ..engine.units import fmt_unit

KEY_OUTPUTS = ("profit", "price", "cost", "range", "accel_0_100", "top_speed", "mass", "rail_stress", "cg_ratio")
GROUPS = ("configuration", "motor")


def text_table(headers: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    """Aligned columns: text left, numbers right."""
    cells = [[fmt_value(v) if not isinstance(v, str) else v for v in row] for row in rows]
    widths = [max([len(h)] + [len(r[i]) for r in cells]) for i, h in enumerate(headers)]
    numeric = [all(not isinstance(row[i], str) for row in rows) and bool(rows) for i in range(len(headers))]

    def line(values):
        return "  ".join(v.rjust(w) if num else v.ljust(w) for v, w, num in zip(values, widths, numeric)).rstrip()

    return "\n".join([line(headers), line(["-" * w for w in widths]), *(line(r) for r in cells)])


def label(name: str, units: dict[str, str | None]) -> str:
    """``name [unit]`` (just the name when it has no unit)."""
    unit = fmt_unit(units.get(name))
    return f"{name} [{unit}]" if unit else name


def input_columns(frame, meta: dict[str, Any]) -> list[str]:
    """The swept inputs: from the sidecar, else the columns between ``design`` and the outputs."""
    if meta.get("inputs"):
        return [c for c in meta["inputs"] if c in frame.columns]
    cols = list(frame.columns)
    stop = next((i for i, c in enumerate(cols) if c in KEY_OUTPUTS), len(cols))
    return cols[1:stop]


def feasible_rows(frame):
    if "feasible" not in frame.columns:
        raise InputError("the results table has no 'feasible' column")
    return frame[frame["feasible"] == True]  # noqa: E712 (pandas element-wise)


def summarize(frame, meta: dict[str, Any], *, top: int = 5, by: Sequence[str] | None = None,
              objective: str = "profit") -> str:
    """The text of ``bevgraph summary``."""
    if objective not in frame.columns:
        raise InputError(f"the results table has no column {objective!r}")
    units = meta.get("units", {})
    inputs = input_columns(frame, meta)
    shown = [c for c in (objective, *KEY_OUTPUTS) if c in frame.columns and c not in inputs]
    shown = list(dict.fromkeys(shown))
    headers = ["design", *(label(c, units) for c in inputs), *(label(c, units) for c in shown)]
    good = feasible_rows(frame).sort_values([objective, "design"], ascending=[False, True])

    def rows_of(part):
        return [[str(int(r["design"])), *(r[c] for c in inputs), *(r[c] for c in shown)] for _, r in part.iterrows()]

    out = [_counts(frame)]
    title = f"best {min(top, len(good))} feasible designs by {objective}"
    out += ["", title, text_table(headers, rows_of(good.head(top))) if len(good) else "(no feasible design)"]
    if by is None:
        by = [g for g in GROUPS if g in inputs and frame[g].nunique() > 1]
    for depth in range(1, len(by) + 1):
        keys = list(by[:depth])
        missing = [k for k in keys if k not in frame.columns]
        if missing:
            raise InputError(f"cannot group by {missing[0]!r}: no such column")
        best = good.drop_duplicates(keys, keep="first").sort_values(keys)
        lines = text_table(headers, rows_of(best)) if len(best) else "(no feasible design)"
        out += ["", f"best feasible design per {' and '.join(keys)}", lines]
        none = sorted(set(map(tuple, frame[keys].astype(str).values)) - set(map(tuple, best[keys].astype(str).values)))
        for combo in none:
            part = frame[(frame[keys].astype(str) == list(combo)).all(axis=1)]
            out.append(f"{' / '.join(combo)}: no feasible design ({_reasons(part)})")
    return "\n".join(out)


def _reasons(part) -> str:
    counts = Counter(r["failed_check"] or ("error" if r.get("error") else "unknown") for _, r in part.iterrows())
    return ", ".join(f"{name} {n}" for name, n in counts.most_common())


def _counts(frame) -> str:
    n = len(frame)
    feasible = int((frame["feasible"] == True).sum())  # noqa: E712
    errors = int((frame["error"] != "").sum()) if "error" in frame.columns else 0
    skipped = int((frame["skipped"] == True).sum()) if "skipped" in frame.columns else 0  # noqa: E712
    failed = Counter(c for c in frame.get("failed_check", []) if c)
    text = f"{n} designs: {feasible} feasible, {n - feasible} not"
    if failed:
        text += " (first failing check: " + ", ".join(f"{k} {v}" for k, v in failed.most_common()) + ")"
    if errors:
        text += f"; {errors} with an error"
    if skipped:
        text += f"; {skipped} skipped the expensive runs"
    return text
