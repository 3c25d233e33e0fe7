"""Results tables written as they go: a CSV of one row per design plus a JSON sidecar.

``RESULTS.csv`` has the columns ``design`` (the index in grid order), the swept inputs, the
outputs and the status columns; floats are written with ``repr`` (they read back bit for
bit), booleans as True/False, values not computed as empty cells. ``RESULTS.csv.json``
describes the run (model, profile, grid, units, columns); ``--resume`` checks it matches.
Rows are appended and flushed batch by batch; when every design is in, the file is rewritten
in design order, so a resumed or a parallel run ends with the same bytes as a serial one.
"""
from __future__ import annotations

import csv
import json
import os
from pathlib import Path
from typing import Any, Iterable

from ..engine.errors import InputError


def meta_path(path: Path) -> Path:
    return path.with_name(path.name + ".json")


def read_meta(path: Path) -> dict[str, Any]:
    """The sidecar of a results file ({} when there is none)."""
    try:
        return json.loads(meta_path(path).read_text())
    except FileNotFoundError:
        return {}
    except (OSError, json.JSONDecodeError) as exc:
        raise InputError(f"cannot read {meta_path(path)}: {exc}") from None


def _lock(path: Path):
    """An exclusive lock on ``path``'s results for this process (released on close or exit)."""
    fh = open(path.with_name(f".{path.name}.lock"), "a")
    try:
        import fcntl
    except ImportError:  # no advisory locks on this platform
        return fh
    try:
        fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        fh.close()
        raise InputError(f"{path} is being written by another sweep; wait for it or choose another --out") from None
    return fh


def _write_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


class CsvRecorder:
    """Appends result rows to a CSV; ``done`` holds the design indices already written."""

    def __init__(self, path: str | Path, columns: list[str], meta: dict[str, Any], *,
                 resume: bool = False, overwrite: bool = False):
        self.path = Path(path)
        self.columns = columns
        self.meta = {**meta, "columns": columns}
        self.done: set[int] = set()
        if self.path.suffix.lower() != ".csv":
            raise InputError(f"--out {self.path}: results are written as CSV; give a .csv file")
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._lock = _lock(self.path)
        try:
            if resume and self.path.exists():
                self._resume()
            elif self.path.exists() and not overwrite:
                raise InputError(f"{self.path} exists: pass --resume to continue it or --overwrite to start again")
            else:
                _write_atomic(meta_path(self.path), json.dumps(self.meta, indent=1))
                with open(self.path, "w", newline="") as fh:
                    csv.writer(fh).writerow(columns)
            self._fh = open(self.path, "a", newline="")
        except BaseException:
            self._lock.close()
            raise
        self._writer = csv.DictWriter(self._fh, columns, extrasaction="raise")

    def _resume(self) -> None:
        old = read_meta(self.path)
        if not old:
            raise InputError(f"cannot resume {self.path}: {meta_path(self.path).name} is missing")
        order = ["model", "model_digest", "profile", "sets", "grid", "skip_infeasible"]
        for key in order + sorted((set(old) | set(self.meta)) - set(order)):
            if old.get(key) != self.meta.get(key):
                raise InputError(f"cannot resume {self.path}: it was written with a different {key}; "
                                 f"use another --out or --overwrite")
        with open(self.path, "rb+") as fh:  # drop a row cut short when the run was killed
            data = fh.read()
            end = data.rfind(b"\n") + 1
            if end < len(data):
                fh.truncate(end)
        with open(self.path, newline="") as fh:
            reader = csv.reader(fh)
            header = next(reader, None)
            if header != self.columns:
                raise InputError(f"cannot resume {self.path}: its columns differ from this sweep's")
            for record in reader:
                try:
                    self.done.add(int(record[0]))
                except (ValueError, IndexError):
                    raise InputError(f"cannot resume {self.path}: unreadable row {record[:3]!r}") from None

    def write(self, rows: Iterable[dict[str, Any]]) -> None:
        for row in rows:
            self._writer.writerow({k: ("" if v is None else v) for k, v in row.items()})
            self.done.add(int(row["design"]))
        self._fh.flush()

    def close(self, total: int | None = None) -> bool:
        """Close; with every one of ``total`` designs written, sort the file by design. True if complete."""
        self._fh.close()
        try:
            return self._finish(total)
        finally:
            self._lock.close()

    def _finish(self, total: int | None) -> bool:
        complete = total is not None and len(self.done) >= total
        if complete:
            with open(self.path, newline="") as fh:
                records = list(csv.reader(fh))
            header, body = records[0], records[1:]
            unique = {int(r[0]): r for r in reversed(body)}  # first row of a design wins
            ordered = [unique[k] for k in sorted(unique)]
            tmp = self.path.with_name(f".{self.path.name}.{os.getpid()}.tmp")
            with open(tmp, "w", newline="") as fh:
                writer = csv.writer(fh)
                writer.writerow(header)
                writer.writerows(ordered)
            os.replace(tmp, self.path)
        return complete


def read_results(path: str | Path):
    """A results CSV as a pandas DataFrame (check columns as booleans, blanks as NaN)."""
    import pandas as pd

    path = Path(path)
    if not path.is_file():
        raise InputError(f"results file not found: {path}")
    try:
        frame = pd.read_csv(path, keep_default_na=False, na_values=["", "nan"], low_memory=False)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read {path} as a results table: {exc}") from None
    if "design" not in frame.columns:
        raise InputError(f"{path} is not a bevgraph results table (no 'design' column)")
    for col in frame.columns:
        if frame[col].dtype == object:
            values = set(frame[col].dropna().unique())
            if values and values <= {"True", "False", True, False}:
                frame[col] = frame[col].map({"True": True, "False": False, True: True, False: False})
    for col in ("failed_check", "error"):
        if col in frame.columns:
            frame[col] = frame[col].astype(object).fillna("").astype(str)
    return frame
