"""Globally convergent Newton iteration for a static equilibrium, and parameter continuation.

The equations are the net static forces on the unknown coordinates x of a model under a
steady wind, scaled by a force F0 [N] (:class:`Equations`). :func:`newton` solves them
with the tangent stiffness as Jacobian (closed form for the extensible model, coloured
finite differences otherwise) and two safeguards:

- a backtracking (Armijo) line search on the merit 1/2 |f|^2 (or the largest imbalance
  max |f|, which lets a clipped Newton step through as in 0.1.0) with a cap on the largest
  coordinate move, so a step never makes the imbalance worse;
- a Levenberg-Marquardt shift when the Newton step is singular, not finite or not a
  descent direction: (J - mu s I) dx = -f with s = mean |diag J| and mu raised tenfold
  until a step is accepted, then lowered again. With slack elements the tangent stiffness
  of the nodes between them vanishes; the shift turns the step into a damped (pseudo-time)
  move along the net force there, so the iteration carries on instead of stopping.

Convergence is tested relative to the larger of F0 and the end forces of the current
state (so a line whose tension far exceeds its weight is tested against its tension):
max |force| <= tol * F. Stiff lines meet a round-off floor first -- an element force is
k times a difference of coordinates of size |r|, so it carries an error of about
eps k |r| -- and a state is accepted there only when Newton can no longer reduce the
imbalance; the floor counts loaded elements only, so a state with every element slack
never passes on it.

:func:`continuation` follows a solution along a parameter path p in [p0, 1] (the wind
scale, the axial stiffness, the tether length), steps doubling on success and halving on
failure.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Callable

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

EPS = np.finfo(float).eps
ROUND_OFF = 16.0  # round-off floor: ROUND_OFF * eps * k * |r| per loaded element [N]
MAX_SHIFT = 1e8  # largest Levenberg-Marquardt shift mu before a solve gives up


@dataclass
class Outcome:
    """Result of :func:`newton`: the last iterate and how the iteration ended."""

    x: np.ndarray
    error: float  # max |force| / F of the last iterate [-]
    iterations: int
    converged: bool


class Equations:
    """Scaled net static forces f(x) = F(q(x)) / F0 on the unknown coordinates x of ``model``.

    ``unknown`` indexes q; the other coordinates stay at ``q_fixed``. ``jacobian`` is a
    callable (model, q, wind) -> d(force)/dq [N/m] (sparse, all coordinates) or None for
    coloured finite differences. ``held_nodes`` are the nodes whose support forces enter
    the convergence scale; ``max_step`` [m] caps the largest coordinate move.
    """

    def __init__(self, model, wind, unknown, q_fixed, scale, max_step, held_nodes, jacobian=None,
                 differentiator=None):
        self.model, self.wind, self.unknown = model, wind, unknown
        self.q_fixed, self.scale, self.max_step = q_fixed, scale, max_step
        self.held_nodes = held_nodes
        self._jacobian, self._differentiator = jacobian, differentiator

    def full(self, x: np.ndarray) -> np.ndarray:
        q = self.q_fixed.copy()
        q[self.unknown] = x
        return q

    def residual(self, x: np.ndarray) -> np.ndarray:
        """f(x); infinite where the state has no forces (an element of zero length)."""
        try:
            return self.model.static_forces(self.full(x), self.wind)[self.unknown] / self.scale
        except ZeroDivisionError:
            return np.full(self.unknown.size, math.inf)

    def jacobian(self, x: np.ndarray) -> sp.csc_matrix:
        if self._jacobian is None:
            return sp.csc_matrix(self._differentiator(self.residual, x))
        k = self._jacobian(self.model, self.full(x), self.wind)
        return sp.csc_matrix(k[self.unknown][:, self.unknown] / self.scale)

    def limits(self, tol: float) -> tuple[float, float]:
        """(tolerance, round-off floor) on max |f| at the state last evaluated."""
        w = self.model.work
        support = float(np.max(np.abs(w.force[self.held_nodes]), initial=0.0))
        ratio = max(1.0, support / self.scale)
        loaded = w.tension != 0.0  # slack elements carry nothing, so add no round-off
        k = self.model.k[loaded] if loaded.any() and np.all(np.isfinite(self.model.k)) else np.zeros(0)
        extent = float(np.max(np.abs(w.r))) + float(np.max(self.model.l0))
        floor = ROUND_OFF * EPS * float(np.max(k, initial=0.0)) * extent / self.scale
        return tol * ratio, floor


def _max(f: np.ndarray) -> float:
    return float(np.max(np.abs(f))) if f.size else 0.0


def _step(jac: sp.csc_matrix, f: np.ndarray, shift: float) -> np.ndarray | None:
    """Solve (J - shift I) dx = -f; None when singular or not finite."""
    a = jac - shift * sp.identity(jac.shape[0], format="csc") if shift > 0.0 else jac
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", spla.MatrixRankWarning)
            dx = spla.spsolve(sp.csc_matrix(a), -f)
    except RuntimeError:
        return None
    return dx if np.all(np.isfinite(dx)) else None


def newton(eq: Equations, x: np.ndarray, *, tol: float, max_iterations: int) -> Outcome:
    """Solve f(x) = 0 from ``x`` (see the module docstring); at most ``max_iterations``
    Jacobian evaluations. Never raises on a failed solve: ``converged`` says."""
    x = np.asarray(x, float).copy()
    f = eq.residual(x)
    err = _max(f) if np.all(np.isfinite(f)) else math.inf
    if not math.isfinite(err):
        return Outcome(x, err, 0, False)
    mu = 0.0
    stalled = False
    for it in range(max_iterations):
        limit, floor = eq.limits(tol)
        if err <= limit or (stalled and err <= floor):
            return Outcome(x, err, it, True)
        jac = eq.jacobian(x)
        size = float(np.mean(np.abs(jac.diagonal()))) or 1.0 / eq.max_step
        phi = float(f @ f)
        accepted = None
        while accepted is None and mu <= MAX_SHIFT:
            dx = _step(jac, f, mu * size)
            if dx is not None:
                biggest = _max(dx)
                if biggest > eq.max_step:
                    dx *= eq.max_step / biggest
                alpha = 1.0
                while alpha >= 1e-4:
                    x_new = x + alpha * dx
                    f_new = eq.residual(x_new)
                    sufficient = 1.0 - 1e-4 * alpha  # Armijo, on either merit: |f|^2 or max |f|
                    if np.all(np.isfinite(f_new)) and (float(f_new @ f_new) <= sufficient * phi
                                                       or _max(f_new) < sufficient * err):
                        accepted = alpha
                        break
                    alpha *= 0.5
            if accepted is None:
                if err <= floor:  # round-off: nothing reduces the imbalance any further
                    return Outcome(x, err, it + 1, True)
                mu = max(10.0 * mu, 1e-6)
        if accepted is None:
            return Outcome(x, err, it + 1, False)
        err_new = _max(f_new)
        stalled = err_new > 0.5 * err
        x, f, err = x_new, f_new, err_new
        if accepted == 1.0:
            mu = 0.0 if mu < 1e-5 else 0.01 * mu
    limit, floor = eq.limits(tol)
    return Outcome(x, err, max_iterations, err <= limit or (stalled and err <= floor))


@dataclass
class ContinuationPath:
    """Where :func:`continuation` got: the last good parameter value and solution."""

    x: np.ndarray
    reached: float
    error: float
    iterations: int
    steps: list  # [(parameter, error, iterations, converged)]


def continuation(solve: Callable[[np.ndarray, float], Outcome], x: np.ndarray, start: float,
                 *, first_step: float = 1.0, min_step: float = 1e-3, secant: bool = False,
                 max_iterations: int | None = None) -> ContinuationPath:
    """Follow ``solve(x, p)`` (an :class:`Outcome`; ``x`` converged at ``start``) from p =
    ``start`` to 1. Each step starts from the last solution, or with ``secant`` from the
    secant predictor through the last two (for a path along which the solution moves
    smoothly, e.g. the tether length); steps double on success and halve on failure down
    to ``min_step``; the path is abandoned once its steps have used ``max_iterations``."""
    reached, step, error, total, steps = start, first_step, 0.0, 0, []
    previous = None  # (parameter, solution) before the last one
    while reached < 1.0:
        target = min(1.0, reached + step)
        guess = x
        if secant and previous is not None:
            guess = x + (x - previous[1]) * ((target - reached) / (reached - previous[0]))
        out = solve(guess, target)
        total += out.iterations
        steps.append((target, out.error, out.iterations, out.converged))
        if out.converged:
            previous = (reached, x)
            x, reached, error = out.x, target, out.error
            step = min(1.0, 2.0 * step)
        else:
            step *= 0.5
            if step < min_step:
                break
        if max_iterations is not None and total >= max_iterations:
            break
    return ContinuationPath(x, reached, error, total, steps)
