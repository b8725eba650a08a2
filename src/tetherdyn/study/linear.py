"""The study's linear model about the trimmed steady state: modes and frequency responses.

One linearisation (:func:`tetherdyn.solvers.linearize.linearize`, numerical route) serves both: the
natural modes sorted for the report (:func:`tetherdyn.solvers.modes.mode_tables`), and the Bode
magnitudes |G(j omega)| from the wind-band offsets [m/s] to the critical parameters, open loop
(trim thrust held, K = 0) and closed loop (the scenario's nominal LQR design)
(:func:`tetherdyn.control.performance.disturbance_system`).
"""
from __future__ import annotations

import dataclasses

import numpy as np

from tetherdyn.solvers.linearize import linearize
from tetherdyn.solvers.modes import mode_tables, modes_of

MODE_COUNT = 48  # lowest modes computed: enough to reach the first axial (bounce) mode
MODES_PER_KIND = 6
OMEGA = np.logspace(-4.0, 0.7, 300)  # rad/s, past the first axial mode (~0.3 rad/s)
# (output of the linear model, unit, scale, wind channels): the in-plane winds drive the
# altitude and stress, the out-of-plane ones the lean (altitude and stress are even in y)
CHANNELS = [("balloon_altitude", "m", 1.0, ("wind_x_full", "wind_x_jet", "wind_x_top")),
            ("max_stress", "MPa", 1e-6, ("wind_x_full", "wind_x_jet", "wind_x_top")),
            ("lean_y", "m", 1.0, ("wind_y_full", "wind_y_jet", "wind_y_top"))]


def linear_section(trim) -> dict:
    """{"modes": ..., "frequency_response": ...} about ``trim`` (:class:`.steady_profile.Trim`);
    a failure propagates (the study records the case as failed with its message)."""

    lm = linearize(trim.model, steady=trim.steady)
    return {"modes": _modes(lm, trim.model), "frequency_response": _responses(lm, trim)}


def _modes(lm, model) -> dict:
    ms = modes_of(lm, model, MODE_COUNT, "design wind")
    tables = mode_tables(ms, MODES_PER_KIND)
    return {"status": "ok", **dataclasses.asdict(tables), "warnings": list(ms.warnings)}


def _responses(lm, trim) -> dict:
    from tetherdyn.control.lqr import design_lqr  # noqa: PLC0415
    from tetherdyn.control.margins import frequency_response  # noqa: PLC0415
    from tetherdyn.control.performance import disturbance_system  # noqa: PLC0415

    sc = trim.model.scenario
    weights = sc.control.weights.model_dump() if sc.control is not None else {}
    design = design_lqr(lm, weights, max_thrust=sc.base.ship.max_thrust)
    panels = []
    for output, unit, scale, channels in CHANNELS:
        panel = {"output": output, "unit": unit, "channels": list(channels)}
        for loop, K in (("open", np.zeros_like(design.K)), ("closed", design.K)):
            g = np.abs(frequency_response(disturbance_system(lm, K, list(channels), [output]),
                                          OMEGA))[:, 0, :] * scale
            panel[loop] = g.T.tolist()  # (channel, omega)
        panels.append(panel)
    bands = {name: (lo, hi) for name, _, lo, hi in lm.wind_bands}
    return {"status": "ok", "omega_rad_s": OMEGA.tolist(), "panels": panels,
            "weights": design.weights,
            "bands": {name: [lo if np.isfinite(lo) else None, hi if np.isfinite(hi) else None]
                      for name, (lo, hi) in bands.items()}}
