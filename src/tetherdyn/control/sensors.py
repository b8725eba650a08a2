"""Sensors a ship could carry: measurement functions of the nonlinear state, their linear
rows, and noisy samples (docs/control.md, output feedback).

Each signal of :data:`SIGNALS` is a function of the node positions r and velocities v
[m, m/s] and of the element tensions and directions the model computes at that state:

- ``ship_position`` (x, y) and ``ship_velocity`` (vx, vy) of node 0: the ship's GNSS;
- ``balloon_position`` (x, y, z) of the top node: GNSS on the balloon;
- ``base_tension``: tension of the base element [N] (load pin at the tether's foot);
- ``base_angle``: inclination of the base element in the x-z and y-z planes,
  atan2(e_x, e_z) and atan2(e_y, e_z) [rad] (inclinometer on the tether's foot);
- ``top_tension``: tension of the top element [N] (load pin at the balloon).

The measurement matrix C of the linear model is the Jacobian of these functions at the
steady state by central differences (:func:`measurement_matrix`), so the estimator's model
and the nonlinear loop's measurements come from the same function. Noise figures, sample
rates and delays come from the data sheets named in
:class:`tetherdyn.scenarios.schema.control.Sensors`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tetherdyn.errors import ScenarioError

SIGNALS: dict[str, tuple[str, ...]] = {  # signal -> its channels
    "ship_position": ("x", "y"),
    "ship_velocity": ("vx", "vy"),
    "balloon_position": ("x", "y", "z"),
    "base_tension": ("T",),
    "base_angle": ("xz", "yz"),
    "top_tension": ("T",),
}
POSITION_STEP = 1e-3  # m, central-difference step for positions
VELOCITY_STEP = 1e-4  # m/s, for velocities


def signal_values(name: str, r: np.ndarray, v: np.ndarray, work) -> np.ndarray:
    """Noise-free value of signal ``name`` (units in the module docstring)."""
    if name == "ship_position":
        return r[0, :2].copy()
    if name == "ship_velocity":
        return v[0, :2].copy()
    if name == "balloon_position":
        return r[-1].copy()
    if name == "base_tension":
        return np.array([work.tension[0]])
    if name == "top_tension":
        return np.array([work.tension[-1]])
    if name == "base_angle":
        e = work.unit[0]
        return np.array([math.atan2(e[0], e[2]), math.atan2(e[1], e[2])])
    raise ScenarioError(f"unknown sensor signal {name!r}", [f"allowed: {', '.join(SIGNALS)}"])


def measure(model, t: float, y: np.ndarray, names: list[str]) -> np.ndarray:
    """The signals ``names`` stacked, at state y of ``model`` at time t [s]."""
    r, v = model.nodes(t, y)
    return np.concatenate([signal_values(n, r, v, model.work) for n in names])


def channel_names(names: list[str]) -> list[str]:
    """'signal.channel' of every measured channel, in :func:`measure`'s order."""
    return [f"{n}.{c}" for n in names for c in SIGNALS[n]]


def measurement_matrix(model, x0: np.ndarray, names: list[str]) -> np.ndarray:
    """C (n_channels, n_state) = d measure / dy at x0 (model state order), central differences
    with steps POSITION_STEP / VELOCITY_STEP (errors O(h^2) of smooth functions)."""
    n = x0.size
    half = n // 2
    C = np.empty((len(channel_names(names)), n))
    y = np.array(x0, float)
    for j in range(n):
        h = POSITION_STEP if j < half else VELOCITY_STEP
        y[j] = x0[j] + h
        hi = measure(model, 0.0, y, names)
        y[j] = x0[j] - h
        lo = measure(model, 0.0, y, names)
        y[j] = x0[j]
        C[:, j] = (hi - lo) / (2.0 * h)
    return C


@dataclass
class SensorSet:
    """The measured channels and their data-sheet figures.

    ``noise`` [channel unit] per channel, ``rate`` [Hz] and ``delay`` [s] per signal.
    """

    names: list[str]
    noise: np.ndarray
    rate: np.ndarray
    delay: np.ndarray

    @classmethod
    def from_estimator(cls, estimator) -> "SensorSet":
        """The ``use``d sensors of a :class:`tetherdyn.scenarios.schema.control.Estimator`."""
        specs = [getattr(estimator.sensors, n) for n in estimator.use]
        return cls(names=list(estimator.use),
                   noise=np.concatenate([[s.noise] * len(SIGNALS[n]) for n, s in zip(estimator.use, specs)]),
                   rate=np.array([s.rate for s in specs]), delay=np.array([s.delay for s in specs]))

    @property
    def channels(self) -> list[str]:
        return channel_names(self.names)

    def delay_steps(self, interval: float) -> int:
        """Whole control intervals by which every sample is late: the largest delay rounded up
        (a sample of t_k is used at t_{k+m}; 0 only when no sensor has a delay)."""
        return int(max(math.ceil(d / interval - 1e-9) for d in self.delay))

    def check_rates(self, interval: float) -> None:
        """Refuse a sensor sampled less often than once per control interval."""
        slow = [f"control.estimator.sensors.{n}.rate = {r:g} Hz: below one sample per "
                f"control.interval = {interval:g} s (allowed: >= {1.0 / interval:g} Hz)"
                for n, r in zip(self.names, self.rate) if r * interval < 1.0 - 1e-12]
        if slow:
            raise ScenarioError("a sensor is too slow for the control interval", slow)
