"""Time integration of a scenario: solver choice, sampling, failure capture, results.

Two integrators, one contract (samples at ``output_interval``, every accepted step
checked -- finite state, element strain within limits --, progress reported, the
samples written so far kept in the :class:`IntegrationError` when something fails):

* the native Radau IIA of this module (the default for the extensible model): the whole
  step loop compiled with numba, with the analytic banded Jacobian of
  :mod:`tetherdyn.jacobian` and banded LU factorisations, entering Python only at
  segment boundaries and about every 0.1 s of work (progress, checkpoints, Ctrl-C; docs/performance.md);
* a SciPy solver object stepped by hand (BDF, Radau, LSODA, RK45, DOP853), with the
  model's sparse Jacobian pattern for the implicit ones; used when requested, and for
  models with a right-hand side of their own (the inextensible chain).

See :func:`choose_solver` for how ``solver = "auto"`` decides.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Protocol

import numpy as np
from numba import njit
from scipy import integrate

from . import __version__
from .environment.wind import air_wind_xyz
from .errors import IntegrationError, ScenarioError
from .end_forces import end_force_series
from .io.checkpoint import PREFIX, Checkpoint
from .io.results import build_dataset, read_dataset, write_dataset
from .jit_cache import Stopwatch
from .lift import check_lift, lift_balance
from .jacobian import (acceleration_jacobian_analytic, analytic_jacobian_work, band_half_width,
                       band_lu_factor, band_lu_solve)
from .model import TetherModel, build_model, evaluate
from .scenarios.schema import Scenario, Solver
from .steady import as_scenario, solve_steady, straight_configuration

SOLVER_CLASSES = {
    Solver.bdf: integrate.BDF,
    Solver.radau: integrate.Radau,
    Solver.lsoda: integrate.LSODA,
    Solver.rk45: integrate.RK45,
    Solver.dop853: integrate.DOP853,
}
IMPLICIT = (Solver.bdf, Solver.radau, Solver.lsoda)
MAX_STRAIN = 0.5  # an element stretched by more than this has blown up
MIN_LENGTH_FRACTION = 1e-3  # an element shorter than this fraction of l has collapsed


@dataclass
class SolverChoice:
    method: Solver
    reason: str
    fastest_axial_frequency: float  # rad/s, highest element mode estimate
    explicit_step_limit: float  # s, stability bound of an explicit RK step
    native: bool = False  # True: the compiled Radau IIA of this module, else SciPy's solver


@dataclass
class Samples:
    """Growing lists of what is recorded at each output time."""

    time: list = field(default_factory=list)
    position: list = field(default_factory=list)
    velocity: list = field(default_factory=list)
    tension: list = field(default_factory=list)
    moment: list = field(default_factory=list)
    base_force: list = field(default_factory=list)
    wind: list = field(default_factory=list)
    thrust: list = field(default_factory=list)


@dataclass
class SimulationResult:
    dataset: object  # xarray.Dataset
    status: str
    message: str
    summary: dict
    final_state: np.ndarray
    model: TetherModel


def choose_solver(model: TetherModel, requested: Solver) -> SolverChoice:
    """Pick the integrator (``solver = "auto"``), or honour the scenario's choice.

    The extensible model (:class:`TetherModel` itself) gets the native Radau IIA of this
    module: implicit, order 5, L-stable, with the analytic banded Jacobian and banded LU in
    compiled code. It was the fastest on every case measured, stiff or not, at equal or better
    accuracy than SciPy's BDF, Radau, LSODA and DOP853 (docs/performance.md); requesting
    ``radau`` selects it too. Other models (the inextensible chain, whose right-hand side is
    not the extensible kernel) keep the SciPy rule: the fastest axial element mode is about
    omega = 2 sqrt(k / m_node); an explicit Runge-Kutta step must stay below ~3/omega. If
    that bound is above a tenth of the output interval the problem is not stiff and DOP853
    is cheaper; otherwise BDF with the sparse Jacobian pattern.
    """
    m_min = float(np.min(model.node_mass[model.node_mass > 0]))
    k_max = float(np.max(model.k)) if np.all(np.isfinite(model.k)) else math.inf
    omega = 2.0 * math.sqrt(k_max / m_min) if math.isfinite(k_max) else math.inf
    dt_explicit = 3.0 / omega if omega > 0 else math.inf
    if requested is not Solver.auto:
        native = requested is Solver.radau and native_supported(model)
        return SolverChoice(requested, "requested in the scenario" + (
            " (native Radau IIA, banded Jacobian)" if native else ""), omega, dt_explicit, native)
    interval = model.scenario.simulation.output_interval
    stiff = dt_explicit <= 0.1 * interval
    if native_supported(model):
        what = (f"stiff: axial modes up to {omega:.3g} rad/s limit an explicit step to "
                f"{dt_explicit:.3g} s" if stiff else
                f"not stiff (explicit step limit {dt_explicit:.3g} s)")
        return SolverChoice(Solver.radau, f"{what}; native Radau IIA (order 5, L-stable) with the "
                            "analytic banded Jacobian", omega, dt_explicit, True)
    if not stiff:
        return SolverChoice(Solver.dop853, f"not stiff: explicit step limit {dt_explicit:.3g} s "
                            f"> 0.1 x output interval", omega, dt_explicit)
    return SolverChoice(Solver.bdf, f"stiff: axial modes up to {omega:.3g} rad/s limit an explicit "
                        f"step to {dt_explicit:.3g} s", omega, dt_explicit)


def segment_boundaries(model: TetherModel, t_end: float, controller=None) -> np.ndarray:
    """Times [s] where the integrator restarts: control updates and the start and end of
    every gust (so that an adaptive step grown on a quiet state cannot jump over a gust)."""
    times = [0.0, t_end]
    if controller is not None:
        times.extend(np.arange(0.0, t_end, controller.interval))
    for gust in model.scenario.environment.gusts:
        times.extend([gust.start, gust.start + gust.duration])
    motion = model.scenario.base.motion  # and where a prescribed base starts and stops moving
    if motion is not None:
        if motion.kind == "harmonic":
            times.append(motion.start)
        elif getattr(model, "motion_table", None) is not None and model.motion_table.size:
            times.extend([float(model.motion_table[0, 0]), float(model.motion_table[-1, 0])])
    times = np.unique(np.asarray(times))
    return times[(times >= 0.0) & (times <= t_end)]


def segment_max_step(model: TetherModel, t0: float, t1: float) -> float:
    """Largest step [s] inside the segment [t0, t1] between two :func:`segment_boundaries`:
    a tenth of the shortest gust blowing there, 1/20 of the base motion's period once it has
    started, the model's ``step_limit()``; no bound between gusts (no step crosses a segment
    boundary, so none can jump over a gust). The native integrator's per-segment form of
    :func:`max_step`."""
    limits = [np.inf]
    mid = 0.5 * (t0 + t1)
    limits.extend(0.1 * g.duration for g in model.scenario.environment.gusts
                  if g.start <= mid <= g.start + g.duration)
    motion = model.scenario.base.motion
    if motion is not None and motion.kind == "harmonic" and mid >= motion.start:
        limits.append(motion.period / 20.0)
    table = getattr(model, "motion_table", None)
    if motion is not None and motion.kind == "table" and table[0, 0] <= mid <= table[-1, 0]:
        limits.append(_table_knot_spacing(model))
    if hasattr(model, "step_limit"):
        limits.append(model.step_limit())
    return float(min(limits))


def _table_knot_spacing(model: TetherModel) -> float:
    """Shortest interval [s] of a tabulated base motion (its velocity is piecewise constant:
    a step across several knots would average the motion away), inf without one."""
    motion = model.scenario.base.motion
    table = getattr(model, "motion_table", None)
    if motion is None or motion.kind != "table" or table is None or table.shape[0] < 2:
        return math.inf
    return float(np.min(np.diff(table[:, 0])))


def max_step(model: TetherModel) -> float:
    """Largest step [s]: a tenth of the shortest gust, 1/20 of a base motion period, the
    shortest interval of a tabulated base motion and the model's own ``step_limit()`` if it
    has one (the chain's explicit stability bound)."""
    limits = [np.inf]
    limits.extend(0.1 * g.duration for g in model.scenario.environment.gusts)
    motion = model.scenario.base.motion
    if motion is not None and motion.kind == "harmonic":
        limits.append(motion.period / 20.0)
    limits.append(_table_knot_spacing(model))
    if hasattr(model, "step_limit"):
        limits.append(model.step_limit())
    return float(min(limits))


def initial_state(model: TetherModel) -> tuple[np.ndarray, dict]:
    """State at t = 0 from ``simulation.initial`` and a dict describing how it was made."""
    how = model.scenario.simulation.initial
    if how == "vertical":
        return model.pack(straight_configuration(model)), {"initial": "vertical"}
    if how == "steady":
        check_lift(model)  # a clear error with the numbers rather than a failed Newton solve
        st = solve_steady(model)
        if not st.converged:
            raise IntegrationError(f"no steady state to start from: {st.message}", time=0.0,
                                   quantity="steady state")
        model.thrust[:] = st.thrust  # a ship is held at the steady state by its steady thrust
        return st.state, {"initial": "steady", "steady_residual": st.residual,
                          "steady_iterations": st.iterations}
    path = Path(how[len("from "):].strip())
    if not path.is_absolute() and model.scenario.source_dir is not None and not path.exists():
        path = model.scenario.source_dir / path
    try:
        ds = read_dataset(path)
    except FileNotFoundError as exc:
        raise ScenarioError(f"simulation.initial = {how!r}: {exc}") from None
    r = ds["position"].values[-1]
    v = ds["velocity"].values[-1]
    if r.shape != (model.n_nodes, 3):
        raise ScenarioError(f"simulation.initial = {how!r}: the file has {r.shape[0]} nodes, "
                            f"the scenario {model.n_nodes}")
    return model.pack(r, v), {"initial": f"from {path}"}


def _non_finite(model: TetherModel, t: float, y: np.ndarray) -> tuple[int, str] | None:
    """Node and quantity of the first non-finite entry of the ship's thrust, of the state y
    or of its derivative dy/dt at t; None when all are finite."""
    if not np.all(np.isfinite(model.thrust)):
        return 0, f"control thrust {model.thrust.tolist()} N on the ship (node 0) is not finite"
    values, what = y, "state"
    if np.all(np.isfinite(y)):
        with np.errstate(all="ignore"):
            values, what = model.rhs(t, y), "derivative"
    bad = np.flatnonzero(~np.isfinite(values))
    if not bad.size:
        return None
    name = model.state_names()[bad[0]]
    node = int(name.split(".")[0][4:])
    if what == "state":
        quantity = "velocity" if ".v" in name else "position"
        return node, f"{quantity} {name} = {values[bad[0]]} is not finite"
    return node, f"acceleration d({name})/dt = {values[bad[0]]} is not finite"


def _locate_failure(model: TetherModel, t: float, y: np.ndarray) -> tuple[int | None, str]:
    """Node and quantity of the first non-finite entry of y (or of dy/dt), or of the most
    strained element."""
    where = _non_finite(model, t, y)
    if where is not None:
        return where
    strain = model.work.length / model.l0 - 1.0
    j = int(np.argmax(np.abs(strain)))
    return j + 1, f"element {j + 1} strain {strain[j]:.3g}"


def _start_failure(model: TetherModel, t: float, y: np.ndarray, what: str):
    """(t, node, quantity, message) if the state y the integrator is to start from at t
    (``what``: the initial state, a restart after a control update) or its derivative is
    not finite, else None: such a start would give a NaN first step."""
    where = _non_finite(model, t, y)
    if where is None:
        return None
    node, quantity = where
    return (t, node, quantity,
            f"{what} is not finite or gives a non-finite derivative (check the scenario's "
            "wind, gravity, initial file and control gain for values out of physical range)")


def _state_ok(model: TetherModel, t: float, y: np.ndarray) -> str | None:
    if not np.all(np.isfinite(y)):
        return "non-finite state"
    model.nodes(t, y)
    ratio = model.work.length / model.l0
    if np.any(ratio > 1.0 + MAX_STRAIN):
        return f"element strain above {MAX_STRAIN}"
    if np.any(ratio < MIN_LENGTH_FRACTION):
        return "element collapsed to less than 1e-3 of its length"
    return None


def _record(model: TetherModel, samples: Samples, t: float, y: np.ndarray) -> None:
    r, v = model.nodes(t, y)
    w = model.work
    base_force = w.force[model.base_nodes()].sum(axis=0)
    samples.time.append(t)
    samples.position.append(r)
    samples.velocity.append(v)
    samples.tension.append(w.tension.copy())
    samples.moment.append(w.moment.copy())
    samples.base_force.append(base_force)
    samples.wind.append(model.wind_field.velocity(r[:, 2], t))
    samples.thrust.append(model.thrust.copy())


def _dataset(model: TetherModel, samples: Samples, stats: dict, status: str, message: str,
             record_thrust: bool = False, extra_vars: dict | None = None,
             extra_attrs: dict | None = None):
    tp = model.tether
    tension = np.array(samples.tension)
    moment = np.array(samples.moment)
    position = np.array(samples.position)
    bending_stress = moment * (0.5 * tp.outer_diameter) / tp.second_moment if (
        tp.rotational_stiffness > 0) else None
    variables = dict(extra_vars or {})
    _, top_force = end_force_series(model, samples.time, position, np.array(samples.velocity))
    variables["top_force"] = (("time", "xyz"), top_force, {
        "units": "N", "long_name": "force on the top",
        "description": "force the tether exerts on the balloon or top support (F_B; "
                       "base_force is F_A; tetherdyn.end_forces)"})
    if record_thrust:
        variables["thrust"] = (("time", "xyz"), np.array(samples.thrust),
                               {"units": "N", "long_name": "control force on the ship"})
    from .scenarios.loader import scenario_to_toml  # noqa: PLC0415 (avoid an import cycle)
    return build_dataset(
        time=np.array(samples.time), position=position, velocity=np.array(samples.velocity),
        tension=tension, axial_stress=tension / tp.wall_area, bending_stress=bending_stress,
        base_force=np.array(samples.base_force), wind=np.array(samples.wind),
        balloon_position=position[:, -1, :] if model.has_balloon else None,
        scenario_name=model.scenario.name, scenario_toml=scenario_to_toml(model.scenario),
        solver_stats=stats, status=status, message=message, package_version=__version__,
        extra_vars=variables or None, extra_attrs=extra_attrs)


def sample_times(interval: float, t_end: float) -> np.ndarray:
    """Output times [s]: 0, interval, 2 interval, ... up to t_end, and t_end itself even
    when the interval does not divide it (the final state is always recorded)."""
    times = np.arange(0.0, t_end + 0.5 * interval, interval)
    times = times[times <= t_end * (1 + 1e-12)]
    return times if times[-1] >= t_end * (1 - 1e-12) else np.append(times, t_end)


SURFACE_TOLERANCE = 1e-3  # of the tether length: a node this far below z = 0 has gone under


def run_warnings(model: TetherModel, samples: Samples, t_end: float) -> list[str]:
    """What makes a run's results misleading though it completed: an output interval
    longer than the run (only t = 0 and the end sampled), a node of the tether or the
    balloon below the ground / sea surface z = 0 (the model has no contact with it; a
    tolerance of :data:`SURFACE_TOLERANCE` x the tether length absorbs an end resting on
    the surface and its stretch)."""
    out = []
    interval = model.scenario.simulation.output_interval
    if interval > t_end:
        out.append(f"simulation.output_interval = {interval:g} s is longer than the run "
                   f"({t_end:g} s): only t = 0 and the final time are sampled, and the peaks "
                   "are over those two samples")
    position = np.asarray(samples.position)
    free = np.flatnonzero(np.any(model.dof >= 0, axis=1))
    if position.size and free.size:
        z = position[:, free, 2]
        k, j = np.unravel_index(np.argmin(z), z.shape)
        if z[k, j] < -SURFACE_TOLERANCE * model.tether.length:
            node = int(free[j])
            what = "the balloon" if model.has_balloon and node == model.n_nodes - 1 else "the tether"
            out.append(f"{what} went below the ground/sea surface: node {node} at z = "
                       f"{z[k, j]:.4g} m at t = {samples.time[k]:.6g} s (the model has no "
                       "contact with the surface, so the motion below z = 0 is not physical)")
    return out


def _finish(model: TetherModel, samples: Samples, stats: dict, failure, controller,
            y_end: np.ndarray, t_end: float) -> SimulationResult:
    """The result of a run (with its :func:`run_warnings` in the summary and the file's
    ``warnings`` attribute); raises :class:`IntegrationError` with the partial result, whose
    file records when, where and what as ``failure_*`` attributes, if ``failure`` =
    (t, node, quantity, message) is set."""
    warnings = run_warnings(model, samples, t_end)
    attrs = {"warnings": "\n".join(warnings)}
    status, why = "completed", ""
    if failure is not None:
        t_fail, node, quantity, why = failure
        status = "failed"
        attrs.update(failure_time=float(t_fail), failure_node=-1 if node is None else int(node),
                     failure_quantity=quantity or "", failure_message=why)
    ds = _dataset(model, samples, stats, status, why, controller is not None, extra_attrs=attrs)
    summary = _summary(ds, stats, controller)
    if warnings:
        summary["warnings"] = warnings
    result = SimulationResult(ds, status, why, summary, np.array(y_end, dtype=float), model)
    if failure is not None:
        raise IntegrationError(why, time=float(t_fail), node=node, quantity=quantity, partial=result)
    return result


def _summary(ds, stats: dict, controller=None) -> dict:
    out = {"solver": stats["method"], "solver_reason": stats["reason"],
           "wall_time_s": stats["wall_time_s"], "compile_s": stats["compile_s"],
           "real_time_factor": stats["real_time_factor"], "steps": stats["steps"],
           "simulated_s": float(ds["time"].values[-1]) if ds.sizes["time"] else 0.0,
           "max_top_tension_N": float(ds["top_tension"].max()),
           "max_base_tension_N": float(ds["base_tension"].max()),
           "max_longitudinal_stress_Pa": float(ds["max_longitudinal_stress"].max())}
    if "balloon_altitude" in ds:
        z = ds["balloon_altitude"].values
        out.update(balloon_altitude_initial_m=float(z[0]), balloon_altitude_min_m=float(z.min()),
                   balloon_altitude_max_m=float(z.max()))
    if hasattr(controller, "summary"):  # the ship's effort against its limits
        out.update(controller.summary(ds))
    return out


def characteristic_tension(model: TetherModel) -> float:
    """Tension scale [N] of the static problem: the larger of the tether's weight mu L g
    and the balloon's net lift (the top tension when the balloon holds the tether up),
    taken in the air a tether length above the base (the least it can be there)."""
    tp = model.tether
    weight = tp.mass_per_length * tp.length * model.gravity
    balance = lift_balance(model, float(model.scenario.base.position[2]) + tp.length)
    return max(weight, balance.net_lift if balance is not None else 0.0)


def absolute_tolerances(model: TetherModel, sim) -> np.ndarray:
    """Absolute error tolerances of the state [q, q'] [m, m/s].

    ``atol_position`` is a relative resolution: of the coordinates, x the tether length L,
    and of the element forces, x the :func:`characteristic_tension` T. A coordinate error
    dq changes an element's tension by k dq (k = EA/l) and a velocity error dv by c dv
    (c = BA/l, eq. 3.7), so the tolerances are atol_q = min(atol L, atol T / k) and
    atol_v = min(atol L / output_interval, atol T / c): the stress is resolved to about
    atol_position x its static value (a velocity tolerance of L / output_interval alone
    let c dv ~ 400 N tension errors through on vhatb, ~1 % of a gust's peak stress
    increase). Without axial springs or damping (k, c = 0: the inextensible chain), or
    with ``tolerance_basis = "length"``, only the length-based bounds apply.
    """
    length = max(model.tether.length, 1.0)
    force = sim.atol_position * characteristic_tension(model)
    k = float(np.max(model.k)) if model.k.size else 0.0
    c = float(np.max(model.c)) if model.c.size else 0.0
    atol_q = sim.atol_position * length
    atol_v = atol_q / max(sim.output_interval, 1e-9)
    if sim.tolerance_basis == "length":
        k = c = 0.0
    if 0.0 < k < math.inf:
        atol_q = min(atol_q, force / k)
    if 0.0 < c < math.inf:
        atol_v = min(atol_v, force / c)
    return np.concatenate([np.full(model.n_dof, atol_q), np.full(model.n_dof, atol_v)])


class Controller(Protocol):
    """Feedback law applied with a zero-order hold every ``interval`` seconds."""

    interval: float  # s

    def thrust(self, t: float, y: np.ndarray) -> np.ndarray:
        """Force [N] (3-vector) on the ship node for the coming interval."""


def add_turbulence(model: TetherModel, y0: np.ndarray, t_end: float, info: dict,
                   resumed: bool = False) -> None:
    """Generate the scenario's ``[environment.turbulence]`` (if any, and if the model's wind
    has none yet) on the node altitudes of the initial state ``y0``, over
    ``turbulence.duration`` (default ``t_end``) [s], and give it to the model's wind; the
    generation time [s] goes into ``info["turbulence_seconds"]``. A ``resumed`` run
    regenerates it on the run's own initial state (``simulation.initial``), so that the
    field is the same."""
    spec = model.scenario.environment.turbulence
    if spec is None or model.wind_field.turbulence is not None:
        return
    started = time.perf_counter()
    if resumed:
        thrust = model.thrust.copy()  # initial_state trims a ship: keep the resumed thrust
        y0, _ = initial_state(model)
        model.thrust[:] = thrust
    r, _ = model.nodes(0.0, y0)
    diameter = model.scenario.balloon.diameter if model.has_balloon else 0.0
    model.wind_field = model.wind_field.with_turbulence(spec, r[:, 2], spec.duration or t_end,
                                                        diameter)
    info["turbulence_seconds"] = time.perf_counter() - started


def simulate(scenario: Scenario | str | Path, *, duration: float | None = None,
             progress: Callable[[float, float], None] | None = None,
             checkpoint: Path | None = None, resume: Checkpoint | None = None,
             model: TetherModel | None = None, y0: np.ndarray | None = None,
             controller: Controller | None = None) -> SimulationResult:
    """Integrate ``scenario`` for ``duration`` s (default: the scenario's).

    Returns a :class:`SimulationResult` whose ``dataset`` holds the samples at
    ``simulation.output_interval`` and at the final time; ``summary["warnings"]`` lists what
    makes it misleading (:func:`run_warnings`). Raises :class:`IntegrationError` (with
    ``partial`` = the result up to the failure) when the start or the state stops being
    finite, an element tears or collapses, or the step size collapses. With ``checkpoint``
    the samples so far and the integrator's state are written there atomically about every
    ``simulation.checkpoint_interval`` simulated seconds (:mod:`tetherdyn.io.checkpoint`);
    ``resume`` (a checkpoint read back) continues from one, bit for bit (native integrator
    only). A ``controller`` sets ``model.thrust`` at t = 0, interval, 2 interval, ...
    (zero-order hold; the integrator restarts at each update because the right-hand side
    jumps), and the applied thrust is recorded as the ``thrust`` variable.
    """
    scenario = as_scenario(scenario)  # a Scenario, a built-in name or a TOML path; else TypeError
    model = model or build_model(scenario)
    if controller is None and scenario.control is not None and scenario.control.enabled:
        from .control.closed_loop import controller_for  # noqa: PLC0415 (control imports simulate)
        controller = controller_for(scenario, model)
    sim = scenario.simulation
    t_end = float(duration if duration is not None else sim.duration)
    choice = choose_solver(model, sim.solver)
    if resume is not None and not choice.native:
        raise ScenarioError(f"--resume: the {choice.method.value} integrator cannot resume a "
                            "checkpoint (only the native Radau IIA, solver = 'auto' or 'radau')")
    info: dict = {}
    if resume is not None:
        y0, info = resume.state["y"], {"initial": f"resumed at t = {resume.time:.6g} s"}
    elif y0 is None:
        y0, info = initial_state(model)
    add_turbulence(model, y0, t_end, info, resumed=resume is not None)
    atol = absolute_tolerances(model, sim)
    if choice.native:
        return _simulate_native(model, sim, t_end, y0, info, choice, atol, progress, checkpoint,
                                controller, resume)
    kwargs = dict(rtol=sim.rtol, atol=atol)
    if choice.method in (Solver.bdf, Solver.radau):
        kwargs["jac_sparsity"] = model.jacobian_sparsity()
    if choice.method is Solver.lsoda:
        kwargs.pop("atol")
        kwargs["atol"] = float(np.min(atol))
    buffer = np.empty_like(y0)

    def fun(t, y):
        return model.rhs_into(t, y, buffer).copy()

    control_times = segment_boundaries(model, t_end, controller)
    kwargs["max_step"] = max_step(model)
    segment = 0

    def start_segment(t0, y_start):
        """(solver from (t0, y_start), None) or (None, failure) for a non-finite start."""
        if controller is not None:
            model.thrust[:] = controller.thrust(t0, y_start)
        problem = _start_failure(model, t0, y_start, "the initial state" if t0 == 0.0 else
                                 "the state at this segment start")
        if problem is not None:
            return None, problem
        return SOLVER_CLASSES[choice.method](fun, t0, y_start, control_times[segment + 1], **kwargs), None

    times = sample_times(sim.output_interval, t_end)
    samples = Samples()
    solver, failure = start_segment(0.0, y0)
    _record(model, samples, 0.0, y0)
    next_sample = 1
    next_checkpoint = _next_multiple(0.0, sim.checkpoint_interval if checkpoint is not None else None)
    steps = 0
    started = Stopwatch.start()
    y_end = y0
    while failure is None and next_sample < len(times):
        if solver.status == "finished":
            segment += 1
            if segment + 1 >= len(control_times):
                break
            y_end = solver.y
            solver, failure = start_segment(solver.t, solver.y)
            if failure is not None:
                break
        message = solver.step()
        steps += 1
        y_end = solver.y
        if solver.status == "failed":
            node, _ = _locate_failure(model, solver.t, solver.y)
            failure = (solver.t, node, "step size", str(message))
            break
        problem = _state_ok(model, solver.t, solver.y)
        if problem:
            node, quantity = _locate_failure(model, solver.t, solver.y)
            failure = (solver.t, node, quantity, problem)
            break
        if next_sample < len(times) and times[next_sample] <= solver.t:
            dense = solver.dense_output()
            while next_sample < len(times) and times[next_sample] <= solver.t:
                ts = times[next_sample]
                _record(model, samples, ts, dense(ts))
                next_sample += 1
        if progress is not None:
            progress(solver.t, t_end)
        if solver.t >= next_checkpoint:
            stats = _stats(choice, solver, steps, started, info)
            write_dataset(_dataset(model, samples, stats, "interrupted",
                                   f"checkpoint at t = {solver.t:.6g} s", controller is not None),
                          checkpoint)
            next_checkpoint = _next_multiple(solver.t, sim.checkpoint_interval)
    stats = _stats(choice, solver, steps, started, info)
    return _finish(model, samples, stats, failure, controller, y_end, t_end)


def _stats(choice: SolverChoice, solver, steps: int, started: Stopwatch, info: dict) -> dict:
    """The run's statistics; ``wall_time_s`` (and so the real-time factor) leaves out the
    time numba spent compiling or loading kernels during the run, given as ``compile_s``."""
    wall, compile_s = started.split()
    return {"method": choice.method.value, "reason": choice.reason,
            "fastest_axial_frequency_rad_s": choice.fastest_axial_frequency,
            "explicit_step_limit_s": choice.explicit_step_limit,
            "steps": steps, "nfev": int(getattr(solver, "nfev", 0)),
            "njev": int(getattr(solver, "njev", 0)), "nlu": int(getattr(solver, "nlu", 0)),
            "wall_time_s": wall, "compile_s": compile_s,
            "real_time_factor": getattr(solver, "t", 0.0) / wall if wall > 0 else math.inf,
            **info}


# --------------------------------------------------------------------------- native Radau IIA
# Radau IIA of order 5 (Hairer & Wanner, Solving ODEs II, IV.8; the constants, collocation
# Newton iteration, error estimate and dense output are those of RADAU5 and of SciPy's
# ``Radau``), compiled with numba and specialised to the model's structure:
#
# * y = [q, q'], dy/dt = [q', a(t, q, q')]: the Jacobian is [[0, I], [A_q, A_v]], so every
#   linear system (s I - J) x = b of the method (s = mu / h, real or complex) reduces to one
#   of the size of q, (s^2 I - s A_v - A_q) x1 = b2 + (s I - A_v) b1, x2 = s x1 - b1;
# * A_q, A_v are bands (nodes couple to neighbours), built by coloured forward differences
#   of the compiled right-hand side (:func:`tetherdyn.jacobian.acceleration_jacobian`) and
#   factorised by a banded LU: O(N) per step, no allocation in the step loop;
# * the whole step loop, the sampling at the output times and the state checks run in
#   compiled code; Python is entered only at segment boundaries (gust edges, control
#   updates) and every ``NativeRadau.chunk`` evaluations (progress, checkpoints, Ctrl-C).
_S6 = 6.0 ** 0.5
RADAU_C = np.array([(4.0 - _S6) / 10.0, (4.0 + _S6) / 10.0, 1.0])
RADAU_E = np.array([-13.0 - 7.0 * _S6, -13.0 + 7.0 * _S6, -1.0]) / 3.0
RADAU_MU_REAL = 3.0 + 3.0 ** (2.0 / 3.0) - 3.0 ** (1.0 / 3.0)
RADAU_MU_COMPLEX = complex(3.0 + 0.5 * (3.0 ** (1.0 / 3.0) - 3.0 ** (2.0 / 3.0)),
                           -0.5 * (3.0 ** (5.0 / 6.0) + 3.0 ** (7.0 / 6.0)))
RADAU_T = np.array([
    [0.09443876248897524, -0.14125529502095421, 0.03002919410514742],
    [0.25021312296533332, 0.20412935229379994, -0.38294211275726192],
    [1.0, 1.0, 0.0]])
RADAU_TI = np.array([
    [4.17871859155190428, 0.32768282076106237, 0.52337644549944951],
    [-4.17871859155190428, -0.32768282076106237, 0.47662355450055044],
    [0.50287263494578682, -2.57192694985560522, 0.59603920482822492]])
RADAU_P = np.array([
    [13.0 / 3.0 + 7.0 * _S6 / 3.0, -23.0 / 3.0 - 22.0 * _S6 / 3.0, 10.0 / 3.0 + 5.0 * _S6],
    [13.0 / 3.0 - 7.0 * _S6 / 3.0, -23.0 / 3.0 + 22.0 * _S6 / 3.0, 10.0 / 3.0 - 5.0 * _S6],
    [1.0 / 3.0, -8.0 / 3.0, 10.0 / 3.0]])
NEWTON_MAXITER = 7  # collocation Newton iterations per attempt (RADAU5's NIT)
JACOBIAN_RATE = 1e-3  # Newton contraction above which the Jacobian is renewed (RADAU5's THET)
THETA_GROW = 0.15  # Newton contraction the step is grown to at most (about h^3: stiff elements turning)
KEEP_STEP_LOW = 1.0  # keep h (and the LU) when the proposed change is within [this, 1.2]
# Work between returns to Python (progress, checkpoints, Ctrl-C), in right-hand-side
# evaluations (a recorded sample counts as one): NATIVE_CHUNK_WORK / n_dof within
# [NATIVE_CHUNK_MIN, NATIVE_CHUNK], so that a chunk takes ~0.1 s whatever the model's size or
# the number of samples in a step (an evaluation costs ~0.1 us per degree of freedom, a return
# ~30 us: the chunking costs < 0.1 %; 8000 evaluations are the ~400 steps of 0.1.0's chunk).
NATIVE_CHUNK = 8000
NATIVE_CHUNK_MIN = 50
NATIVE_CHUNK_WORK = 1_000_000

# indices into the float state ``sf`` and the integer state ``si`` of the native integrator
SF_T, SF_H, SF_H_ACC, SF_ERR_ACC, SF_T_OLD, SF_H_LU, SF_FACCON, SF_THETA, SF_T_FAIL = range(9)
N_SF = 9
(SI_HAVE_DENSE, SI_JAC_CURRENT, SI_LU_VALID, SI_NFEV, SI_NJEV, SI_NLU, SI_STEPS, SI_REJECTED,
 SI_NEWTON_FAILS, SI_SAMPLE, SI_ACCEPTED, SI_FIRST, SI_FAIL_ELEMENT) = range(13)
N_SI = 13
NATIVE_DONE, NATIVE_CHUNK_END = 0, 1
NATIVE_STEP_TOO_SMALL, NATIVE_NOT_FINITE, NATIVE_STRAIN, NATIVE_COLLAPSE = -1, -2, -3, -4


@njit(cache=True)
def _rms(x, scale):
    acc = 0.0
    for a in range(x.shape[0]):
        e = x[a] / scale[a]
        acc += e * e
    return math.sqrt(acc / max(x.shape[0], 1))


@njit(cache=True)
def _factor_shifted(s, jac_q, jac_v, kb, lu, piv):
    """LU of s^2 I - s A_v - A_q (band half-width kb) into ``lu`` (n, 3 kb + 1)."""
    n = jac_q.shape[0]
    width = lu.shape[1]
    for i in range(n):
        for o in range(width):
            lu[i, o] = 0.0
        for j in range(max(0, i - kb), min(n, i + kb + 1)):
            o = j - i + kb
            val = -s * jac_v[i, o] - jac_q[i, o]
            if j == i:
                val += s * s
            lu[i, o] = val
    return band_lu_factor(lu, kb, kb, piv)


@njit(cache=True)
def _solve_shifted(lu, piv, kb, s, jac_v, b, x1, out):
    """x = (s I - J)^-1 b for J = [[0, I], [A_q, A_v]] with the factors of :func:`_factor_shifted`."""
    n = x1.shape[0]
    for i in range(n):
        acc = b[n + i] + s * b[i]
        for j in range(max(0, i - kb), min(n, i + kb + 1)):
            acc -= jac_v[i, j - i + kb] * b[j]
        x1[i] = acc
    band_lu_solve(lu, kb, kb, piv, x1)
    for i in range(n):
        out[i] = x1[i]
        out[n + i] = s * x1[i] - b[i]


@njit(cache=True)
def _collocation(t, y, h, scale, tol, faccon, args, kb, jac_v, lur, pivr, luc, pivc, Z0, Z, W,
                 F, dW, ytmp, breal, bcplx, outr, outc, x1r, x1c, si):
    """Simplified Newton iteration on the collocation system, in the transformed variables
    W = T^-1 Z (RADAU5): one real and one complex linear system per iteration.

    Returns (converged, iterations, theta, faccon, dyth): ``theta`` the contraction rate
    (-1 if fewer than two iterations), ``dyth`` the predicted distance from convergence at
    the last allowed iteration (for the step reduction after a divergence).
    """
    m = y.shape[0]
    mr = RADAU_MU_REAL / h
    mc = RADAU_MU_COMPLEX / h
    for i in range(3):
        for a in range(m):
            W[i, a] = RADAU_TI[i, 0] * Z0[0, a] + RADAU_TI[i, 1] * Z0[1, a] + RADAU_TI[i, 2] * Z0[2, a]
            Z[i, a] = Z0[i, a]
    tr0, tr1, tr2 = RADAU_TI[0, 0], RADAU_TI[0, 1], RADAU_TI[0, 2]
    tc0 = complex(RADAU_TI[1, 0], RADAU_TI[2, 0])
    tc1 = complex(RADAU_TI[1, 1], RADAU_TI[2, 1])
    tc2 = complex(RADAU_TI[1, 2], RADAU_TI[2, 2])
    dyno_old = 1.0
    theta = -1.0
    thq_old = 1.0
    for k in range(NEWTON_MAXITER):
        for i in range(3):
            for a in range(m):
                ytmp[a] = y[a] + Z[i, a]
            evaluate(t + RADAU_C[i] * h, ytmp, args, F[i])
        si[SI_NFEV] += 3
        for i in range(3):
            for a in range(m):
                if not math.isfinite(F[i, a]):
                    return False, k + 1, theta, faccon, 1e10
        for a in range(m):
            f0, f1, f2 = F[0, a], F[1, a], F[2, a]
            breal[a] = tr0 * f0 + tr1 * f1 + tr2 * f2 - mr * W[0, a]
            bcplx[a] = tc0 * f0 + tc1 * f1 + tc2 * f2 - mc * complex(W[1, a], W[2, a])
        _solve_shifted(lur, pivr, kb, mr, jac_v, breal, x1r, outr)
        _solve_shifted(luc, pivc, kb, mc, jac_v, bcplx, x1c, outc)
        acc = 0.0
        for a in range(m):
            d0 = outr[a]
            d1 = outc[a].real
            d2 = outc[a].imag
            dW[0, a] = d0
            dW[1, a] = d1
            dW[2, a] = d2
            sa = scale[a]
            acc += (d0 / sa) ** 2 + (d1 / sa) ** 2 + (d2 / sa) ** 2
        dyno = math.sqrt(acc / (3 * m))
        if k >= 1:
            thq = dyno / dyno_old
            theta = thq if k == 1 else math.sqrt(thq * thq_old)
            thq_old = thq
            if theta < 0.99:
                faccon = theta / (1.0 - theta)
                dyth = faccon * dyno * theta ** (NEWTON_MAXITER - 1 - k) / tol
                if dyth >= 1.0:
                    return False, k + 1, theta, faccon, dyth
            else:
                return False, k + 1, theta, faccon, 1e10
        dyno_old = max(dyno, 1e-300)
        for i in range(3):
            for a in range(m):
                W[i, a] += dW[i, a]
        for i in range(3):
            for a in range(m):
                Z[i, a] = RADAU_T[i, 0] * W[0, a] + RADAU_T[i, 1] * W[1, a] + RADAU_T[i, 2] * W[2, a]
        if faccon * dyno <= tol:
            return True, k + 1, theta, faccon, 0.0
    return False, NEWTON_MAXITER, theta, faccon, 1e10


@njit(cache=True)
def _record_native(ts, ys, args, ftmp, base_nodes, rec_time, rec_pos, rec_vel, rec_ten, rec_mom,
                   rec_base, rec_wind, rec_thrust, k):
    """Evaluate the model at the sample (ts, ys) and store what :func:`_record` stores."""
    evaluate(ts, ys, args, ftmp)
    r = args.work.r
    v = args.work.v
    force = args.work.force
    tension = args.work.tension
    moment = args.work.moment
    thrust = args.thrust
    rec_time[k] = ts
    for i in range(r.shape[0]):
        wx, wy, wz = air_wind_xyz(r[i, 2], ts, args.air)
        rec_wind[k, i, 0] = wx
        rec_wind[k, i, 1] = wy
        rec_wind[k, i, 2] = wz
        for a in range(3):
            rec_pos[k, i, a] = r[i, a]
            rec_vel[k, i, a] = v[i, a]
    for j in range(tension.shape[0]):
        rec_ten[k, j] = tension[j]
    for i in range(moment.shape[0]):
        rec_mom[k, i] = moment[i]
    for a in range(3):
        acc = 0.0
        for m in range(base_nodes.shape[0]):
            acc += force[base_nodes[m], a]
        rec_base[k, a] = acc
        rec_thrust[k, a] = thrust[a]


@njit(cache=True)
def _dense(t, t_old, h_old, y_old, Q, out):
    x = (t - t_old) / h_old
    x2 = x * x
    x3 = x2 * x
    for a in range(out.shape[0]):
        out[a] = y_old[a] + Q[a, 0] * x + Q[a, 1] * x2 + Q[a, 2] * x3


@njit(cache=True)
def native_initial_step(t0, t_bound, max_step, args, rtol, atol, y, f, ytmp, ftmp, si):
    """First step [s] (SciPy's ``select_initial_step`` for an error estimate of order 3)."""
    interval = t_bound - t0
    if interval <= 0.0:
        return 0.0
    m = y.shape[0]
    acc0 = 0.0
    acc1 = 0.0
    for a in range(m):
        sc = atol[a] + abs(y[a]) * rtol
        acc0 += (y[a] / sc) ** 2
        acc1 += (f[a] / sc) ** 2
    d0 = math.sqrt(acc0 / m)
    d1 = math.sqrt(acc1 / m)
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    h0 = min(h0, interval)
    for a in range(m):
        ytmp[a] = y[a] + h0 * f[a]
    evaluate(t0 + h0, ytmp, args, ftmp)
    si[SI_NFEV] += 1
    acc2 = 0.0
    for a in range(m):
        sc = atol[a] + abs(y[a]) * rtol
        acc2 += ((ftmp[a] - f[a]) / sc) ** 2
    d2 = math.sqrt(acc2 / m) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** 0.25
    return min(100.0 * h0, h1, interval, max_step)


@njit(cache=True)
def native_advance(args, dof, reach, kb, l0, rtol, atol, tol, max_step, t_stop, max_work,
                   jwork, max_ratio, min_ratio, jac_rate, theta_grow, keep_low, sf, si, y, f, y_new, y_old, Q,
                   Z0, Z, W, F, dW, scale, err, ytmp, ftmp, breal, bcplx, outr, outc, x1r, x1c,
                   jac_q, jac_v, lur, pivr, luc, pivc, sample_t, base_nodes, rec_time, rec_pos,
                   rec_vel, rec_ten, rec_mom, rec_base, rec_wind, rec_thrust):
    """Integrate from sf[SF_T] towards ``t_stop`` (landing on it exactly), for about
    ``max_work`` right-hand-side evaluations (a recorded sample counts as one). Samples at
    ``sample_t[si[SI_SAMPLE]:]`` up to the last accepted step are recorded from its dense
    output (a chunk may end between them: the next call records the rest first). Returns
    NATIVE_DONE (t_stop reached), NATIVE_CHUNK_END, or a failure code (state in ``y_new``
    at sf[SF_T_FAIL])."""
    m = y.shape[0]
    n_el = l0.shape[0]
    length = args.work.length
    nfev0 = si[SI_NFEV]
    recorded = 0
    while True:
        t = sf[SF_T]
        k = si[SI_SAMPLE]
        while k < sample_t.shape[0] and sample_t[k] <= t:
            if si[SI_NFEV] - nfev0 + recorded >= max_work:
                return NATIVE_CHUNK_END
            ts = sample_t[k]
            if ts >= t:
                for a in range(m):
                    ytmp[a] = y[a]
            else:
                _dense(ts, sf[SF_T_OLD], t - sf[SF_T_OLD], y_old, Q, ytmp)
            _record_native(ts, ytmp, args, outr, base_nodes, rec_time, rec_pos, rec_vel, rec_ten,
                           rec_mom, rec_base, rec_wind, rec_thrust, k)
            k += 1
            recorded += 1
            si[SI_SAMPLE] = k
        if t >= t_stop:
            return NATIVE_DONE
        if si[SI_NFEV] - nfev0 + recorded >= max_work:
            return NATIVE_CHUNK_END
        min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
        h_abs = sf[SF_H]
        if not h_abs > 0.0:  # NaN (a non-finite derivative at the start) or collapsed
            sf[SF_T_FAIL] = t
            for a in range(m):
                y_new[a] = y[a]
            return NATIVE_NOT_FINITE
        h_abs = min(h_abs, max_step)
        if h_abs < min_step:
            h_abs = min_step
        for a in range(m):
            scale[a] = atol[a] + abs(y[a]) * rtol
        faccon = max(sf[SF_FACCON], 2.220446049250313e-16) ** 0.8
        rejected = False
        while True:  # attempts at this step
            if not h_abs >= min_step:  # written so that a NaN step fails too
                sf[SF_T_FAIL] = t
                for a in range(m):
                    y_new[a] = y[a]
                return NATIVE_STEP_TOO_SMALL
            t_new = t + h_abs
            if t_new >= t_stop or t_stop - t_new < 1e-3 * h_abs:
                t_new = t_stop
            h = t_new - t
            if si[SI_HAVE_DENSE] == 1:
                h_old = t - sf[SF_T_OLD]
                for i in range(3):
                    _dense(t + RADAU_C[i] * h, sf[SF_T_OLD], h_old, y_old, Q, ytmp)
                    for a in range(m):
                        Z0[i, a] = ytmp[a] - y[a]
            else:
                for i in range(3):
                    for a in range(m):
                        Z0[i, a] = 0.0
            converged = False
            dyth = 0.0
            n_iter = 0
            theta = -1.0
            singular = False
            while True:
                if si[SI_LU_VALID] == 0 or sf[SF_H_LU] != h:
                    if (_factor_shifted(RADAU_MU_REAL / h, jac_q, jac_v, kb, lur, pivr) != 0
                            or _factor_shifted(RADAU_MU_COMPLEX / h, jac_q, jac_v, kb, luc, pivc) != 0):
                        singular = True
                        si[SI_LU_VALID] = 0
                        break
                    si[SI_NLU] += 1
                    si[SI_LU_VALID] = 1
                    sf[SF_H_LU] = h
                converged, n_iter, theta, faccon, dyth = _collocation(
                    t, y, h, scale, tol, faccon, args, kb, jac_v, lur, pivr, luc, pivc, Z0, Z, W,
                    F, dW, ytmp, breal, bcplx, outr, outc, x1r, x1c, si)
                if converged or si[SI_JAC_CURRENT] == 1:
                    break
                si[SI_NFEV] += acceleration_jacobian_analytic(t, y, args, dof, reach, kb, jwork)
                si[SI_NJEV] += 1
                si[SI_JAC_CURRENT] = 1
                si[SI_LU_VALID] = 0
            if not converged:
                si[SI_NEWTON_FAILS] += 1
                if singular or dyth <= 0.0 or dyth >= 1e9:
                    h_abs *= 0.5
                else:
                    q = max(1e-4, min(20.0, dyth))
                    h_abs *= 0.8 * q ** (-1.0 / (4.0 + NEWTON_MAXITER - 1 - n_iter))
                rejected = True
                faccon = 1.0
                continue
            # error estimate: (mu_real/h I - J)^-1 (f + sum_i e_i Z_i / h)
            for a in range(m):
                ze = (RADAU_E[0] * Z[0, a] + RADAU_E[1] * Z[1, a] + RADAU_E[2] * Z[2, a]) / h
                ftmp[a] = ze
                breal[a] = f[a] + ze
                y_new[a] = y[a] + Z[2, a]
            _solve_shifted(lur, pivr, kb, RADAU_MU_REAL / h, jac_v, breal, x1r, err)
            for a in range(m):
                scale[a] = atol[a] + max(abs(y[a]), abs(y_new[a])) * rtol
            err_norm = _rms(err, scale)
            if err_norm >= 1.0 and (rejected or si[SI_FIRST] == 1):
                for a in range(m):
                    ytmp[a] = y[a] + err[a]
                evaluate(t, ytmp, args, outr)
                si[SI_NFEV] += 1
                for a in range(m):
                    breal[a] = outr[a] + ftmp[a]
                _solve_shifted(lur, pivr, kb, RADAU_MU_REAL / h, jac_v, breal, x1r, err)
                err_norm = _rms(err, scale)
            if not err_norm < math.inf:  # NaN or inf error estimate: retry with half the step
                h_abs *= 0.5
                rejected = True
                continue
            err_norm = max(err_norm, 1e-10)
            safety = 0.9 * (2 * NEWTON_MAXITER + 1) / (2 * NEWTON_MAXITER + n_iter)
            quot = max(1.0 / 8.0, min(5.0, err_norm ** 0.25 / safety))
            h_new = h / quot
            if err_norm >= 1.0:
                si[SI_REJECTED] += 1
                if si[SI_FIRST] == 1 and si[SI_ACCEPTED] == 0:
                    h_abs = 0.1 * h
                else:
                    h_abs = h_new
                rejected = True
                for a in range(m):
                    scale[a] = atol[a] + abs(y[a]) * rtol
                continue
            break
        # ---- accepted: Gustafsson's predictive controller
        if si[SI_ACCEPTED] >= 1:
            facgus = (sf[SF_H_ACC] / h) * (err_norm * err_norm / sf[SF_ERR_ACC]) ** 0.25 / safety
            facgus = max(1.0 / 8.0, min(5.0, facgus))
            quot = max(quot, facgus)
            h_new = h / quot
        sf[SF_H_ACC] = h
        sf[SF_ERR_ACC] = max(1e-2, err_norm)
        if rejected:
            h_new = min(h_new, h)
        h_new = min(h_new, max_step)
        evaluate(t_new, y_new, args, ftmp)
        si[SI_NFEV] += 1
        # ---- state checks (as _state_ok): finite, no torn or collapsed element
        for a in range(m):
            if not (math.isfinite(y_new[a]) and math.isfinite(ftmp[a])):
                sf[SF_T_FAIL] = t_new
                return NATIVE_NOT_FINITE
        for j in range(n_el):
            ratio = length[j] / l0[j]
            if ratio > max_ratio or ratio < min_ratio:
                sf[SF_T_FAIL] = t_new
                si[SI_FAIL_ELEMENT] = j
                return NATIVE_STRAIN if ratio > max_ratio else NATIVE_COLLAPSE
        # ---- dense output of the step, samples inside it
        for a in range(m):
            Q[a, 0] = Z[0, a] * RADAU_P[0, 0] + Z[1, a] * RADAU_P[1, 0] + Z[2, a] * RADAU_P[2, 0]
            Q[a, 1] = Z[0, a] * RADAU_P[0, 1] + Z[1, a] * RADAU_P[1, 1] + Z[2, a] * RADAU_P[2, 1]
            Q[a, 2] = Z[0, a] * RADAU_P[0, 2] + Z[1, a] * RADAU_P[1, 2] + Z[2, a] * RADAU_P[2, 2]
            y_old[a] = y[a]
            y[a] = y_new[a]
            f[a] = ftmp[a]
        sf[SF_T_OLD] = t
        sf[SF_T] = t_new
        si[SI_HAVE_DENSE] = 1
        si[SI_ACCEPTED] += 1
        si[SI_FIRST] = 0
        si[SI_STEPS] += 1
        # ---- next step: keep h (and the LU) when it would change little
        sf[SF_THETA] = theta
        sf[SF_FACCON] = faccon
        renew_jac = theta > jac_rate
        if theta > 0.0:
            # the contraction grows about as h^3 here (stiff elements turning over the step):
            # do not grow the step beyond the one predicted to contract by theta_grow
            h_new = min(h_new, h * max(0.5, (theta_grow / theta) ** (1.0 / 3.0)))
        qt = h_new / h
        if not renew_jac and keep_low <= qt <= 1.2:
            sf[SF_H] = h
        else:
            sf[SF_H] = h_new
        if renew_jac:
            si[SI_NFEV] += acceleration_jacobian_analytic(t_new, y, args, dof, reach, kb, jwork)
            si[SI_NJEV] += 1
            si[SI_JAC_CURRENT] = 1
            si[SI_LU_VALID] = 0
        else:
            si[SI_JAC_CURRENT] = 0


def native_supported(model) -> bool:
    """The native integrator runs the extensible model's own kernel; subclasses with a
    right-hand side of their own (the inextensible chain) use SciPy's solvers."""
    return type(model) is TetherModel and model.n_dof > 0


class NativeRadau:
    """Python handle of the native Radau IIA integrator: owns its arrays, exposes the
    attributes :func:`_stats` reads (``t``, ``y``, ``nfev``, ``njev``, ``nlu``)."""

    def __init__(self, model: TetherModel, rtol: float, atol: np.ndarray, max_step: float):
        self.model = model
        self.args = model.kernel_args()
        self.reach = model.coupling_reach()
        self.kb = band_half_width(model.dof, self.reach)
        n = model.n_dof
        m = 2 * n
        kb = self.kb
        self.rtol = float(rtol)
        self.atol = np.ascontiguousarray(atol, dtype=float)
        self.tol = max(10.0 * np.finfo(float).eps / self.rtol, min(0.03, self.rtol ** 0.5))
        self.max_step = float(max_step)
        self.chunk = int(min(NATIVE_CHUNK, max(NATIVE_CHUNK_MIN, NATIVE_CHUNK_WORK // n)))
        self.sf = np.zeros(N_SF)
        self.si = np.zeros(N_SI, dtype=np.int64)
        self.sf[SF_FACCON] = 1.0
        self.sf[SF_H_LU] = np.nan
        self.vectors = [np.zeros(m) for _ in range(10)]
        (self.y, self.f, self.y_new, self.y_old, self.scale, self.err, self.ytmp, self.ftmp,
         self.breal, self.outr) = self.vectors
        self.bcplx = np.zeros(m, dtype=complex)
        self.outc = np.zeros(m, dtype=complex)
        self.x1r = np.zeros(n)
        self.x1c = np.zeros(n, dtype=complex)
        self.Q = np.zeros((m, 3))
        self.Z0, self.Z, self.W, self.F, self.dW = (np.zeros((3, m)) for _ in range(5))
        self.jwork = analytic_jacobian_work(model.n_nodes, n, self.reach, kb)
        self.jac_q, self.jac_v = self.jwork[-2], self.jwork[-1]
        self.lur = np.zeros((n, 3 * kb + 1))
        self.luc = np.zeros((n, 3 * kb + 1), dtype=complex)
        self.pivr = np.zeros(n, dtype=np.int64)
        self.pivc = np.zeros(n, dtype=np.int64)
        self.l0 = np.ascontiguousarray(model.l0, dtype=float)
        self.jac_rate = JACOBIAN_RATE
        self.theta_grow = THETA_GROW
        self.keep_low = KEEP_STEP_LOW

    # attributes read by _stats and simulate()
    @property
    def t(self) -> float:
        return float(self.sf[SF_T])

    @property
    def nfev(self) -> int:
        return int(self.si[SI_NFEV])

    @property
    def njev(self) -> int:
        return int(self.si[SI_NJEV])

    @property
    def nlu(self) -> int:
        return int(self.si[SI_NLU])

    def _evaluate(self, t: float, y: np.ndarray, out: np.ndarray) -> None:
        evaluate(t, y, self.args, out)

    def _jacobian(self, t: float) -> None:
        self.si[SI_NFEV] += acceleration_jacobian_analytic(t, self.y, self.args, self.model.dof,
                                                           self.reach, self.kb, self.jwork)
        self.si[SI_NJEV] += 1
        self.si[SI_JAC_CURRENT] = 1
        self.si[SI_LU_VALID] = 0

    def start(self, t0: float, y0: np.ndarray, t_bound: float) -> None:
        """State y0 at t0; first step from SciPy's rule, Jacobian at the start."""
        self.y[:] = y0
        self.sf[SF_T] = t0
        self.sf[SF_T_OLD] = t0
        self._evaluate(t0, self.y, self.f)
        self.si[SI_NFEV] += 1
        self.si[SI_HAVE_DENSE] = 0
        self.si[SI_FIRST] = 1
        self._jacobian(t0)
        self.sf[SF_H] = native_initial_step(t0, t_bound, self.max_step, self.args, self.rtol,
                                            self.atol, self.y, self.f, self.ytmp, self.ftmp,
                                            self.si)

    def restart(self) -> None:
        """After a jump of the right-hand side at the current time (a control update, a
        gust edge): fresh f, no extrapolation from the previous step, careful first step."""
        self._evaluate(self.t, self.y, self.f)
        self.si[SI_NFEV] += 1
        self.si[SI_HAVE_DENSE] = 0
        self.si[SI_FIRST] = 1

    # what a checkpoint must hold to continue bit for bit (the LU is refactored from the
    # Jacobian on resume: same inputs, same factors; everything else is scratch)
    STATE = ("sf", "si", "y", "f", "y_old", "Q", "jac_q", "jac_v")

    def state_arrays(self) -> dict[str, np.ndarray]:
        """Copies of the arrays that carry the integrator from one step to the next."""
        return {name: getattr(self, name).copy() for name in self.STATE}

    def load_state(self, arrays: dict[str, np.ndarray]) -> None:
        """Continue from :meth:`state_arrays` of an integrator of the same model."""
        for name in self.STATE:
            target = getattr(self, name)
            if arrays[name].shape != target.shape:
                raise ScenarioError(f"checkpoint array {name!r} has shape {arrays[name].shape}, "
                                    f"the model needs {target.shape}")
            target[...] = arrays[name]
        self.si[SI_LU_VALID] = 0

    def advance(self, t_stop: float, max_work: int, rec) -> int:
        return native_advance(
            self.args, self.model.dof, self.reach, self.kb, self.l0, self.rtol, self.atol,
            self.tol, self.max_step, float(t_stop), int(max_work), self.jwork, 1.0 + MAX_STRAIN,
            MIN_LENGTH_FRACTION, self.jac_rate, self.theta_grow, self.keep_low, self.sf, self.si,
            self.y,
            self.f, self.y_new, self.y_old, self.Q, self.Z0, self.Z, self.W, self.F, self.dW,
            self.scale, self.err, self.ytmp, self.ftmp, self.breal, self.bcplx, self.outr,
            self.outc, self.x1r, self.x1c, self.jac_q, self.jac_v, self.lur, self.pivr, self.luc,
            self.pivc, rec.sample_t, rec.base_nodes, rec.time, rec.position, rec.velocity,
            rec.tension, rec.moment, rec.base_force, rec.wind, rec.thrust)


@dataclass
class _Recording:
    """Preallocated sample arrays the native integrator writes (one row per output time)."""

    sample_t: np.ndarray
    base_nodes: np.ndarray
    time: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    tension: np.ndarray
    moment: np.ndarray
    base_force: np.ndarray
    wind: np.ndarray
    thrust: np.ndarray

    @classmethod
    def allocate(cls, model: TetherModel, sample_times: np.ndarray) -> "_Recording":
        k, nn = sample_times.size, model.n_nodes
        return cls(sample_t=np.ascontiguousarray(sample_times, dtype=float),
                   base_nodes=np.ascontiguousarray(model.base_nodes(), dtype=np.int64),
                   time=np.zeros(k), position=np.zeros((k, nn, 3)), velocity=np.zeros((k, nn, 3)),
                   tension=np.zeros((k, nn - 1)), moment=np.zeros((k, nn)),
                   base_force=np.zeros((k, 3)), wind=np.zeros((k, nn, 3)), thrust=np.zeros((k, 3)))

    def record(self, model: TetherModel, args: tuple, t: float, y: np.ndarray, k: int) -> None:
        _record_native(t, y, args, np.empty_like(y), self.base_nodes, self.time, self.position,
                       self.velocity, self.tension, self.moment, self.base_force, self.wind,
                       self.thrust, k)

    def checkpoint_arrays(self, model: TetherModel, k: int) -> dict[str, np.ndarray]:
        """What :meth:`restore` needs beyond the results dataset (checkpoint_ variables):
        the moments and applied thrust of the k samples, the thrust being applied now."""
        return {f"{PREFIX}moment": self.moment[:k], f"{PREFIX}thrust_samples": self.thrust[:k],
                f"{PREFIX}thrust": model.thrust.copy()}

    def restore(self, ds, state: dict[str, np.ndarray]) -> None:
        """Refill the first samples from a checkpoint (its dataset and state arrays)."""
        k = ds.sizes["time"]
        if k > self.time.size or not np.array_equal(ds["time"].values, self.sample_t[:k]):
            raise ScenarioError("the checkpoint's sample times do not match the scenario's")
        self.time[:k] = ds["time"].values
        for name in ("position", "velocity", "tension", "base_force", "wind"):
            getattr(self, name)[:k] = ds[name].values
        self.moment[:k] = state["moment"]
        self.thrust[:k] = state["thrust_samples"]

    def samples(self, k: int) -> Samples:
        return Samples(time=self.time[:k], position=self.position[:k], velocity=self.velocity[:k],
                       tension=self.tension[:k], moment=self.moment[:k],
                       base_force=self.base_force[:k], wind=self.wind[:k], thrust=self.thrust[:k])


_NATIVE_FAILURES = {
    NATIVE_NOT_FINITE: "non-finite state",
    NATIVE_STRAIN: f"element strain above {MAX_STRAIN}",
    NATIVE_COLLAPSE: "element collapsed to less than 1e-3 of its length",
}


def _simulate_native(model: TetherModel, sim, t_end: float, y0: np.ndarray, info: dict,
                     choice: SolverChoice, atol: np.ndarray, progress, checkpoint, controller,
                     resume):
    """The body of :func:`simulate` for the native integrator (same contract).

    Python is entered every ``solver.chunk`` evaluations (progress, Ctrl-C) and at segment
    boundaries; a checkpoint is written at the first return at or after each multiple of
    ``checkpoint_interval``, so writing one does not change the steps taken."""
    boundaries = segment_boundaries(model, t_end, controller)
    solver = NativeRadau(model, sim.rtol, atol, segment_max_step(model, 0.0, float(boundaries[1])))
    rec = _Recording.allocate(model, sample_times(sim.output_interval, t_end))
    interval = sim.checkpoint_interval if checkpoint is not None else None
    failure = y_fail = None
    if resume is not None:
        segment = resume.segment
        solver.load_state(resume.state)
        model.thrust[:] = resume.state["thrust"]
        rec.restore(resume.dataset, resume.state)
    else:
        segment = 0
        if controller is not None:
            model.thrust[:] = controller.thrust(0.0, y0)
        rec.record(model, solver.args, 0.0, y0, 0)
        solver.si[SI_SAMPLE] = 1
    started = Stopwatch.start()
    if resume is None:
        failure = _start_failure(model, 0.0, y0, "the initial state")
        if failure is None:
            solver.start(0.0, y0, float(boundaries[1]))
        else:
            y_fail = y0
    next_checkpoint = _next_multiple(solver.t, interval)
    while failure is None:
        seg_end = float(boundaries[segment + 1])
        solver.max_step = segment_max_step(model, float(boundaries[segment]), seg_end)
        status = solver.advance(seg_end, solver.chunk, rec)
        if status < 0:
            failure, y_fail = _native_failure(model, solver, status, sim.rtol), solver.y_new
            break
        if progress is not None:
            progress(solver.t, t_end)
        if status == NATIVE_DONE and seg_end >= t_end:  # the end, every sample recorded
            break
        if status == NATIVE_DONE and solver.t >= seg_end and seg_end < t_end:
            segment += 1
            if controller is not None:
                model.thrust[:] = controller.thrust(solver.t, solver.y)
            failure = _start_failure(model, solver.t, solver.y, "the state at this segment start")
            if failure is not None:
                break
            solver.restart()
        if solver.t >= next_checkpoint and solver.t < t_end:
            stats = _native_stats(choice, solver, started, info)
            _write_checkpoint(model, solver, rec, segment, stats, controller, checkpoint)
            next_checkpoint = _next_multiple(solver.t, interval)
    stats = _native_stats(choice, solver, started, info)
    return _finish(model, rec.samples(int(solver.si[SI_SAMPLE])), stats, failure, controller,
                   solver.y if y_fail is None else y_fail, t_end)


def _write_checkpoint(model: TetherModel, solver: NativeRadau, rec: _Recording, segment: int,
                      stats: dict, controller, path: Path) -> None:
    """The samples so far plus the integrator's state (``checkpoint_*`` variables and
    attributes, :mod:`tetherdyn.io.checkpoint`), written atomically at ``path``."""
    k = int(solver.si[SI_SAMPLE])
    extra = {f"{PREFIX}{name}": v for name, v in solver.state_arrays().items()}
    extra.update(rec.checkpoint_arrays(model, k))
    write_dataset(_dataset(model, rec.samples(k), stats, "interrupted",
                           f"checkpoint at t = {solver.t:.6g} s", controller is not None,
                           extra_vars=_plain_vars(extra),
                           extra_attrs={f"{PREFIX}time": solver.t, f"{PREFIX}segment": segment}),
                  path)


def _native_stats(choice: SolverChoice, solver: NativeRadau, started: Stopwatch, info: dict) -> dict:
    stats = _stats(choice, solver, int(solver.si[SI_STEPS]), started, info)
    stats.update(rejected_steps=int(solver.si[SI_REJECTED]),
                 newton_failures=int(solver.si[SI_NEWTON_FAILS]),
                 jacobian_band_half_width=solver.kb)
    return stats


def _native_failure(model: TetherModel, solver: NativeRadau, status: int, rtol: float):
    """(t, node, quantity, message) of a failure code of :func:`native_advance`."""
    t_fail = float(solver.sf[SF_T_FAIL])
    if status == NATIVE_STEP_TOO_SMALL:
        node, _ = _locate_failure(model, t_fail, solver.y_new)
        return (t_fail, node, "step size",
                f"the step size fell below the time resolution at t = {t_fail:.6g} s "
                f"(rtol = {rtol:g}); the state may be blowing up")
    node, quantity = _locate_failure(model, t_fail, solver.y_new)
    return t_fail, node, quantity, _NATIVE_FAILURES[status]


def _next_multiple(t: float, interval: float | None) -> float:
    """The first multiple of ``interval`` after t (inf without an interval)."""
    return math.inf if interval is None else (math.floor(t / interval) + 1.0) * interval


def _plain_vars(arrays: dict[str, np.ndarray]) -> dict:
    """``extra_vars`` entries for raw arrays (dimensions named after the variable)."""
    out = {}
    for name, value in arrays.items():
        value = np.asarray(value)
        dims = tuple(f"{name}_{d}" for d in range(value.ndim))
        out[name] = (dims, value, {"units": "1", "long_name": f"{name} (integrator state)"})
    return out
