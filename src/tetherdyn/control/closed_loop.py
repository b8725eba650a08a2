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

import math
from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import ScenarioError

AXES = "xyz"


@dataclass(frozen=True)
class ShipLimits:
    """Limits per body axis (surge, sway): thrust [N] per thruster group, speed [m/s],
    acceleration [m/s^2]; ``heading`` [rad] turns the world x, y into the body axes."""

    max_thrust: float  # sway group (and surge unless surge_max_thrust)
    max_speed: float
    max_acceleration: float
    surge_max_thrust: float | None = None
    heading: float = 0.0

    @classmethod
    def from_scenario(cls, scenario) -> "ShipLimits":
        ship = scenario.base.ship
        return cls(ship.max_thrust, ship.max_speed, ship.max_acceleration,
                   ship.surge("max_thrust"), math.radians(ship.heading_deg))

    @property
    def thrust_limits(self) -> np.ndarray:
        """(surge, sway) thrust limits [N]."""
        return np.array([self.max_thrust if self.surge_max_thrust is None else self.surge_max_thrust,
                         self.max_thrust])

    def to_body(self, xy: np.ndarray) -> np.ndarray:
        """World (x, y) components (..., 2) into body (surge, sway) ones (exact at heading 0)."""
        if self.heading == 0.0:
            return np.asarray(xy, float)
        c, s = math.cos(self.heading), math.sin(self.heading)
        return np.stack([c * xy[..., 0] + s * xy[..., 1], -s * xy[..., 0] + c * xy[..., 1]], -1)

    def to_world(self, body: np.ndarray) -> np.ndarray:
        """Body (surge, sway) components into world (x, y) ones."""
        if self.heading == 0.0:
            return np.asarray(body, float)
        c, s = math.cos(self.heading), math.sin(self.heading)
        return np.stack([c * body[..., 0] - s * body[..., 1], s * body[..., 0] + c * body[..., 1]], -1)


def ship_water_force(model, velocity: np.ndarray) -> np.ndarray:
    """The water's resistance [N] (..., 2) on the ship at horizontal velocities (..., 2)
    [m/s], vectorised: -(c1 + c2 |v|) v - (dc1 + dc2 |v|) (h . v) h, as
    :func:`tetherdyn.physics.base.ship_hydrodynamic_xy` (tested against it)."""
    sh = model.ship_props
    v = np.asarray(velocity, float)
    speed = np.hypot(v[..., 0], v[..., 1])[..., None]
    out = -(sh.linear + sh.quadratic * speed) * v
    if sh.linear_surge != 0.0 or sh.quadratic_surge != 0.0:
        h = np.array([sh.hx, sh.hy])
        out -= (sh.linear_surge + sh.quadratic_surge * speed) * (v @ h)[..., None] * h
    return out


def ship_body_mass(model) -> np.ndarray:
    """The ship node's mass along (surge, sway) [kg] (tether share included)."""
    m = float(model.node_mass[0])
    return np.array([m + model.ship_props.mass_surge, m])


def ship_external_force(model, t: float, y: np.ndarray) -> np.ndarray:
    """Force [N] on the ship node at state y besides the thrust: tether pull, loads on the
    node's half element and the water's resistance (:func:`ship_water_force`)."""
    model.nodes(t, y)
    force = model.work.force[0].copy()
    force[:2] += ship_water_force(model, model.work.v[0, :2])
    return force


def acceleration_bounds(velocity: np.ndarray, limits: ShipLimits,
                        interval: float) -> tuple[np.ndarray, np.ndarray]:
    """Bounds [m/s^2] on the acceleration over the coming interval: |a| <= max_acceleration
    and |v + a interval| <= max_speed, per component of ``velocity`` [m/s] (the speed
    bound's interval clipped into the acceleration bound's: their intersection, or, with
    the speed far beyond its limit, the acceleration bound nearest to it)."""
    a_max = limits.max_acceleration
    a_lo = np.clip((-limits.max_speed - velocity) / interval, -a_max, a_max)
    a_hi = np.clip((limits.max_speed - velocity) / interval, -a_max, a_max)
    return a_lo, a_hi


def limited_thrust(command: np.ndarray, force: np.ndarray, velocity: np.ndarray, mass,
                   limits: ShipLimits, interval: float) -> tuple[np.ndarray, np.ndarray]:
    """Thrust [N] (2,) nearest to ``command`` within the ship's limits, and which body axes
    were cut.

    ``command``, ``force`` [N] (2,) (the external horizontal force) and ``velocity`` [m/s]
    (2,) are world x, y; ``mass`` [kg] the ship node's mass along (surge, sway) (or one
    value); the limits hold per body axis (see the module docstring for the rule).
    """
    command_b, force_b = limits.to_body(command), limits.to_body(force)
    a_lo, a_hi = acceleration_bounds(limits.to_body(velocity), limits, interval)
    t_max = limits.thrust_limits
    u_lo = np.clip(mass * a_lo - force_b, -t_max, t_max)
    u_hi = np.clip(mass * a_hi - force_b, -t_max, t_max)
    u = np.clip(command_b, u_lo, u_hi)
    return limits.to_world(u), u != command_b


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
    log: dict = field(default_factory=lambda: {"time": [], "command": [], "thrust": [], "limited": [],
                                               "velocity": [], "acceleration": []})

    def thrust(self, t: float, y: np.ndarray) -> np.ndarray:
        """Thrust [N] (3,) on the ship for the coming interval."""
        du = -self.K @ (y - self.x0)
        command = self.u0.copy()
        command[self.axes] += du
        force = ship_external_force(self.model, t, y)
        velocity = self.model.work.v[0, :2]
        mass = ship_body_mass(self.model)
        applied = command.copy()
        limits = self.limits if self.limit_motion else replace(self.limits, max_speed=np.inf,
                                                                max_acceleration=np.inf)
        applied[:2], cut = limited_thrust(command[:2], force[:2], velocity, mass, limits, self.interval)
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
        return out


def state_map(state_names: list[str], model) -> np.ndarray:
    """Index into the model's state of each name in ``state_names``."""
    names = model.state_names()
    where = {n: i for i, n in enumerate(names)}
    missing = [n for n in state_names if n not in where]
    if missing or len(state_names) != len(names):
        raise ScenarioError(
            f"the gain's {len(state_names)} states do not match the model's {len(names)}",
            [f"not in the model: {', '.join(missing[:5])}"] if missing else
            ["the scenario's tether.elements or ends differ from the design's"])
    return np.array([where[n] for n in state_names])


def controller_from_design(design, model, limits: ShipLimits, interval: float, *,
                           x0: np.ndarray | None = None, u0: np.ndarray | None = None,
                           open_loop: bool = False) -> LqrController:
    """Controller applying ``design`` (an LqrDesign) to the nonlinear ``model``.

    ``x0``/``u0`` replace the design's set point (e.g. the steady state of an off-nominal
    plant: the nominal gain about the plant's own equilibrium); ``open_loop`` zeroes the
    gain (the steady thrust held).
    """
    from .motion import REFERENCE_STATES, is_motion, motion_controller  # noqa: PLC0415

    if is_motion(design):  # the DP reference's acceleration (control/motion.py)
        n = len(design.state_names) - len(REFERENCE_STATES)
        state = np.asarray(design.x0 if x0 is None else x0, float)
        return motion_controller(design, model, limits, interval,
                                 state_map(design.state_names[:n], model), state,
                                 model.thrust.copy() if u0 is None else np.asarray(u0, float),
                                 open_loop)
    index = state_map(design.state_names, model)
    K = np.zeros((design.K.shape[0], len(index)))
    if not open_loop:
        K[:, index] = design.K
    state0 = np.empty(len(index))
    state0[index] = design.x0 if x0 is None else x0
    axes = [AXES.index(name.rsplit("_", 1)[-1]) for name in design.control_names]
    thrust0 = design.thrust_vector(design.u0 if u0 is None else u0)
    return LqrController(K=K, x0=state0, u0=thrust0, axes=axes, model=model, limits=limits,
                         interval=interval, limit_motion=not open_loop)


def practicality(dataset, model, x0: np.ndarray, limits: ShipLimits,
                 thrust: np.ndarray | None = None) -> dict:
    """The ship's peak displacement, speed, acceleration and thrust in a run, vs its limits.

    Displacement from the steady position (state x0) [m], speed [m/s], acceleration from
    the force balance a = (tether force + thrust + water resistance) / m at each output
    sample [m/s^2] (m per body axis), thrust [N] (``thrust`` (n, 2) world x, y, default
    the run's recorded thrust); per horizontal axis and as horizontal magnitudes; the
    fractions of the limits per body axis.
    """
    r0 = model.nodes(0.0, x0)[0][0]
    pos = dataset["position"].values[:, 0, :2] - r0[:2]
    vel = dataset["velocity"].values[:, 0, :2]
    thrust = dataset["thrust"].values[:, :2] if thrust is None else thrust
    water = ship_water_force(model, vel)
    acc = limits.to_world(limits.to_body(dataset["base_force"].values[:, :2] + thrust + water)
                          / ship_body_mass(model))
    out: dict = {}
    for label, values in (("displacement_m", pos), ("speed_m_s", vel),
                          ("acceleration_m_s2", acc), ("thrust_N", thrust)):
        for a in range(2):
            out[f"ship_peak_{label}_{AXES[a]}"] = float(np.max(np.abs(values[:, a])))
        out[f"ship_peak_{label}_horizontal"] = float(np.max(np.hypot(values[:, 0], values[:, 1])))
    out["ship_max_thrust_N"] = limits.max_thrust
    out["ship_max_speed_m_s"] = limits.max_speed
    out["ship_max_acceleration_m_s2"] = limits.max_acceleration
    def fraction(values, limit):
        return float(np.max(np.abs(limits.to_body(values)).max(axis=0) / limit))

    out["ship_thrust_fraction"] = fraction(thrust, limits.thrust_limits)
    out["ship_speed_fraction"] = fraction(vel, limits.max_speed)
    out["ship_acceleration_fraction"] = fraction(acc, limits.max_acceleration)
    return out


def controller_for(scenario, model=None, gain_file=None) -> LqrController:
    """The controller a ship scenario runs with: the gain of ``gain_file`` (or of
    ``[control].gain_file``, relative to the scenario's folder), else one designed now
    from ``[control.weights]``; the set point is the scenario's own steady state (x0, u0),
    the interval ``[control].interval``."""
    from ..model import _resolve_file, build_model  # noqa: PLC0415
    from ..scenarios.schema import Control  # noqa: PLC0415
    from ..steady import solve_steady  # noqa: PLC0415
    from .design_io import check_fits, load_design  # noqa: PLC0415
    from .lqr import design_for_scenario  # noqa: PLC0415

    if scenario.base.ship is None:
        raise ScenarioError(f"a controller needs base.kind = 'ship', not '{scenario.base.kind.value}'")
    control = scenario.control or Control()
    model = model or build_model(scenario)
    source = gain_file or control.gain_file
    if source is not None:
        path = source if gain_file is not None else _resolve_file(scenario, source)
        design, design_toml = load_design(path)
        check_fits(design, design_toml, scenario, model, path)
    else:
        _, design = design_for_scenario(scenario)
    x0, u0 = set_point(design, model, solve_steady(model))
    return controller_from_design(design, model, ShipLimits.from_scenario(scenario), control.interval,
                                  x0=x0, u0=u0)


def set_point(design, model, steady) -> tuple[np.ndarray, np.ndarray]:
    """(x0 in the design's state order, u0 per control input [N]) of a model's steady state."""
    from .motion import REFERENCE_STATES, is_motion  # noqa: PLC0415

    if not steady.converged:
        raise ScenarioError(f"no steady state to control about: {steady.message}")
    if is_motion(design):  # x0 with the station as the reference; u0 the bias thrust (3,)
        n = len(design.state_names) - len(REFERENCE_STATES)
        x0 = steady.state[state_map(design.state_names[:n], model)]
        station = steady.state[model.dof[0, :2]]
        return np.concatenate([x0, station, [0.0, 0.0]]), steady.thrust.copy()
    x0 = steady.state[state_map(design.state_names, model)]
    u0 = np.array([steady.thrust[AXES.index(n.rsplit("_", 1)[-1])] for n in design.control_names])
    return x0, u0


def compare_open_closed(scenario, design, *, interval: float = 1.0, steady=None) -> dict:
    """Nonlinear runs of ``scenario`` (its gusts, duration and solver) from its steady state
    with the steady thrust held (open loop) and with ``design`` fed back (closed loop).

    Returns per loop the critical parameters and the ship's practicality figures, the
    datasets, and the reductions [%] (see :mod:`tetherdyn.control.performance`).
    """
    from ..model import build_model  # noqa: PLC0415
    from ..simulate import simulate  # noqa: PLC0415
    from ..steady import solve_steady  # noqa: PLC0415
    from .performance import critical_parameters, reductions  # noqa: PLC0415

    limits = ShipLimits.from_scenario(scenario)
    st = steady if steady is not None else solve_steady(build_model(scenario))
    out: dict = {}
    for label, open_loop in (("open", True), ("closed", False)):
        model = build_model(scenario)
        x0, u0 = set_point(design, model, st)
        ctl = controller_from_design(design, model, limits, interval, x0=x0, u0=u0,
                                     open_loop=open_loop)
        result = simulate(scenario, model=model, y0=st.state, controller=ctl)
        out[label] = {**critical_parameters(result.dataset), **ctl.summary(result.dataset),
                      "dataset": result.dataset}
    crit = ("altitude_deviation_m", "stress_increase_Pa")
    out.update(reductions({k: out["open"][k] for k in crit}, {k: out["closed"][k] for k in crit}))
    return out
