"""LQR feedback through the ship's DP loop (``base.ship.input = "motion"``, docs/control.md).

The linear model of the motion input (:mod:`tetherdyn.solvers.linearize`) has the DP reference
(r_ref, v_ref) as four more states and the reference acceleration a [m/s^2] as its input.
Every ``interval`` seconds :class:`MotionController` reads the plant's state y, advances
its reference exactly over the past interval (r_ref += v_ref dt + a dt^2/2, v_ref += a dt),
commands a = -K [y - x0; ref - ref0], limits it (per body axis |a| <= max_acceleration and
|v_ref + a interval| <= max_speed: the reference the DP loop follows never asks for more)
and hands (t_k, r_ref, v_ref, a) to the model's DP loop (``model.reference``,
:mod:`tetherdyn.physics.ship`), which turns it into thrust within the thruster limits.
The bias thrust (the steady thrust, the DP's feed-forward of the mean pull) is held.

With integral action (:mod:`tetherdyn.control.integral`, the same integrators as the thrust
input's) the command is a = -K dx - K_i xi, the set point is moved to the commanded station
and the anti-windup sees the cut a_command - a_applied of the reference's acceleration and
speed limits.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from tetherdyn.control.integral import controller_integrators
from tetherdyn.control.limits import ShipLimits, acceleration_bounds, practicality

REFERENCE_STATES = ("ship_ref.x", "ship_ref.y", "ship_ref.vx", "ship_ref.vy")


def is_motion(design) -> bool:
    """Whether ``design`` (an LqrDesign) commands the DP reference's acceleration."""
    return bool(design.control_names) and design.control_names[0].startswith("accel_")


def reference_at(reference: np.ndarray, t: float) -> np.ndarray:
    """(x, y, vx, vy) of a DP reference (t_k, x, y, vx, vy, ax, ay) at time t [s]."""
    tau = t - reference[0]
    a = reference[5:7]
    return np.concatenate([reference[1:3] + (reference[3:5] + 0.5 * a * tau) * tau,
                           reference[3:5] + a * tau])


@dataclass
class MotionController:
    """a = -K [y - x0; ref - ref0] through the DP loop, for ``simulate(..., controller=...)``.

    ``K`` (2, n_state + 4) on the model's state order then :data:`REFERENCE_STATES`;
    ``bias`` [N] (3,) the steady thrust; ``integrators`` (an
    :class:`~tetherdyn.control.integral.Integrators` on the same state) or None. With K = 0
    and no integrators the reference stays at the station and the DP loop holds the ship
    there (this input's open loop). ``log`` records each
    update: time, commanded and applied reference acceleration, which axes were limited.
    """

    K: np.ndarray
    x0: np.ndarray  # steady state [model state] + ref0
    bias: np.ndarray  # N (3,)
    model: object
    limits: ShipLimits
    interval: float  # s
    integrators: object | None = None
    log: dict = field(default_factory=lambda: {"time": [], "command": [], "applied": [],
                                               "limited": [], "reference": []})

    def thrust(self, t: float, y: np.ndarray) -> np.ndarray:
        """Set the DP reference for the coming interval; returns the bias thrust [N]."""
        ref = self.model.reference
        state = reference_at(ref, t)
        dx = np.concatenate([y, state]) - self.x0
        command = -self.K @ dx + (self.integrators.feedback() if self.integrators is not None else 0.0)
        lim = self.limits
        lo, hi = acceleration_bounds(lim.to_body(state[2:]), lim, self.interval)
        body = lim.to_body(command)
        applied = lim.to_world(np.clip(body, lo, hi))
        if self.integrators is not None:
            self.integrators.update(dx, command, applied)
        ref[:] = np.concatenate([[t], state, applied])
        self.log["time"].append(t)
        self.log["command"].append(command)
        self.log["applied"].append(applied)
        self.log["limited"].append(np.clip(body, lo, hi) != body)
        self.log["reference"].append(ref.copy())
        return self.bias.copy()

    def dp_thrust(self, dataset) -> np.ndarray:
        """The DP loop's thrust [N] (n, 2) at the run's output samples (from the logged
        references, :func:`tetherdyn.physics.ship.dp_thrust_xy`)."""
        from tetherdyn.physics.ship import dp_thrust_xy  # noqa: PLC0415

        times = np.asarray(self.log["time"])
        refs = self.log["reference"]
        r = dataset["position"].values[:, 0]
        v = dataset["velocity"].values[:, 0]
        out = np.zeros((len(dataset["time"]), 2))
        for k, t in enumerate(dataset["time"].values):
            j = max(int(np.searchsorted(times, t, side="right")) - 1, 0)
            out[k] = dp_thrust_xy(float(t), r[k, 0], r[k, 1], v[k, 0], v[k, 1],
                                  self.model.ship_props, refs[j], self.bias)[:2]
        return out

    def summary(self, dataset) -> dict:
        """Run-summary entries: the ship's effort (DP thrust included) against its limits."""
        n = self.x0.size - len(REFERENCE_STATES)
        out = practicality(dataset, self.model, self.x0[:n], self.limits,
                           thrust=self.dp_thrust(dataset))
        limited = np.array(self.log["limited"]) if self.log["limited"] else np.zeros((0, 2), bool)
        out["control_updates"] = len(self.log["time"])
        out["control_updates_limited"] = int(limited.any(axis=1).sum()) if limited.size else 0
        return out


def motion_controller(design, model, limits: ShipLimits, interval: float, index: np.ndarray,
                      x0: np.ndarray, bias: np.ndarray, open_loop: bool) -> MotionController:
    """:class:`MotionController` of ``design`` on ``model``; ``index`` maps the design's
    first states onto the model's, ``x0`` is in the design's order (model states then the
    reference), ``bias`` the steady thrust [N] (3,). The reference starts at ``x0``'s; with
    integral action the set point is the commanded station
    (:func:`tetherdyn.control.integral.controller_integrators`)."""
    n = len(index)
    full = np.concatenate([index, n + np.arange(len(REFERENCE_STATES))])  # design -> controller
    K = np.zeros((design.K.shape[0], full.size))
    state0 = np.empty(full.size)
    state0[full] = x0
    if not open_loop:
        K[:, full] = design.K
    integrators, set_point = controller_integrators(
        None if open_loop else design.integral, full, model.state_names() + list(REFERENCE_STATES),
        state0, interval)
    model.thrust[:] = bias
    model.reference[:] = 0.0
    model.reference[1:5] = x0[n:]
    return MotionController(K=K, x0=set_point, bias=np.asarray(bias, float).copy(), model=model,
                            limits=limits, interval=interval, integrators=integrators)
