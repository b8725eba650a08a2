"""The energy method: both tether models derived again by Lagrange's equations (sympy).

An independent route to the equations of motion of the Newtonian code in
:mod:`tetherdyn.model.extensible` and :mod:`tetherdyn.model.chain`, for small element counts, with
a balloon at the top and the base fixed at the origin (docs/energy-method.md)::

    system = lagrangian_system("chain", 3)
    qdd = system.accelerations(q, u, p)           # generalised accelerations
    a = system.node_accelerations(q, u, qdd, p)   # (N+1, 3) [m/s^2]

``p`` is the parameter vector in the order of :data:`PARAMETERS`; ``q`` are two
angles per link (chain) or the Cartesian coordinates of nodes 1..N (extensible).
The derivation is cached on disk (:mod:`tetherdyn.energy.cache`).
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Callable

import numpy as np

from tetherdyn.energy.cache import load
from tetherdyn.energy.derive import PARAMETERS

__all__ = ["PARAMETERS", "LagrangianSystem", "lagrangian_system"]


@dataclass(frozen=True)
class LagrangianSystem:
    """Numeric functions of one derived system (``kind`` "chain" or "extensible", N = n)."""

    kind: str
    n: int
    functions: dict[str, Callable[..., np.ndarray]]

    def accelerations(self, q, u, p) -> np.ndarray:
        """du/dt from M du/dt = h + J^T F_drag (rad/s^2 or m/s^2)."""
        f = self.functions
        r, v = self.node_positions(q, p), self.node_velocities(q, u, p)
        drag = f["drag"](r.ravel(), v.ravel(), p).ravel()
        rhs = f["h"](q, u, p).ravel() + f["jacobian"](q, p).T @ drag
        return np.linalg.solve(f["mass"](q, p), rhs)

    def node_positions(self, q, p) -> np.ndarray:
        """r_i (N+1, 3) [m]."""
        return self.functions["positions"](q, p)

    def node_velocities(self, q, u, p) -> np.ndarray:
        """v_i = J u (N+1, 3) [m/s]."""
        return (self.functions["jacobian"](q, p) @ np.asarray(u, float)).reshape(-1, 3)

    def node_accelerations(self, q, u, qdd, p) -> np.ndarray:
        """a_i = J du/dt + (dJ/dt) u (N+1, 3) [m/s^2]."""
        f = self.functions
        return (f["jacobian"](q, p) @ np.asarray(qdd, float)
                + f["convective"](q, u, p).ravel()).reshape(-1, 3)

    def applied_forces(self, r, v, p) -> np.ndarray:
        """Drag, weight and buoyancy on each node (N+1, 3) [N] (no tether forces)."""
        return self.functions["applied"](np.ravel(r), np.ravel(v), p)


@lru_cache(maxsize=None)
def lagrangian_system(kind: str, n: int) -> LagrangianSystem:
    """The derived ``kind`` ("chain" or "extensible") system with ``n`` elements."""
    return LagrangianSystem(kind, n, load(kind, n))
