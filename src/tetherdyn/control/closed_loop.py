"""LQR feedback on the nonlinear model: the controller object for ``simulate`` and its limits.

Every ``interval`` seconds the controller reads the full state y of the nonlinear model,
forms the deviation dx = y - x0 from the steady state and commands u = u0 - K dx
(u0: the steady thrust holding the ship against the tether's mean pull), held until the
next update (zero-order hold). Full-state feedback: docs/control.md lists which states a
real system could measure.

The ship's limits are enforced on the command, per horizontal axis:

- acceleration: with the external force F on the ship (tether pull, water resistance; the
  same force the model applies) and its mass m, a = (F + u)/m must stay in
  [-max_acceleration, max_acceleration];
- speed: the acceleration is further bounded so that the speed at the end of the
  interval, v + a dt, stays in [-max_speed, max_speed];
- thrust: |u| <= max_thrust, which wins when the bounds conflict (it is the hard limit).

The bounds hold at the update instants; within an interval the tether's pull and the water
resistance change under the held thrust, so the peaks reached in a run (reported against the
limits by :func:`practicality`) may pass them by up to max |F(t) - F(t_k)| / m.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from tetherdyn.control.limits import (
    AXES,
    ShipLimits,
    limited_thrust,
    practicality,
    ship_body_mass,
    ship_external_force,
)
from tetherdyn.control.states import state_map
from tetherdyn.errors import ScenarioError, SteadyStateError


@dataclass
class LqrController:
    """u = u0 - K (y - x0) with the ship's limits, for ``simulate(..., controller=...)``.

    ``model`` is the nonlinear model of the plant (its node-0 force and mass give the
    acceleration the thrust would cause). With K = 0 this is the open loop: the steady
    thrust held constant (with ``limit_motion`` off: the ship drifts as it is pulled, only
    the thrust limit applies). ``log`` records each update: time, command and applied thrust
    [N], which axes were limited, the ship's velocity [m/s] and the acceleration [m/s^2]
    the applied thrust gives at that instant.
    """

    K: np.ndarray  # (n_control, n_state) on the model's state order
    x0: np.ndarray  # steady state [model state]
    u0: np.ndarray  # N, steady thrust (3,)
    axes: list[int]  # axis index (0 x, 1 y) of each control input
    model: object
    limits: ShipLimits
    interval: float  # s
    limit_motion: bool = True  # enforce the speed and acceleration limits (not in the open loop)
    # dynamic parts, each optional: integrators (tetherdyn.control.integral.Integrators), a
    # state estimator from sensors in place of the true state (tetherdyn.control.lqg), MPC in
    # place of the linear law (tetherdyn.control.mpc), the thrusters' filter of a roll-off
    # designed into the gain (tetherdyn.control.rolloff.Rolloff, on the linear law)
    integrators: object | None = None
    estimator: object | None = None
    mpc: object | None = None
    rolloff: object | None = None
    log: dict = field(default_factory=lambda: {"time": [], "command": [], "thrust": [], "limited": [],
                                               "velocity": [], "acceleration": []})

    def thrust(self, t: float, y: np.ndarray) -> np.ndarray:
        """Thrust [N] (3,) on the ship for the coming interval."""
        dx = y - self.x0 if self.estimator is None else self.estimator.estimate(t, y)
        if self.mpc is not None:
            du = self.mpc.command(dx, self.integrators)
        else:
            du = -self.K @ dx + (self.integrators.feedback() if self.integrators is not None else 0.0)
            if self.rolloff is not None:
                du = self.rolloff.filtered(du)
        command = self.u0.copy()
        command[self.axes] += du
        force = ship_external_force(self.model, t, y)
        velocity = self.model.work.v[0, :2]
        mass = ship_body_mass(self.model)
        applied = command.copy()
        limits = self.limits if self.limit_motion else replace(self.limits, max_speed=np.inf,
                                                                max_acceleration=np.inf)
        applied[:2], cut = limited_thrust(command[:2], force[:2], velocity, mass, limits, self.interval)
        if self.integrators is not None:
            self.integrators.update(dx, du, applied[self.axes] - self.u0[self.axes])
        if self.estimator is not None:
            self.estimator.applied(applied[self.axes] - self.u0[self.axes])
        if self.rolloff is not None:
            self.rolloff.applied(applied[self.axes] - self.u0[self.axes])
        self.log["time"].append(t)
        self.log["command"].append(command)
        self.log["thrust"].append(applied)
        self.log["limited"].append(cut)
        self.log["velocity"].append(velocity.copy())
        self.log["acceleration"].append(  # at the update
            limits.to_world(limits.to_body(force[:2] + applied[:2]) / mass))
        return applied

    def summary(self, dataset) -> dict:
        """Run-summary entries: ship effort against the limits (see :func:`practicality`)."""
        out = practicality(dataset, self.model, self.x0, self.limits)
        limited = np.array(self.log["limited"]) if self.log["limited"] else np.zeros((0, 2), bool)
        out["control_updates"] = len(self.log["time"])
        out["control_updates_limited"] = int(limited.any(axis=1).sum()) if limited.size else 0
        if self.mpc is not None:
            from tetherdyn.control.mpc import solve_time_stats  # noqa: PLC0415

            out.update({f"mpc_{k}": v for k, v in solve_time_stats(self.mpc.log).items()})
        return out


def controller_from_design(design, model, limits: ShipLimits, interval: float, *,
                           x0: np.ndarray | None = None, u0: np.ndarray | None = None,
                           open_loop: bool = False, lqg=None, mpc=None) -> LqrController:
    """Controller applying ``design`` (an LqrDesign) to the nonlinear ``model``.

    ``x0``/``u0`` replace the design's set point (e.g. the steady state of an off-nominal
    plant: the nominal gain about the plant's own equilibrium); ``open_loop`` zeroes the
    gain (the steady thrust held, no integrators). A design with integral action gets its
    integrators, the set point moved to the commanded station (either input:
    :func:`tetherdyn.control.integral.controller_integrators`). With ``lqg`` (an LqgDesign
    of :mod:`tetherdyn.control.lqg`) a Kalman filter on noisy, sampled, delayed sensors
    replaces the true state; ``mpc`` (an MpcLaw of :mod:`tetherdyn.control.mpc`) replaces
    the linear law; a design with a roll-off gets its thrusters' filter
    (:class:`tetherdyn.control.rolloff.Rolloff`).
    """
    from tetherdyn.control.integral import controller_integrators  # noqa: PLC0415
    from tetherdyn.control.lqg import DelayedKalman, EstimatedMotion  # noqa: PLC0415
    from tetherdyn.control.motion import REFERENCE_STATES, is_motion, motion_controller  # noqa: PLC0415
    from tetherdyn.control.rolloff import Rolloff  # noqa: PLC0415

    if is_motion(design):  # the DP reference's acceleration (control/motion.py)
        n = len(design.state_names) - len(REFERENCE_STATES)
        state = np.asarray(design.x0 if x0 is None else x0, float)
        plant_index = state_map(design.state_names[:n], model)
        ctl = motion_controller(design, model, limits, interval, plant_index, state,
                                model.thrust.copy() if u0 is None else np.asarray(u0, float),
                                open_loop)
        if lqg is None or open_loop:
            return ctl
        x_model = np.empty(n)
        x_model[plant_index] = state[:n]
        return EstimatedMotion(ctl, DelayedKalman(lqg, model, x_model, plant_index), x_model)
    index = state_map(design.state_names, model)
    K = np.zeros((design.K.shape[0], len(index)))
    if not open_loop:
        K[:, index] = design.K
    state0 = np.empty(len(index))
    state0[index] = design.x0 if x0 is None else x0
    axes = [AXES.index(name.rsplit("_", 1)[-1]) for name in design.control_names]
    thrust0 = design.thrust_vector(design.u0 if u0 is None else u0)
    integrators, state0 = controller_integrators(None if open_loop else design.integral, index,
                                                 model.state_names(), state0, interval)
    estimator = DelayedKalman(lqg, model, state0, index) if lqg is not None and not open_loop else None
    rolloff = Rolloff(design.rolloff, interval) if design.rolloff is not None and not open_loop else None
    return LqrController(K=K, x0=state0, u0=thrust0, axes=axes, model=model, limits=limits,
                         interval=interval, limit_motion=not open_loop, integrators=integrators,
                         estimator=estimator, mpc=None if open_loop else mpc, rolloff=rolloff)


def controller_for(scenario, model=None, gain_file=None) -> LqrController:
    """The controller a ship scenario runs with: the gain of ``gain_file`` (or of
    ``[control].gain_file``, relative to the scenario's folder), else one designed now
    from ``[control.weights]`` and ``[control.integral]``; the set point is the scenario's
    own steady state (x0, u0), the interval ``[control].interval``; with
    ``[control.estimator]`` or ``[control.mpc]`` enabled, the Kalman filter or the MPC are
    designed now on the scenario's linear model (:func:`laws_for`)."""
    from tetherdyn.control.design import design_for_scenario  # noqa: PLC0415
    from tetherdyn.control.design_io import check_fits, load_design  # noqa: PLC0415
    from tetherdyn.model.build import build_model  # noqa: PLC0415
    from tetherdyn.model.extensible import _resolve_file  # noqa: PLC0415
    from tetherdyn.scenarios.schema.control import Control  # noqa: PLC0415
    from tetherdyn.solvers.steady import solve_steady  # noqa: PLC0415

    if scenario.base.ship is None:
        raise ScenarioError(f"a controller needs base.kind = 'ship', not '{scenario.base.kind.value}'")
    control = scenario.control or Control()
    model = model or build_model(scenario)
    source = gain_file or control.gain_file
    if source is not None:
        path = source if gain_file is not None else _resolve_file(scenario, source)
        design, design_toml = load_design(path)
        check_fits(design, design_toml, scenario, model, path)
        lm = None
    else:
        lm, design = design_for_scenario(scenario)
    x0, u0 = set_point(design, model, solve_steady(model))
    limits = ShipLimits.from_scenario(scenario)
    lqg, mpc = laws_for(scenario, design, model, u0, lm)
    return controller_from_design(design, model, limits, control.interval, x0=x0, u0=u0, lqg=lqg, mpc=mpc)


def laws_for(scenario, design, model, u0: np.ndarray, lm=None):
    """(LqgDesign or None, MpcLaw or None) of the scenario's ``[control.estimator]`` and
    ``[control.mpc]`` for ``design``; ``lm`` is the linear model (made when needed)."""
    from tetherdyn.control.design import linear_model_of  # noqa: PLC0415

    control = scenario.control
    if control is None or not (control.estimator.enabled or control.mpc.enabled):
        return None, None
    lm = lm or linear_model_of(scenario)
    lqg = mpc = None
    if control.estimator.enabled:
        from tetherdyn.control.lqg import design_lqg  # noqa: PLC0415

        lqg = design_lqg(lm, design, model, control.estimator, control.interval)
    if control.mpc.enabled:
        from tetherdyn.control.mpc import mpc_for  # noqa: PLC0415

        mpc = mpc_for(design, lm, model, ShipLimits.from_scenario(scenario), u0, control.interval,
                      control.mpc.horizon, control.mpc.block)
    return lqg, mpc


def set_point(design, model, steady) -> tuple[np.ndarray, np.ndarray]:
    """(x0 in the design's state order, u0 per control input [N]) of a model's steady state."""
    from tetherdyn.control.motion import REFERENCE_STATES, is_motion  # noqa: PLC0415

    if not steady.converged:
        raise SteadyStateError(f"no steady state to control about: {steady.message}")
    if is_motion(design):  # x0 with the station as the reference; u0 the bias thrust (3,)
        n = len(design.state_names) - len(REFERENCE_STATES)
        x0 = steady.state[state_map(design.state_names[:n], model)]
        station = steady.state[model.dof[0, :2]]
        return np.concatenate([x0, station, [0.0, 0.0]]), steady.thrust.copy()
    x0 = steady.state[state_map(design.state_names, model)]
    u0 = np.array([steady.thrust[AXES.index(n.rsplit("_", 1)[-1])] for n in design.control_names])
    return x0, u0


def compare_open_closed(scenario, design, *, interval: float = 1.0, steady=None, lqg=None,
                        open_loop: dict | None = None) -> dict:
    """Nonlinear runs of ``scenario`` (its gusts, duration and solver) from its steady state
    with the steady thrust held (open loop) and with ``design`` fed back (closed loop; on the
    Kalman estimate of ``lqg``, an LqgDesign, when given).

    Returns per loop the critical parameters and the ship's practicality figures, the
    datasets, and the reductions [%] (see :mod:`tetherdyn.control.performance`);
    ``open_loop`` (the "open" entry of an earlier call on the same scenario) is reused
    instead of run again.
    """
    from tetherdyn.control.performance import critical_parameters, reductions  # noqa: PLC0415
    from tetherdyn.model.build import build_model  # noqa: PLC0415
    from tetherdyn.solvers.simulate import simulate  # noqa: PLC0415
    from tetherdyn.solvers.steady import solve_steady  # noqa: PLC0415

    limits = ShipLimits.from_scenario(scenario)
    st = steady if steady is not None else solve_steady(build_model(scenario))
    out: dict = {} if open_loop is None else {"open": open_loop}
    for label, zero_gain in (("open", True), ("closed", False)):
        if label in out:
            continue
        model = build_model(scenario)
        x0, u0 = set_point(design, model, st)
        ctl = controller_from_design(design, model, limits, interval, x0=x0, u0=u0,
                                     open_loop=zero_gain, lqg=None if zero_gain else lqg)
        result = simulate(scenario, model=model, y0=st.state, controller=ctl)
        out[label] = {**critical_parameters(result.dataset), **ctl.summary(result.dataset),
                      "dataset": result.dataset}
    crit = ("altitude_deviation_m", "stress_increase_Pa")
    out.update(reductions({k: out["open"][k] for k in crit}, {k: out["closed"][k] for k in crit}))
    return out
