"""Gust cases and the critical parameters: how much a controller reduces them.

The critical parameters of a run (thesis ch. 1 and 9) are the balloon's peak altitude
deviation from the steady state, max_t |z_b(t) - z_b(0)| [m], and the peak increase of the
maximum longitudinal stress over its steady value, max_t (sigma(t) - sigma(0)) [Pa]; a run
starts at the steady state. The reduction of a closed loop is 1 - closed / open [-].

The two gust cases are 1-cos gusts of 10 m/s over 180 s in the jet band (10-14 km, 1 km
cosine tapers), along x (in-plane) and y (out-of-plane), as in the VHATB study cases.
In the linear model they enter through the band offsets ``wind_x_jet`` / ``wind_y_jet``
(same band, sharp edges). :func:`linear_gust_response` runs the sampled loop exactly: the
plant discretised with a zero-order hold at the control interval, u_k = -K dx_k.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

GUST_START = 60.0  # s
GUST = {"shape": "one-minus-cosine", "amplitude": 10.0, "duration": 180.0,
        "altitude": [10000.0, 14000.0], "taper": 1000.0}
CASES = {"in-plane": "x", "out-of-plane": "y"}  # case -> gust axis
CHANNEL = {"in-plane": "wind_x_jet", "out-of-plane": "wind_y_jet"}


def gust_scenario(scenario, case: str, *, duration: float, start: float = GUST_START):
    """Copy of ``scenario`` with only the ``case`` gust (starting at ``start`` s) and
    ``simulation.duration = duration`` s."""
    from tetherdyn.scenarios.schema.environment import Gust  # noqa: PLC0415

    sc = scenario.model_copy(deep=True)
    sc.environment.gusts = [Gust(axis=CASES[case], start=start, **GUST)]
    sc.simulation.duration = float(duration)
    sc._source_dir = scenario.source_dir
    return sc


def gust_signal(t: np.ndarray, start: float = GUST_START) -> np.ndarray:
    """The 1-cos gust speed [m/s] at times t [s]."""
    tau = (np.asarray(t, float) - start) / GUST["duration"]
    inside = (tau >= 0.0) & (tau <= 1.0)
    return np.where(inside, 0.5 * GUST["amplitude"] * (1.0 - np.cos(2.0 * math.pi * tau)), 0.0)


def critical_parameters(dataset) -> dict:
    """Peak altitude deviation [m] and peak max-stress increase [Pa] of a run from rest."""
    z = dataset["balloon_altitude"].values
    s = dataset["max_longitudinal_stress"].values
    return {"altitude_deviation_m": float(np.max(np.abs(z - z[0]))),
            "stress_increase_Pa": float(np.max(s - s[0]))}


def reductions(open_loop: dict, closed_loop: dict) -> dict:
    """Percent reduction 100 (1 - closed/open) of each critical parameter (None when the
    open loop's value is below 1e-9 of the largest, i.e. zero to first order)."""
    floor = 1e-9 * max(abs(v) for v in open_loop.values())
    return {f"{key}_reduction_pct": 100.0 * (1.0 - closed_loop[key] / open_loop[key])
            if open_loop[key] > floor else None for key in open_loop}


def n_dof(lm) -> int:
    """The linear model's coordinates (its states are dq, dq', then any ship reference)."""
    return sum(1 for name in lm.state_names if name.startswith("node") and ".v" not in name)


@dataclass
class SampledPlant:
    """x_{k+1} = Phi x_k + Gamma_u u_k + Gamma_w w_k (zero-order hold over ``dt`` s)."""

    Phi: np.ndarray
    Gamma_u: np.ndarray
    Gamma_w: np.ndarray
    dt: float

    @classmethod
    def from_linear_model(cls, lm, dt: float) -> "SampledPlant":
        A = np.asarray(lm.A, float)
        B = np.asarray(lm.B, float)
        n, m = B.shape
        aug = np.zeros((n + m, n + m))
        aug[:n, :n] = A * dt
        aug[:n, n:] = B * dt
        e = sla.expm(aug)
        return cls(e[:n, :n], e[:n, n:n + lm.n_control], e[:n, n + lm.n_control:], dt)

    def closed_loop_radius(self, K: np.ndarray) -> float:
        """Spectral radius of Phi - Gamma_u K (below 1: the sampled loop is stable)."""
        return float(np.max(np.abs(np.linalg.eigvals(self.Phi - self.Gamma_u @ K))))


def linear_gust_response(lm, K, case: str, plant: SampledPlant,
                         duration: float = 1200.0, start: float = GUST_START) -> dict:
    """Peaks of the sampled linear loop u = -K dx under the ``case`` gust (K = 0: open loop;
    ``K`` may also be a law, a callable dx -> u [N]).

    Returns the critical parameters (altitude deviation [m], max-stress increase [Pa]), the
    peak out-of-plane lean balloon_y - ship_y [m] (the out-of-plane critical parameters are
    even in it, hence zero to first order: the lean is their linear proxy) and the ship's
    peak displacement [m], speed [m/s] and thrust change [N] (no saturation). The measured
    deviation is dx = x + [0; M^-1 B_wdot] dw (the state definition of
    :mod:`tetherdyn.solvers.linearize`).
    """
    nc = lm.n_control
    nd = n_dof(lm)
    j = list(lm.input_names).index(CHANNEL[case])
    gw = plant.Gamma_w[:, j - nc]
    measure = np.zeros(len(lm.state_names))
    measure[nd:2 * nd] = np.asarray(lm.B, float)[:nd, j]  # M^-1 B_wdot column
    C = np.asarray(lm.C, float)
    Dw = np.asarray(lm.D, float)[:, j]
    rows = {name: i for i, name in enumerate(lm.output_names)}
    ship = [lm.state_names.index(n) for n in ("node0.x", "node0.y", "node0.vx", "node0.vy")]
    t = np.arange(0.0, duration + 0.5 * plant.dt, plant.dt)
    w = gust_signal(t, start)
    x = np.zeros(len(lm.state_names))
    peaks = {"altitude_deviation_m": 0.0, "stress_increase_Pa": 0.0, "lean_m": 0.0,
             "ship_displacement_m": 0.0, "ship_speed_m_s": 0.0, "thrust_change_N": 0.0}
    law = K if callable(K) else (lambda dx: -K @ dx)
    for wk in w:
        dx = x + measure * wk
        u = law(dx)
        y = C @ x + Dw * wk
        peaks["altitude_deviation_m"] = max(peaks["altitude_deviation_m"], abs(y[rows["balloon_altitude"]]))
        peaks["stress_increase_Pa"] = max(peaks["stress_increase_Pa"], y[rows["max_stress"]])
        peaks["lean_m"] = max(peaks["lean_m"], abs(y[rows["balloon_y"]] - y[rows["ship_y"]]))
        peaks["ship_displacement_m"] = max(peaks["ship_displacement_m"], math.hypot(dx[ship[0]], dx[ship[1]]))
        peaks["ship_speed_m_s"] = max(peaks["ship_speed_m_s"], math.hypot(dx[ship[2]], dx[ship[3]]))
        peaks["thrust_change_N"] = max(peaks["thrust_change_N"], float(np.max(np.abs(u))) if u.size else 0.0)
        x = plant.Phi @ x + plant.Gamma_u @ u + gw * wk
    return peaks


def linear_gust_table(lm, K: np.ndarray, interval: float, duration: float = 1200.0,
                      plant: SampledPlant | None = None, integral=None, rolloff=None) -> dict:
    """For each gust case: open- and closed-loop linear peaks and the reductions [%];
    ``integral`` (IntegralGains) adds the design's integrators to the closed loop, ``rolloff``
    (RolloffGains) the thrusters' filter of a roll-off designed into the gain."""
    from tetherdyn.control.integral import sampled_law  # noqa: PLC0415 (integral builds on lqr, not on this module)

    plant = plant or SampledPlant.from_linear_model(lm, interval)
    zero = np.zeros_like(K)
    out = {}
    for case in CASES:
        open_ = linear_gust_response(lm, zero, case, plant, duration)
        closed = linear_gust_response(lm, K if integral is None and rolloff is None else sampled_law(
            lambda dx, ints: -K @ dx + (ints.feedback() if ints is not None else 0.0), integral, interval,
            rolloff), case, plant, duration)
        crit = ("altitude_deviation_m", "stress_increase_Pa", "lean_m")
        out[case] = {"open": open_, "closed": closed,
                     **reductions({k: open_[k] for k in crit}, {k: closed[k] for k in crit})}
    return out


def disturbance_system(lm, K: np.ndarray, channels: list[str], outputs: list[str]):
    """python-control StateSpace from the wind ``channels`` [m/s] to the cost ``outputs``
    (names of :func:`tetherdyn.control.lqr.cost_matrices`) under u = -K dx (K = 0: open loop).

    With dx = x + E dw (E = [0; M^-1 B_wdot]) the loop is x' = (A - B_u K) x + (B_w - B_u K E) dw.
    """
    import control  # noqa: PLC0415

    from tetherdyn.control.lqr import cost_matrices  # noqa: PLC0415

    nc = lm.n_control
    nd = n_dof(lm)
    cols = [list(lm.input_names).index(c) for c in channels]
    B = np.asarray(lm.B, float)
    Bu, Bw = B[:, :nc], B[:, cols]
    E = np.zeros_like(Bw)
    E[nd:2 * nd] = B[:nd, cols]
    cz, _ = cost_matrices(lm, outputs)
    dz = np.zeros((len(outputs), len(cols)))
    for i, name in enumerate(outputs):  # feedthrough of the wind (outputs over dq')
        if name in lm.output_names:
            dz[i] = np.asarray(lm.D, float)[lm.output_names.index(name), cols]
    return control.ss(np.asarray(lm.A, float) - Bu @ K, Bw - Bu @ K @ E, cz, dz)
