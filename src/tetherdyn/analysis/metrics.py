"""Critical parameters of a disturbance run and the reductions achieved by control.

The thesis's critical parameters (ch. 9), both relative to the equilibrium at t = 0:
peak balloon altitude deviation max_t |z_b(t) - z_b(0)| [m], and peak increase of the maximum
longitudinal stress max_t sigma_l,max(t) - sigma_l,max(0) [Pa] (axial + bending fibre stress).
Ship effort: peak horizontal displacement, speed and acceleration of node 0, peak change of the
control force from its trim value, and each against the ship's limits (per horizontal axis, as
:class:`tetherdyn.scenarios.schema.ends.Ship` defines them).

Whether a run was long enough (:func:`settling`): over the last quarter of the run (the end
window), the ship must not be moving away (its distance from the start grew by less than
10 % of the peak, or it moves slower than 2.5 % of its speed limit), and each critical
parameter's |deviation| must stay below half of its peak. A run that fails either was cut
short: its peak is not the case's peak.

A persistent disturbance (a step of the wind) has no return to zero: its response must instead
hold a new constant (:func:`holding`). Over the last HOLD_WINDOW = 20 min of the run (at most the
end window), the ship's horizontal displacement and the balloon's altitude deviation from t = 0
are described by the line through the mean values of the window's two halves; the line's change
over the window (drift) and the largest distance from it (oscillation) must each stay within
HOLD_FRACTION = 5 % of the quantity's peak over the run (the 5 % settling band of a step
response), and no thrust axis may reach its limit.
"""
from __future__ import annotations

import math

import numpy as np

CRITICAL = ("altitude_deviation_m", "stress_increase_Pa")
END_WINDOW = 0.25  # fraction of the run at its end in which settling is judged
UNSETTLED_FRACTION = 0.5  # |deviation| in the end window / peak above which it has not settled
DRIFT_GROWTH = 0.1  # growth of the ship's distance in the end window / peak distance
DRIFT_SPEED = 0.025  # mean speed in the end window / speed limit
HOLD_WINDOW = 1200.0  # s, end window in which a persistent disturbance's response must hold
HOLD_FRACTION = 0.05  # allowed drift and oscillation in the hold window / the quantity's peak
SATURATED = 1.0 - 1e-6  # |thrust| / limit at or above which an axis counts as saturated


def critical_parameters(ds, ship=None, persistent: bool = False) -> dict:
    """Critical parameters, ship effort and settling of one results dataset (see module doc);
    ``ship`` (the scenario's :class:`~tetherdyn.scenarios.schema.ends.Ship`) adds the limits;
    ``persistent``: the disturbance is held (a step), judged by :func:`holding`."""
    z = ds["balloon_altitude"].values
    s = ds["max_longitudinal_stress"].values
    t = ds["time"].values
    ship_r = ds["position"].values[:, 0, :2]
    ship_v = ds["velocity"].values[:, 0, :2]
    dt = np.diff(t)
    acc = np.diff(ship_v, axis=0) / dt[:, None] if t.size > 1 else np.zeros((0, 2))
    out = {
        "altitude_deviation_m": float(np.max(np.abs(z - z[0]))),
        "stress_increase_Pa": float(np.max(s) - s[0]),
        "equilibrium_altitude_m": float(z[0]),
        "equilibrium_stress_Pa": float(s[0]),
        "ship_displacement_m": float(np.max(np.linalg.norm(ship_r - ship_r[0], axis=1))),
        "ship_speed_m_s": float(np.max(np.linalg.norm(ship_v, axis=1))),
        "ship_acceleration_m_s2": float(np.max(np.linalg.norm(acc, axis=1))) if acc.size else 0.0,
        "balloon_offset_change_m": float(np.max(np.linalg.norm(
            ds["balloon_position"].values[:, :2] - ds["balloon_position"].values[0, :2], axis=1))),
    }
    if "thrust" in ds:
        f = ds["thrust"].values[:, :2]
        out["thrust_change_N"] = float(np.max(np.linalg.norm(f - f[0], axis=1)))
        out["thrust_peak_N"] = float(np.max(np.abs(f)))
    out.update(ship_effort(ds, ship) if ship is not None else {})
    if persistent:
        out.update(holding(ds, ship.max_thrust if ship is not None else math.inf))
    else:
        out.update(settling(ds, ship.max_speed if ship is not None else math.inf))
    return out


def ship_effort(ds, ship) -> dict:
    """Peak per-axis thrust, speed and acceleration of the ship against its limits (fractions),
    the peak displacement and the share of output samples with a saturated thrust axis."""
    t = ds["time"].values
    v = ds["velocity"].values[:, 0, :2]
    acc = np.diff(v, axis=0) / np.diff(t)[:, None] if t.size > 1 else np.zeros((1, 2))
    out = {"ship_speed_axis_m_s": float(np.max(np.abs(v))),
           "ship_acceleration_axis_m_s2": float(np.max(np.abs(acc))),
           "ship_max_thrust_N": ship.max_thrust, "ship_max_speed_m_s": ship.max_speed,
           "ship_max_acceleration_m_s2": ship.max_acceleration}
    out["ship_speed_fraction"] = out["ship_speed_axis_m_s"] / ship.max_speed
    out["ship_acceleration_fraction"] = out["ship_acceleration_axis_m_s2"] / ship.max_acceleration
    if "thrust" in ds:
        f = np.abs(ds["thrust"].values[:, :2])
        out["ship_thrust_axis_N"] = float(np.max(f))
        out["ship_thrust_fraction"] = out["ship_thrust_axis_N"] / ship.max_thrust
        out["ship_saturated_fraction"] = float(np.mean(np.any(f >= SATURATED * ship.max_thrust, axis=1)))
    return out


def settling(ds, max_speed: float = math.inf) -> dict:
    """End-window measures (see module doc): for each critical parameter the ratio of its peak
    |deviation| in the end window to its overall peak; the ship's mean speed there and the growth
    of its distance from the start; and the verdict ``cut_short`` with its reasons."""
    t = ds["time"].values
    n = t.size
    start = min(int(np.floor((1.0 - END_WINDOW) * n)), max(n - 2, 0))
    series = {"altitude_deviation_m": ds["balloon_altitude"].values,
              "stress_increase_Pa": ds["max_longitudinal_stress"].values}
    out, reasons = {}, []
    for key, x in series.items():
        dev = np.abs(x - x[0])
        peak = float(np.max(dev))
        frac = float(np.max(dev[start:]) / peak) if peak > 0 else 0.0
        out[f"{key}_end_fraction"] = frac
        if frac > UNSETTLED_FRACTION:
            reasons.append(f"{key.split('_')[0]} still at {100 * frac:.0f} % of its peak at the end")
    ship = ds["position"].values[:, 0, :2]
    dist = np.linalg.norm(ship - ship[0], axis=1)
    speed = np.linalg.norm(ds["velocity"].values[start:, 0, :2], axis=1)
    growth = float(dist[-1] - dist[start])
    out["ship_end_speed_m_s"] = float(np.mean(speed)) if speed.size else 0.0
    out["ship_end_drift_m"] = growth
    peak_dist = float(np.max(dist))
    if (peak_dist > 0 and growth > DRIFT_GROWTH * peak_dist
            and out["ship_end_speed_m_s"] > DRIFT_SPEED * max_speed):
        reasons.append(f"ship still moving away at {out['ship_end_speed_m_s']:.2f} m/s "
                       f"({growth:.0f} m in the last {100 * END_WINDOW:.0f} % of the run)")
    out["cut_short"] = bool(reasons)
    out["cut_short_reasons"] = reasons
    return out


def _trend(t: np.ndarray, x: np.ndarray) -> tuple[float, float, np.ndarray]:
    """(drift, oscillation, level) of samples ``x`` [m] (rows: times ``t`` [s]; columns: the
    components of a vector) about the line through the centroids of the two halves of ``t``
    (a least-squares line would take part of an oscillation for drift): the line's change over
    ``t`` and the largest distance from it (norms over the components), and its value at the
    end (a vector)."""
    x = x.reshape(t.size, -1)
    half = t < 0.5 * (t[0] + t[-1])
    t1, t2 = np.mean(t[half]), np.mean(t[~half])
    m1, m2 = np.mean(x[half], axis=0), np.mean(x[~half], axis=0)
    slope = (m2 - m1) / (t2 - t1)
    residual = x - (m2 + np.outer(t - t2, slope))
    return (float(np.linalg.norm(slope) * (t[-1] - t[0])),
            float(np.max(np.linalg.norm(residual, axis=1))), m2 + slope * (t[-1] - t2))


def holding(ds, max_thrust: float = math.inf) -> dict:
    """Whether the response to a persistent disturbance holds a new constant (see module doc):
    the hold window [s]; for the ship (``hold_ship_*``, horizontal displacement) and the altitude
    (``hold_altitude_*``, deviation from t = 0) the drift and oscillation in it, their allowed
    size (HOLD_FRACTION of the peak) and the level held [m] (the altitude's signed); the largest
    thrust per axis there / ``max_thrust``; the ship's mean speed there; ``cut_short`` and its
    reasons."""
    t = ds["time"].values
    window = min(HOLD_WINDOW, END_WINDOW * float(t[-1] - t[0]))
    sel = t >= t[-1] - window
    if np.count_nonzero(sel) < 3:
        sel[-3:] = True
    ship = ds["position"].values[:, 0, :2]
    z = ds["balloon_altitude"].values
    series = {"ship": ship - ship[0], "altitude": z - z[0]}
    out, reasons = {"hold_window_s": float(t[-1] - t[sel][0])}, []
    for name, x in series.items():
        peak = float(np.max(np.linalg.norm(x.reshape(t.size, -1), axis=1)))
        drift, osc, level = _trend(t[sel], x[sel])
        allowed = HOLD_FRACTION * peak
        out.update({f"hold_{name}_drift_m": drift, f"hold_{name}_oscillation_m": osc,
                    f"hold_{name}_allowed_m": allowed, f"hold_{name}_peak_m": peak,
                    f"hold_{name}_level_m": float(np.linalg.norm(level) if name == "ship" else level[0])})
        for what, value in (("drifts", drift), ("oscillates", osc)):
            if value > allowed:
                reasons.append(f"{name} {what} {value:.3g} m in the last "
                               f"{out['hold_window_s'] / 60:.0f} min (allowed {allowed:.3g} m, "
                               f"{100 * HOLD_FRACTION:g} % of its {peak:.3g} m peak)")
    speed = np.linalg.norm(ds["velocity"].values[sel, 0, :2], axis=1)
    out["ship_end_speed_m_s"] = float(np.mean(speed))
    if "thrust" in ds:
        frac = float(np.max(np.abs(ds["thrust"].values[sel, :2]))) / max_thrust
        out["hold_thrust_fraction"] = frac
        if frac >= SATURATED:
            reasons.append(f"thrust at its limit in the last {out['hold_window_s'] / 60:.0f} min")
    out["cut_short"] = bool(reasons)
    out["cut_short_reasons"] = reasons
    return out


def reduction(open_value: float, closed_value: float) -> float:
    """Percentage reduction 100 (1 - closed/open) [%]; NaN when the open-loop value is ~0."""
    if not (math.isfinite(open_value) and math.isfinite(closed_value)) or abs(open_value) < 1e-12:
        return math.nan
    return 100.0 * (1.0 - closed_value / open_value)
