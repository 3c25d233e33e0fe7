"""A first run's compiling on two cores: the lateral kernels in a second process.

numba compiles every kernel the first time a run needs it (then caches it on disk), one at a
time. A first evaluation compiles the longitudinal step loop (``run_segment``, about 7 s) and
then the lateral kernels (the skidpad's steady state and time run, about 2 s). ``start`` sees
whether the step loop has no cache entry yet (a first run after an install or a change of the
kernels) and, if so, compiles the lateral kernels in a background process while this one
compiles the step loop; by the time the skidpad needs them they are on disk. The process
writes only numba's cache (its output is discarded), ends by itself, and is best effort: if it
is late, or numba's cache layout is not the one read here, this process compiles them itself.
"""
from __future__ import annotations

import os
import subprocess
import sys


def _cold() -> bool:
    """Whether numba's cache has no index for the step loop yet (False if that cannot be told)."""
    from . import _longitudinal_kernels

    try:  # (numba's cache index file: not a public API, hence the fallback)
        index = _longitudinal_kernels.run_segment._cache._cache_file._index_path
    except AttributeError:
        return False
    return not os.path.exists(index)


def start() -> None:
    """On a cold cache, compile the lateral kernels in a background process."""
    if not _cold():
        return
    try:
        subprocess.Popen([sys.executable, "-c", "from bevgraph.solvers.warmup import compile_lateral; compile_lateral()"],
                         stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                         start_new_session=True)
    except OSError:  # no process to spare: compile here, as without it
        pass


def compile_lateral() -> None:
    """Compile (and cache) the lateral kernels by running them once, briefly, on a car of
    typical numbers: the calls the skidpad makes, so the argument types are theirs."""
    from . import lateral

    model = lateral.BicycleModel(mass=1800.0, yaw_inertia=2380.0, cg_a=1.3, cg_b=1.5, cornering_front=1290.0,
                                 cornering_rear=3000.0, aligning_front=30.0, aligning_rear=20.0, aligning_sign=1.0)
    lateral.steady_state(model, 20.0, 5.0)
    lateral.simulate(model, 20.0, 5.0, 1.0)
