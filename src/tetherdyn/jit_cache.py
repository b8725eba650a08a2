"""The numba kernels' on-disk cache: whether a command must compile, and how long it took.

numba compiles an ``@njit(cache=True)`` function at its first call and keeps the machine
code in its cache folder (``__pycache__`` beside the source, or ``NUMBA_CACHE_DIR``); later
processes load it from there. The cache is empty after an install (``make .venv`` fills
it with ``tetherdyn warm-up``) and stale after the source changes. :func:`cold_kernels`
reads numba's index of each kernel to tell, before any work starts, which would compile;
:class:`Stopwatch` keeps the time spent compiling or loading kernels during a run apart,
so that the real-time factor can leave it out.
"""
from __future__ import annotations

import importlib
import time
from dataclasses import dataclass
from typing import Sequence

from numba.core import event

# The kernels at the top of the main paths (module, name): each one's cached code holds
# the kernels it calls, so these tell whether a path compiles.
MODEL_KERNELS = (("tetherdyn.model.extensible", "evaluate"),
                 ("tetherdyn.numerics.jacobian", "acceleration_jacobian_analytic"))
RUN_KERNELS = (*MODEL_KERNELS, ("tetherdyn.numerics.radau_kernels", "advance"))
CHAIN_KERNELS = (("tetherdyn.physics.chain", "link_tensions"),)
COMPILE_ESTIMATE = "45-100 s on 2 cores"  # measured with an empty cache (docs/performance.md)


def cold_kernels(kernels: Sequence[tuple[str, str]]) -> list[str]:
    """Names ``module.name`` of the ``kernels`` whose cache holds no compiled code for the
    current source (no index file, another numba version, or a changed source file)."""
    cold = []
    for module, name in kernels:
        dispatcher = getattr(importlib.import_module(module), name, None)
        if getattr(dispatcher, "signatures", True):  # loaded in this process, or not numba's
            continue
        index = getattr(getattr(dispatcher, "_cache", None), "_cache_file", None)
        if index is None or not index._load_index():  # numba's own freshness check
            cold.append(f"{module}.{name}")
    return cold


def compile_notice(kernels: Sequence[tuple[str, str]]) -> str | None:
    """One line announcing the compilation the ``kernels`` need, or None if they are cached."""
    cold = cold_kernels(kernels)
    if not cold:
        return None
    return (f"compiling the numba kernels ({len(cold)} of {len(kernels)} not in the cache; "
            f"first use only, about {COMPILE_ESTIMATE}; `tetherdyn warm-up` does it ahead)")


_LISTENER = None  # numba's timing listener of the compiler lock, installed on first use


def compile_seconds() -> float:
    """Wall time [s] this process has spent inside numba's compiler lock (compiling, or
    loading from the cache) since the first call of this function."""
    global _LISTENER
    if _LISTENER is None:
        _LISTENER = event.TimingListener()
        event.register("numba:compiler_lock", _LISTENER)
    return _LISTENER.duration if _LISTENER.done else 0.0


@dataclass(frozen=True)
class Stopwatch:
    """Wall clock of an integration that keeps numba's compile/load time apart."""

    wall0: float
    compile0: float

    @classmethod
    def start(cls) -> "Stopwatch":
        return cls(time.perf_counter(), compile_seconds())

    def split(self) -> tuple[float, float]:
        """(wall time without compiling, compile/load time) [s] since the start."""
        compiled = compile_seconds() - self.compile0
        return time.perf_counter() - self.wall0 - compiled, compiled
