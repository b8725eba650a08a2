"""Time integration of a scenario: solver choice, start state, tolerances, the run.

Two steppers behind one driver (:mod:`tetherdyn.solvers.driver`: samples at
``output_interval``, every accepted step checked -- finite state, element strain within
limits --, progress reported, checkpoints, the samples written so far kept in the
:class:`IntegrationError` when something fails; :mod:`tetherdyn.solvers.steppers`):

* the native Radau IIA (:mod:`tetherdyn.numerics.radau`; the default for the extensible
  model): the whole step loop compiled with numba, with the analytic banded Jacobian of
  :mod:`tetherdyn.numerics.jacobian` and banded LU factorisations, entering Python only at
  segment boundaries and about every 0.1 s of work (progress, checkpoints, Ctrl-C;
  docs/performance.md);
* a SciPy solver object stepped by hand (BDF, Radau, LSODA, RK45, DOP853), with the
  model's sparse Jacobian pattern for the implicit ones; used when requested, and for
  models with a right-hand side of their own (the inextensible chain).

See :func:`choose_solver` for how ``solver = "auto"`` decides.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Protocol

import numpy as np

from tetherdyn.errors import ScenarioError, SteadyStateError
from tetherdyn.io.checkpoint import Checkpoint
from tetherdyn.io.results import read_dataset
from tetherdyn.model.build import build_model
from tetherdyn.model.extensible import TetherModel
from tetherdyn.model.lift import check_lift, lift_balance
from tetherdyn.numerics.samples import allocate_recording
from tetherdyn.scenarios.schema.scenario import Scenario
from tetherdyn.scenarios.schema.simulation import Solver
from tetherdyn.solvers.driver import drive
from tetherdyn.solvers.run_output import SimulationResult, sample_times
from tetherdyn.solvers.segments import segment_boundaries
from tetherdyn.solvers.steady import as_scenario, solve_steady, straight_configuration
from tetherdyn.solvers.steppers import NativeStepper, ScipyStepper, native_supported

__all__ = ["SimulationResult", "simulate", "choose_solver", "initial_state",
           "absolute_tolerances", "characteristic_tension", "Controller", "SolverChoice"]


@dataclass
class SolverChoice:
    method: Solver
    reason: str
    fastest_axial_frequency: float  # rad/s, highest element mode estimate
    explicit_step_limit: float  # s, stability bound of an explicit RK step
    native: bool = False  # True: the native Radau IIA, else SciPy's solver


def choose_solver(model: TetherModel, requested: Solver) -> SolverChoice:
    """Pick the integrator (``solver = "auto"``), or honour the scenario's choice.

    The extensible model (:class:`TetherModel` itself) gets the native Radau IIA
    (:mod:`tetherdyn.numerics.radau`): implicit, order 5, L-stable, with the analytic banded
    Jacobian and banded LU in compiled code. It was the fastest on every case measured, stiff
    or not, at equal or better accuracy than SciPy's BDF, Radau, LSODA and DOP853
    (docs/performance.md); requesting ``radau`` selects it too. Other models (the
    inextensible chain, whose right-hand side is not the extensible kernel) keep the SciPy
    rule: the fastest axial element mode is about omega = 2 sqrt(k / m_node); an explicit
    Runge-Kutta step must stay below ~3/omega. If that bound is above a tenth of the output
    interval the problem is not stiff and DOP853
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



def initial_state(model: TetherModel) -> tuple[np.ndarray, dict]:
    """State at t = 0 from ``simulation.initial`` and a dict describing how it was made."""
    how = model.scenario.simulation.initial
    if how == "vertical":
        return model.pack(straight_configuration(model)), {"initial": "vertical"}
    if how == "steady":
        check_lift(model)  # a clear error with the numbers rather than a failed Newton solve
        st = solve_steady(model)
        if not st.converged:
            raise SteadyStateError(f"no steady state to start from: {st.message}", time=0.0)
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
        raise ScenarioError("control.enabled = true: simulate() runs only the controller it is "
                            "given (controller=...); tetherdyn.run(scenario) builds the scenario's "
                            "own, or set control.enabled = false for the open loop")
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
    rec = allocate_recording(model, sample_times(sim.output_interval, t_end))
    if choice.native:
        stepper = NativeStepper(model, sim.rtol, atol, rec)
    else:
        stepper = ScipyStepper(model, choice.method, sim.rtol, atol, rec)
    run_info = {"method": choice.method.value, "reason": choice.reason,
                "fastest_axial_frequency_rad_s": choice.fastest_axial_frequency,
                "explicit_step_limit_s": choice.explicit_step_limit, **info}
    return drive(model, stepper, segment_boundaries(model, t_end, controller), y0, run_info,
                 controller=controller, progress=progress, checkpoint=checkpoint,
                 checkpoint_interval=sim.checkpoint_interval, resume=resume)
