"""Result cache of expensive nodes: in memory per process, and on disk shared by processes.

An entry's key is a SHA-256 of the node name, the node's code version, the active profile and
its input values normalised to SI (so ``40 kWh`` and ``40000 Wh`` hit the same entry). Disk
writes are atomic (temporary file + ``os.replace``), so concurrent processes never read half
an entry; an entry that cannot be read is deleted and recomputed. The folder is kept within a size
budget (``BEVGRAPH_CACHE_MAX_MB``, default 2 GB) by deleting the least recently used entries.
"""
from __future__ import annotations

import hashlib
import os
import pickle
import tempfile
from collections import OrderedDict
from dataclasses import fields, is_dataclass
from pathlib import Path
from typing import Any

import numpy as np

MEMORY_ENTRIES = 512
DEFAULT_MAX_MB = 2048  # disk budget; BEVGRAPH_CACHE_MAX_MB overrides it


def default_cache_dir() -> Path:
    """``BEVGRAPH_CACHE_DIR``, else the user cache folder (XDG on Linux)."""
    env = os.environ.get("BEVGRAPH_CACHE_DIR")
    if env:
        return Path(env).expanduser()
    base = os.environ.get("XDG_CACHE_HOME") or (Path.home() / ".cache")
    return Path(base) / "bevgraph"


def _feed(h: "hashlib._Hash", value: Any) -> None:
    """Hash a value by content; floats by their exact bits, -0.0 folded into 0.0."""
    if isinstance(value, bool) or value is None:
        h.update(f"b{value!r};".encode())
    elif isinstance(value, (int, float, np.floating, np.integer)):
        h.update(b"f" + np.float64(value + 0.0).tobytes())
    elif isinstance(value, str):
        h.update(b"s" + value.encode() + b";")
    elif isinstance(value, np.ndarray):
        arr = np.ascontiguousarray(value)
        h.update(f"a{arr.dtype.str}{arr.shape};".encode() + arr.tobytes())
    elif hasattr(value, "fingerprint"):
        h.update(b"o" + value.fingerprint().encode())
    elif is_dataclass(value):
        h.update(type(value).__name__.encode())
        for f in fields(value):
            _feed(h, getattr(value, f.name))
    elif isinstance(value, (tuple, list)):
        h.update(f"l{len(value)};".encode())
        for item in value:
            _feed(h, item)
    elif isinstance(value, dict):
        h.update(f"d{len(value)};".encode())
        for k in sorted(value):
            _feed(h, k)
            _feed(h, value[k])
    else:
        raise TypeError(f"cannot fingerprint a {type(value).__name__}")


def cache_key(name: str, version: str, profile: str, inputs: dict[str, Any]) -> str:
    h = hashlib.sha256()
    for part in (name, version, profile):
        _feed(h, part)
    _feed(h, inputs)
    return h.hexdigest()


class ResultCache:
    """Two-level cache: an LRU dict in memory over a folder of pickles (or memory only)."""

    def __init__(self, folder: Path | None = None, memory_entries: int = MEMORY_ENTRIES,
                 max_bytes: int | None = None):
        self.folder = Path(folder) if folder is not None else None
        self.memory: OrderedDict[str, Any] = OrderedDict()
        self.memory_entries = memory_entries
        self.hits = self.misses = 0
        if max_bytes is None:
            try:
                max_bytes = int(float(os.environ.get("BEVGRAPH_CACHE_MAX_MB", DEFAULT_MAX_MB)) * 2**20)
            except ValueError:
                max_bytes = DEFAULT_MAX_MB * 2**20
        self.max_bytes = max_bytes
        self._written = None  # bytes written since the last size check (None: not checked yet)

    def _path(self, key: str) -> Path:
        return self.folder / key[:2] / f"{key}.pkl"

    def get(self, key: str) -> tuple[bool, Any]:
        if key in self.memory:
            self.memory.move_to_end(key)
            self.hits += 1
            return True, self.memory[key]
        if self.folder is not None:
            path = self._path(key)
            try:
                with open(path, "rb") as fh:
                    value = pickle.load(fh)
            except FileNotFoundError:
                pass
            except Exception:  # a corrupt or foreign entry: drop it and recompute
                path.unlink(missing_ok=True)
            else:
                try:
                    os.utime(path)  # mark as recently used for the size budget
                except OSError:
                    pass
                self._remember(key, value)
                self.hits += 1
                return True, value
        self.misses += 1
        return False, None

    def put(self, key: str, value: Any) -> None:
        self._remember(key, value)
        if self.folder is None:
            return
        path = self._path(key)
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".tmp-", suffix=".pkl")
            with os.fdopen(fd, "wb") as fh:
                pickle.dump(value, fh, protocol=pickle.HIGHEST_PROTOCOL)
                size = fh.tell()
            os.replace(tmp, path)
            self._account(size)
        except OSError:
            # an unwritable cache must not stop a computation; the value is still in memory
            try:
                os.unlink(tmp)
            except (OSError, UnboundLocalError):
                pass

    def _account(self, size: int) -> None:
        """Prune once per tenth of the budget written (and at the first write of a process)."""
        if self._written is not None and self._written + size < self.max_bytes // 10:
            self._written += size
            return
        self._written = 0
        self.prune()

    def prune(self) -> int:
        """Delete least recently used entries until the folder is within 80 % of the budget; bytes freed."""
        if self.folder is None:
            return 0
        entries = []
        for sub in os.scandir(self.folder):
            if not sub.is_dir():
                continue
            for entry in os.scandir(sub.path):
                if entry.name.endswith(".pkl") and not entry.name.startswith(".tmp-"):
                    try:
                        st = entry.stat()
                    except FileNotFoundError:  # removed by another process meanwhile
                        continue
                    entries.append((st.st_mtime, st.st_size, entry.path))
        total = sum(e[1] for e in entries)
        if total <= self.max_bytes:
            return 0
        freed = 0
        for _, size, path in sorted(entries):
            if total - freed <= 0.8 * self.max_bytes:
                break
            try:
                os.unlink(path)
                freed += size
            except FileNotFoundError:
                pass
        return freed

    def _remember(self, key: str, value: Any) -> None:
        self.memory[key] = value
        self.memory.move_to_end(key)
        while len(self.memory) > self.memory_entries:
            self.memory.popitem(last=False)
