"""A first run's compiling on two cores: the lateral kernels in a second process.

numba compiles every kernel the first time a run needs it (then caches it on disk), one at a
time. A first evaluation compiles the longitudinal step loop (``run_segment``, about 7 s) and
then the lateral kernels (the skidpad's steady state and time run, about 2 s). ``start`` sees
whether neither has a cache entry yet (a first run after an install or a change of the
kernels) and, if so, compiles the lateral kernels in a background process while this one
compiles the step loop; by the time the skidpad needs them they are on disk. The process
writes only numba's cache (its output is discarded), ends by itself, and is best effort: if it
is late, or numba's cache layout is not the one read here, this process compiles them itself.
"""
from __future__ import annotations

import os
import subprocess
import sys

_COMPILE = "from bevgraph.solvers.warmup import compile_lateral; compile_lateral()"
# (started by a short-lived launcher that this process waits for: the compile is then nobody's
# child here, and leaves neither a zombie nor a still-running Popen behind)
_LAUNCH = ("import subprocess, sys; subprocess.Popen([sys.executable, '-c', sys.argv[1]], stdin=subprocess.DEVNULL, "
           "stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)")


def _cached(dispatcher) -> bool | None:
    """Whether numba's cache has an index for a kernel (None if that cannot be told)."""
    try:  # (numba's cache index file: not a public API, hence the fallback)
        return os.path.exists(dispatcher._cache._cache_file._index_path)
    except AttributeError:
        return None


def _cold() -> bool:
    """Whether neither the step loop nor the lateral kernels are in numba's cache yet."""
    from . import _longitudinal_kernels, lateral

    return all(_cached(d) is False for d in (_longitudinal_kernels.run_segment, lateral._run, lateral._newton))


def start() -> None:
    """On a cold cache, compile the lateral kernels in a background process."""
    if not sys.executable or not _cold():
        return
    try:
        subprocess.run([sys.executable, "-c", _LAUNCH, _COMPILE], stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL, timeout=30, check=False)
    except (OSError, subprocess.SubprocessError):  # no process to spare: compile here, as without it
        pass


def compile_lateral() -> None:
    """Compile (and cache) the lateral kernels by running them once, briefly, on a car of
    typical numbers: the calls the skidpad makes, so the argument types are theirs."""
    from . import lateral

    model = lateral.BicycleModel(mass=1800.0, yaw_inertia=2380.0, cg_a=1.3, cg_b=1.5, cornering_front=1290.0,
                                 cornering_rear=3000.0, aligning_front=30.0, aligning_rear=20.0, aligning_sign=1.0)
    lateral.steady_state(model, 20.0, 5.0)
    lateral.simulate(model, 20.0, 5.0, 1.0)
