"""A first run's lateral kernels compile in a second process (bevgraph.solvers.warmup)."""
from __future__ import annotations

import os
import subprocess
import sys
import time


def _python(code: str, cache) -> str:
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    return done.stdout.strip()


def test_a_cold_cache_starts_the_lateral_compile_in_the_background(tmp_path):
    # an empty numba cache is a first run: start() returns at once, and the compile is not this
    # process's child (no zombie, nothing left to wait for)
    started = _python("import os, time; from bevgraph.solvers import warmup; cold = warmup._cold(); "
                      "t = time.monotonic(); warmup.start(); quick = time.monotonic() - t < 1.0\n"
                      "try:\n    os.waitpid(-1, os.WNOHANG); orphan = False\n"
                      "except ChildProcessError:\n    orphan = True\n"
                      "print(cold, quick, orphan)", tmp_path)
    assert started == "True True True"
    wanted = ("lateral._newton-*.nbi", "lateral._run-*.nbi", "lateral._newton-*.nbc", "lateral._run-*.nbc")
    deadline = time.monotonic() + 240  # (compiling takes a few seconds; bounded wait)
    while time.monotonic() < deadline and not all(list(tmp_path.rglob(w)) for w in wanted):
        time.sleep(0.25)
    assert all(list(tmp_path.rglob(w)) for w in wanted), sorted(p.name for p in tmp_path.rglob("*"))
    # what it compiled is what the skidpad loads (no compile here); the cache is no longer cold,
    # so a later command starts no second compile
    loaded = _python("from bevgraph.solvers import lateral, warmup; warmup.compile_lateral(); "
                     "print(*(sum(getattr(f.stats, c).values()) for f in (lateral._run, lateral._newton) "
                     "for c in ('cache_hits', 'cache_misses')), warmup._cold())", tmp_path)
    assert loaded.split() == ["1", "0", "1", "0", "False"]
