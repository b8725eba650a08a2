"""Static equilibrium under the steady wind (docs/steady-state.md).

:func:`solve_steady` finds the rest state of a model: the net static force on every free
coordinate (velocities zero, gusts removed) is solved by the globally convergent Newton
iteration of :mod:`tetherdyn.numerics.equilibrium` (line search, Levenberg-Marquardt shift through
slack states, a convergence test relative to the line's weight and end forces). Starts,
in order, the first that converges wins:

1. a given state;
2. for a balloon over a held base, the continuous cable of :mod:`tetherdyn.solvers.shooting`
   sampled at the nodes (within O(1/N^2) of the answer), allowed to hang in a U below
   the balloon when it cannot otherwise reach the base;
3. the straight no-wind line (bulging to the side its net distributed load pushes it:
   down for a heavy line, up for a buoyant one), with continuation in wind speed;
4. the same line with a soft tether, continuation in axial stiffness EA from soft to
   true, then in wind (very stiff and near-taut lines);
5. for a balloon over a held base, a shorter tether (the suspended load the balloon
   carries) solved by 1-3 and continuation in length (long tethers whose lower part
   nears the sea surface, with no still-air equilibrium to start from).

A ship base is held at ``base.position``; the steady thrust that holds it, the opposite
of the tether's horizontal pull, is returned (``SteadyState.thrust``).

The report users read off a steady state, and the length search for a target altitude:
:mod:`tetherdyn.analysis.steady_report`.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from tetherdyn.environment.wind import WindField
from tetherdyn.model.end_forces import top_nodes
from tetherdyn.model.extensible import TetherModel
from tetherdyn.numerics.differences import SparseDifferentiator
from tetherdyn.numerics.equilibrium import Equations, Outcome, continuation, newton
from tetherdyn.physics.stresses import axial_stress, bending_stress, longitudinal_stress
from tetherdyn.scenarios.schema.ends import BaseKind, TopKind
from tetherdyn.scenarios.schema.scenario import Scenario
from tetherdyn.solvers.shooting import solve_cable

HELD_BASES = (BaseKind.fixed, BaseKind.prescribed, BaseKind.ship)
SOFT_STRAIN = 0.05  # strain of the force scale on the soft tether that starts the EA continuation
STEP_ITERATIONS = 60  # Newton iterations allowed for one continuation step in wind or length (0.1.0: 60)
EA_STEP_ITERATIONS = 30  # ... and in stiffness (a near-taut line's shape moves with EA)
PATH_ITERATIONS = 4  # one continuation path may use this many times max_iterations
SHORTER = (0.9, 0.8, 0.7, 0.5)  # tether length fractions tried to start the length continuation
NOT_FOUND = "no steady state found: "  # start of the message of a failed solve
FIRST_LENGTH_STEP = 1.0 / 32.0  # first length step, a fraction of the way to the full length


@dataclass
class SteadyState:
    """Result of :func:`solve_steady`: the equilibrium and how it was reached."""

    q: np.ndarray  # free coordinates [m]
    positions: np.ndarray  # (n_nodes, 3) [m]
    tension: np.ndarray  # (N,) element tensions [N]
    converged: bool
    residual: float  # max |net force| / force scale [-]
    iterations: int
    message: str
    wind_scale_reached: float = 1.0
    history: list = field(default_factory=list)  # [(start, parameter, residual, iterations, ok)]
    thrust: np.ndarray = field(default_factory=lambda: np.zeros(3))  # N, holding a ship base
    start: str = "straight"  # start that converged: given, cable, straight, soft or shorter
    force_scale: float = 1.0  # N, the residual's reference (weight, lift or end force)

    @property
    def state(self) -> np.ndarray:
        """Full state vector [q, 0]."""
        return np.concatenate([self.q, np.zeros_like(self.q)])


def straight_configuration(model: TetherModel, stretch: float | None = None) -> np.ndarray:
    """Node positions (n_nodes, 3) of the straight, no-wind starting guess.

    A hanging tether (free bottom) hangs down from its pinned top; a tether from a
    base rises vertically (balloon or free top); between a base and a pinned top it
    runs straight, or bulges in a parabola when the supports are closer than its
    length: downwards for a line whose net distributed load (weight less buoyancy)
    points down, upwards for a buoyant one. Vertical lines are stretched by the tension
    of their own loads (weight, buoyancy, balloon lift), which makes them the still-air
    equilibrium for uniform air; a line between supports by the strain |w| L / EA of its
    net weight (so no element starts slack); ``stretch`` imposes one uniform strain instead.
    """
    sc = model.scenario
    hanging = sc.base.kind is BaseKind.free
    vertical = hanging or sc.top.kind is not TopKind.pinned
    strain = np.full(model.n_nodes - 1, 0.0 if stretch is None else stretch)
    r = _line(model, strain, 1.0)
    if vertical and (stretch is not None or not np.isfinite(model.tether.axial_rigidity)):
        return r
    model.static_forces(model.pack(r)[: model.n_dof], model.wind_field.scaled(0.0))
    load = model.work.force[:, 2]  # N, vertical loads at rest (unstretched: no tension)
    if not vertical:
        # a line between supports: bulge along its net load, stretched by |w| L / EA
        side = 1.0 if load.sum() > 0.0 else -1.0
        if stretch is None and np.isfinite(model.tether.axial_rigidity):
            strain[:] = abs(load.sum()) / model.tether.axial_rigidity
        return _line(model, strain, side)
    tension = -np.cumsum(load)[:-1] if hanging else np.cumsum(load[::-1])[::-1][1:]
    strain = np.maximum(tension, 0.0) / model.tether.axial_rigidity + 1e-12
    return _line(model, strain, 1.0)


def _line(model: TetherModel, strain: np.ndarray, side: float) -> np.ndarray:
    sc = model.scenario
    arc = np.concatenate([[0.0], np.cumsum(model.l0 * (1.0 + strain))])
    base = np.asarray(sc.base.position, float)
    r = np.zeros((model.n_nodes, 3))
    if sc.base.kind is BaseKind.free:
        top = np.asarray(sc.top.position, float)
        r[:] = top
        r[:, 2] = top[2] - (arc[-1] - arc)
        return r
    if sc.top.kind is not TopKind.pinned:
        r[:] = base
        r[:, 2] = base[2] + arc
        return r
    top = np.asarray(sc.top.position, float)
    span = np.linalg.norm(top - base)
    s = arc / arc[-1]
    r[:] = base + np.outer(s, top - base)
    if span < arc[-1]:
        r[:] = _sagging(base, top, arc, side)
    return r


def _sagging(base: np.ndarray, top: np.ndarray, arc: np.ndarray, side: float) -> np.ndarray:
    """Nodes along a parabola r(p) = base + p (top - base) + 4 side h p (1 - p) e_z between
    the supports (side -1: sagging, +1: bulging up), no element shorter than its share of
    ``arc``: the nodes are placed at the arc lengths ``arc`` of a parabola of that length
    (h by bisection), then once more on a longer one so that the chords, shorter than the
    arcs where the line curves, are not."""
    from scipy import optimize  # noqa: PLC0415

    p = np.linspace(0.0, 1.0, 4001)
    chord = top - base

    def place(total):
        def curve(h):
            pts = base + np.outer(p, chord)
            pts[:, 2] += 4.0 * side * h * p * (1.0 - p)
            return pts, np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])

        h = optimize.brentq(lambda h: curve(h)[1][-1] - total, 0.0, total)
        pts, along = curve(h)
        at = arc * (total / arc[-1])
        return np.column_stack([np.interp(at, along, pts[:, a]) for a in range(3)])

    r = place(arc[-1])
    shortfall = np.max(np.diff(arc) / np.linalg.norm(np.diff(r, axis=0), axis=1))
    return place(arc[-1] * shortfall) if shortfall > 1.0 else r


def _force_scale(model: TetherModel) -> float:
    """N: the larger of the tether's weight plus balloon mass and the balloon's sea-level lift."""
    weight = model.tether.mass_per_length * model.tether.length * model.gravity
    lift = 0.0
    if model.balloon is not None:
        weight += model.balloon.mass * model.gravity
        lift = model.balloon.volume * 1.225 * model.gravity
    return max(weight, lift, 1e-12)


def held_coordinates(model: TetherModel) -> np.ndarray:
    """Indices into q held fixed in the steady solve: a ship's x, y (it is held by thrust)."""
    if not model.is_ship:
        return np.zeros(0, dtype=np.int64)
    return model.dof[0, :2][model.dof[0, :2] >= 0].astype(np.int64)


def has_closed_form(model) -> bool:
    """True for the extensible model, whose tangent matrices :mod:`closed_form` derives."""
    return type(model) is TetherModel and math.isfinite(model.tether.axial_rigidity)


def _balloon_over_held_base(model: TetherModel) -> bool:
    sc = model.scenario
    return sc.top.kind is TopKind.balloon and sc.base.kind in HELD_BASES


def _cable_guess(model: TetherModel, wind: WindField) -> np.ndarray | None:
    """q sampled from the continuous cable (balloon over a held base), or None."""
    if not _balloon_over_held_base(model):
        return None

    cable = solve_cable(model.scenario, wind=wind, rtol=1e-7)
    if not cable.converged:  # a cable hanging in a U below the balloon, taut throughout?
        cable = solve_cable(model.scenario, wind=wind, rtol=1e-7, hanging=True)
    if not cable.converged:
        return None
    s = np.concatenate([[0.0], np.cumsum(model.l0)])
    r = cable.position(s)
    return model.pack(r)[: model.n_dof]


def _stiffness_jacobian(model, q, wind):
    from tetherdyn.numerics.tangent import tangent_matrices  # noqa: PLC0415

    return -tangent_matrices(model, q, wind, stiffness_only=True).K


class _Problem:
    """The steady equations of one model: unknowns, held coordinates, scale, tolerance."""

    def __init__(self, model: TetherModel, wind: WindField, tol: float, max_iterations: int):
        self.model, self.wind, self.tol, self.max_iterations = model, wind, tol, max_iterations
        nd = model.n_dof
        self.held = held_coordinates(model)
        self.unknown = np.setdiff1d(np.arange(nd), self.held)
        self.scale = _force_scale(model)
        element = max(model.tether.element_length, 1e-6)
        self.max_step = 5.0 * element  # m, largest Newton move of one coordinate
        self.straight = model.pack(straight_configuration(model))[:nd]
        self.q_fixed = self.straight.copy()
        if self.held.size:
            self.q_fixed[self.held] = np.asarray(model.scenario.base.position, float)[: self.held.size]
        self.held_nodes = np.concatenate([model.base_nodes(), top_nodes(model)])
        self.analytic = has_closed_form(model)
        self.differentiator = None
        if not self.analytic:
            pattern = model.jacobian_sparsity()[nd:, :nd][self.unknown][:, self.unknown]
            self.differentiator = SparseDifferentiator(pattern, np.full(self.unknown.size, element),
                                                       rel_step=1e-7)

    def equations(self, model: TetherModel, wind_scale: float) -> Equations:
        wind = self.wind if wind_scale == 1.0 else self.wind.scaled(wind_scale)
        return Equations(model, wind, self.unknown, self.q_fixed, self.scale, self.max_step,
                         self.held_nodes, _stiffness_jacobian if self.analytic else None,
                         self.differentiator)

    def step_budget(self, iterations: int) -> int:
        """Newton iterations for one continuation step: ``iterations``, within the budget."""
        return min(self.max_iterations, iterations)

    def x_of(self, q: np.ndarray) -> np.ndarray:
        return np.asarray(q, float)[self.unknown]

    def solve(self, x, *, model=None, wind_scale=1.0, budget=None) -> Outcome:
        return newton(self.equations(model or self.model, wind_scale), x, tol=self.tol,
                      max_iterations=budget or self.max_iterations)


def _soft(model: TetherModel, factor: float) -> TetherModel:
    """The model with its axial stiffness EA scaled by ``factor`` (same arrays otherwise)."""
    return dataclasses.replace(model, k=model.k * factor, work=None)


class _Attempts:
    """Runs the starts of :func:`solve_steady` and keeps their history."""

    def __init__(self, problem: _Problem, min_step: float):
        self.p, self.min_step = problem, min_step
        self.path_budget = PATH_ITERATIONS * problem.max_iterations  # one continuation path
        self.history: list = []
        self.iterations = 0
        self.best = (-1.0, math.inf, None)  # (wind fraction reached, residual, x)
        self.notes: list[str] = []

    def _log(self, start, parameter, out: Outcome):
        self.iterations += out.iterations
        self.history.append((start, float(parameter), float(out.error), out.iterations,
                             bool(out.converged)))

    def direct(self, start: str, x) -> Outcome | None:
        out = self.p.solve(x)
        self._log(start, 1.0, out)
        if not out.converged:
            self.notes.append(f"{start} start: residual {out.error:.2e} after {out.iterations} iterations")
        return out if out.converged else None

    def wind(self, start: str, x, at_zero: Outcome | None = None) -> Outcome | None:
        """Continuation in wind speed from x (a no-wind equilibrium when ``at_zero``)."""
        if at_zero is None:
            at_zero = self.p.solve(x, wind_scale=0.0)
            self._log(start, 0.0, at_zero)
            if not at_zero.converged:
                self.notes.append(f"{start} start: no still-air equilibrium (residual "
                                  f"{at_zero.error:.2e})")
                return None
        path = continuation(lambda z, s: self.p.solve(z, wind_scale=s,
                                                      budget=self.p.step_budget(STEP_ITERATIONS)),
                            at_zero.x, 0.0, min_step=self.min_step, max_iterations=self.path_budget)
        self._record(start, path, "wind")
        if path.reached < 1.0:
            if path.reached > self.best[0]:
                self.best = (path.reached, path.error, path.x)
            self.notes.append(f"{start} start: wind continuation stopped at {path.reached:.3f} "
                              "of the steady wind")
            return None
        return Outcome(path.x, path.error, path.iterations, True)

    def _record(self, start, path, what):
        for target, error, its, ok in path.steps:
            self.iterations += its
            self.history.append((f"{start} ({what})", target, error, its, ok))

    def stiffness(self, x) -> Outcome | None:
        """Soft tether, EA raised geometrically to its true value, then the wind."""
        model = self.p.model
        ea = model.tether.axial_rigidity
        factor = min(1.0, self.p.scale / (SOFT_STRAIN * ea))
        if factor >= 1.0:
            return None
        first = self.p.solve(x, model=_soft(model, factor), wind_scale=0.0)
        self._log("soft", factor, first)
        if not first.converged:
            self.notes.append(f"soft start: residual {first.error:.2e} at EA x {factor:.2g}")
            return None
        decades = -math.log10(factor)
        path = continuation(
            lambda z, s: self.p.solve(z, model=_soft(model, factor ** (1.0 - s)) if s < 1.0 else model,
                                      wind_scale=0.0, budget=self.p.step_budget(EA_STEP_ITERATIONS)),
            first.x, 0.0, first_step=min(1.0, 1.0 / decades), min_step=self.min_step,
            max_iterations=self.path_budget)
        self._record("soft", path, "EA")
        if path.reached < 1.0:
            self.notes.append(f"soft start: EA continuation stopped at EA x "
                              f"{factor ** (1.0 - path.reached):.3g}")
            return None
        return self.wind("soft", path.x, at_zero=Outcome(path.x, path.error, 0, True))

    def length(self) -> Outcome | None:
        """A shorter tether solved first, then its length raised to the true one."""
        from tetherdyn.model.build import build_model  # noqa: PLC0415

        model = self.p.model
        full = model.tether.length
        for fraction in SHORTER:
            short = build_model(with_length(model.scenario, fraction * full), model.wind_field)
            st = solve_steady(short, tol=self.p.tol, max_iterations=self.p.max_iterations,
                              wind_field=self.p.wind, continuation=False)
            self.iterations += st.iterations
            self.history.append((f"shorter ({st.start})", fraction, st.residual, st.iterations,
                                 st.converged))
            if st.converged:
                break
        else:
            self.notes.append(f"shorter start: no steady state down to {SHORTER[-1]:g} of the length")
            return None

        def at(z, s):
            budget = self.p.step_budget(STEP_ITERATIONS)
            if s >= 1.0:
                return self.p.solve(z, budget=budget)
            length = full * (fraction + s * (1.0 - fraction))
            longer = build_model(with_length(model.scenario, length), model.wind_field)
            return self.p.solve(z, model=longer, budget=budget)

        path = continuation(at, self.p.x_of(st.q), 0.0, first_step=FIRST_LENGTH_STEP,
                            min_step=self.min_step, secant=True, max_iterations=self.path_budget)
        self._record("shorter", path, "length")
        if path.reached < 1.0:
            self.notes.append(f"shorter start: length continuation stopped at "
                              f"{full * (fraction + path.reached * (1.0 - fraction)):.6g} m")
            return None
        return Outcome(path.x, path.error, path.iterations, True)


def solve_steady(model: TetherModel, q0: np.ndarray | None = None, *, tol: float = 1e-10,
                 max_iterations: int = 100, min_wind_step: float = 1e-3,
                 wind_field: WindField | None = None, cable_guess: bool = True,
                 continuation: bool = True) -> SteadyState:
    """Equilibrium of ``model`` under its steady wind profile (no gusts).

    ``tol`` bounds max |net force| relative to the larger of the tether's weight plus the
    balloon's mass, the balloon's sea-level lift (:func:`_force_scale`) and the end forces
    (:mod:`tetherdyn.numerics.equilibrium`). ``max_iterations`` caps the Newton iterations of one
    start (a continuation step gets at most ``STEP_ITERATIONS``); ``min_wind_step`` is the
    smallest continuation step (a fraction of the path). ``wind_field`` replaces the
    model's wind (its gusts are dropped); ``cable_guess = False`` skips the
    continuous-cable start, ``continuation = False`` the stiffness and length
    continuations (starts 4 and 5 of the module docstring). Raises nothing: a failed
    solve returns ``converged=False`` with a message saying how far each start got.
    """
    steady_wind = (wind_field or model.wind_field).without_gusts()
    problem = _Problem(model, steady_wind, tol, max_iterations)
    attempts = _Attempts(problem, min_wind_step)

    def starts():
        if q0 is not None:
            yield "given", lambda: attempts.direct("given", problem.x_of(q0))
        if cable_guess:
            cable = _cable_guess(model, steady_wind)
            if cable is not None:
                yield "cable", lambda: attempts.direct("cable", problem.x_of(cable))
        straight = problem.x_of(problem.straight)
        soft = continuation and problem.analytic
        yield "straight", lambda: attempts.wind("straight", straight)
        if soft:
            yield "soft", lambda: attempts.stiffness(straight)
        if continuation and _balloon_over_held_base(model) and type(model) is TetherModel:
            yield "shorter", attempts.length

    start, out = "straight", None
    for start, run in starts():
        out = run()
        if out is not None:
            break
    converged = out is not None
    if converged:
        x, reached = out.x, 1.0
        message = f"converged in {attempts.iterations} Newton iterations from the {start} start"
    else:
        reached, _, x = attempts.best
        if x is None:
            x, reached = problem.x_of(problem.straight), 0.0
        hint = ("the balloon may be blown down, or the tether too long or too heavy for its lift"
                if model.balloon is not None else "the line may be too long or too heavy for "
                "its supports")
        message = f"{NOT_FOUND}{'; '.join(attempts.notes)} ({hint})"
    q = problem.equations(model, 1.0).full(x)
    net = model.static_forces(q, steady_wind)[problem.unknown]
    thrust = np.zeros(3)
    if model.is_ship:
        thrust[:2] = -model.work.force[0, :2]
    support = float(np.max(np.abs(model.work.force[problem.held_nodes]), initial=0.0))
    force_scale = max(problem.scale, support)
    residual = float(np.max(np.abs(net), initial=0.0) / force_scale)
    if converged:
        message += f", residual {residual:.2e} of {force_scale:.4g} N"
    y = np.concatenate([q, np.zeros_like(q)])
    model.rhs_into(0.0, y, np.empty_like(y), steady_wind)
    return SteadyState(q=q, positions=model.work.r.copy(), tension=model.work.tension.copy(),
                       converged=bool(converged),
                       residual=residual,
                       iterations=int(attempts.iterations), message=message,
                       wind_scale_reached=float(max(reached, 0.0)), history=attempts.history,
                       thrust=thrust, start=start, force_scale=float(force_scale))


def as_scenario(source) -> Scenario:
    """A Scenario from a Scenario, a built-in name or a TOML path."""
    if isinstance(source, Scenario):
        return source
    from tetherdyn.scenarios.loader import load_scenario  # noqa: PLC0415

    return load_scenario(source)


def stresses(model: TetherModel, tension: np.ndarray, moment: np.ndarray):
    """(axial per element, bending per node, longitudinal per element) [Pa] at rest.

    Axial T / A_wall; bending fibre stress |M| (d/2) / I; longitudinal = axial plus the
    larger bending stress of the element's two end nodes (the results' definition).
    """
    tp = model.tether
    axial = axial_stress(tension, tp.wall_area)
    bending = (bending_stress(moment, tp.outer_diameter, tp.second_moment)
               if tp.rotational_stiffness > 0 else np.zeros(model.n_nodes))
    return axial, bending, longitudinal_stress(axial, bending)


def with_length(scenario: Scenario, length: float) -> Scenario:
    """A copy of ``scenario`` with ``tether.length = length`` (other keys unchanged)."""
    sc = scenario.model_copy(deep=True)
    sc.tether.length = float(length)
    sc._source_dir = scenario.source_dir
    return sc
