"""The ship's limits (thrust per thruster group, speed, acceleration) and the forces on the
ship besides its thrust: the bounds a command must respect, and how close a run came to them."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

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
