"""Linear against nonlinear response to a small gust (docs/validation.md).

A 6 m balloon on a 100 m line (10 elements, drag on both, fluid inertia on) in a uniform
5 m/s wind of constant density is hit by a 1-cos gust along x over the whole height,
of amplitude a = 0.2 % of the wind speed U, lasting about half the pendulum period.
The nonlinear model is integrated from its steady state; the linear model of
:func:`tetherdyn.solvers.linearize.linearize` (closed form) is driven by the same gust on its
``wind_x_full`` input (the balloon's fluid-inertia force enters through the state
shift of the linear model) and integrated exactly for piecewise-linear input
(``scipy.signal.lsim``). Compared: the peak deviations of the balloon's downwind
position, altitude and the top tension, and the largest difference over the whole
history relative to the peak.

Tolerance: the first neglected term of the quadratic drag is a/(2U) of the linear
response, the geometric nonlinearity of the same order; with a = 0.002 U that is
1e-3, and the tolerance is 3e-3 (SAFETY 1.5 x 2 such terms); halving a halves the
measured differences. The integration error (rtol 1e-9) is below 1e-5 of the response;
the linear interpolation of the gust between the 0.02 s samples adds about 2e-4 to the
tension difference (the fluid-inertia force follows dw/dt).
"""
from __future__ import annotations

import numpy as np
from scipy import signal

from tetherdyn.solvers.linearize import linearize
from tetherdyn.solvers.simulate import simulate
from tetherdyn.validation import CaseResult, Check, register
from tetherdyn.validation.common import scenario

WIND = 5.0  # m/s
RELATIVE_AMPLITUDE = 0.002  # gust amplitude / wind speed
START, DURATION, END = 2.0, 10.0, 40.0  # s
TOLERANCE = 3.0e-3
OUTPUTS = ("balloon_x", "balloon_altitude", "top_tension")


def gust_scenario():
    """(scenario, gust amplitude [m/s]) of the case."""
    amplitude = RELATIVE_AMPLITUDE * WIND
    gust = {"shape": "one-minus-cosine", "axis": "x", "amplitude": amplitude, "start": START,
            "duration": DURATION}
    return scenario(
        "linear-vs-nonlinear",
        {"length": 100.0, "elements": 10, "outer_diameter": 0.01, "wall_density": 1000.0,
         "youngs_modulus": 1.0e9, "axial_damping_ratio": 0.05, "drag_coefficient": 1.2,
         "added_mass_coefficient": 1.0, "buoyancy": True},
        environment={"wind": {"profile": "uniform", "speed": WIND}, "gusts": [gust]},
        balloon={"diameter": 6.0, "envelope_mass": 20.0, "gas_mass": 10.0,
                 "drag_coefficient": 0.5, "added_mass_coefficient": 0.5, "fluid_inertia": True},
        simulation={"duration": END, "output_interval": 0.02, "initial": "steady",
                    "rtol": 1e-9, "atol_position": 1e-12}), amplitude


def responses():
    """(time, nonlinear deviations, linear deviations) of OUTPUTS, each (nt, 3)."""
    sc, amplitude = gust_scenario()
    run = simulate(sc)
    ds = run.dataset
    t = ds["time"].values
    nonlinear = np.column_stack([ds["balloon_position"].sel(xyz="x").values,
                                 ds["balloon_altitude"].values, ds["top_tension"].values])
    nonlinear = nonlinear - nonlinear[0]
    lm = linearize(sc, "closed-form")
    s = np.clip((t - START) / DURATION, 0.0, 1.0)
    gust = 0.5 * amplitude * (1.0 - np.cos(2.0 * np.pi * s))
    u = np.zeros((t.size, len(lm.input_names)))
    u[:, lm.index("input", "wind_x_full")] = gust
    _, y, _ = signal.lsim((lm.A, lm.B, lm.C, lm.D), u, t)
    linear = y[:, [lm.index("output", name) for name in OUTPUTS]]
    return t, nonlinear, linear


@register("linear-vs-nonlinear", "linear model against the nonlinear model, small gust",
          fast=False, plot="responses")
def linear_vs_nonlinear_case() -> CaseResult:
    t, nonlinear, linear = responses()
    checks = []
    basis = (f"first neglected drag and geometry terms ~ a/(2U) = {RELATIVE_AMPLITUDE / 2:g} "
             f"each, x {TOLERANCE / RELATIVE_AMPLITUDE:g}")
    for k, name in enumerate(OUTPUTS):
        peak = int(np.argmax(np.abs(linear[:, k])))
        checks.append(Check(f"peak {name} deviation", float(linear[peak, k]),
                            float(nonlinear[peak, k]), TOLERANCE, "", True, basis))
        scale = float(np.max(np.abs(nonlinear[:, k])))
        checks.append(Check(f"max |linear - nonlinear| / peak, {name}", 0.0,
                            float(np.max(np.abs(linear[:, k] - nonlinear[:, k])) / scale),
                            TOLERANCE, "", False, basis))
    return CaseResult("linear-vs-nonlinear", "linear vs nonlinear, small gust", checks,
                      data={"time": t, "nonlinear": nonlinear, "linear": linear,
                            "outputs": list(OUTPUTS)})
