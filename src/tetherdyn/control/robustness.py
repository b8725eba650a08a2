"""The nominal gain on off-nominal plants: stability and performance (docs/control.md).

Each case changes one parameter of the scenario (balloon drag coefficient, wind-profile
scale, balloon mass, tether axial stiffness EA, tether drag coefficient), finds that
plant's own steady state and linear model, and applies the nominal gain K about it (the
set point is the plant's trim, as a slowly adapting reference would give; the gain is not
redesigned). Reported per case: the largest real part of the closed-loop poles
eig(A' - B' K) [1/s], the spectral radius of the sampled loop at the control interval,
the simultaneous input disk margin, and the linear gust performance (open loop vs closed
loop, :func:`tetherdyn.control.performance.linear_gust_table`); optionally (``nonlinear``)
the nonlinear gust runs of :func:`tetherdyn.control.closed_loop.compare_open_closed`.

Reuse: the nominal plant is the design's own linear model when the caller has it, and each
off-nominal steady state starts from the nominal equilibrium (a neighbouring state: Newton
converges in a few iterations, without the continuous-cable start); the steady solver falls
back to its own starts if that one fails.
"""
from __future__ import annotations

from typing import Callable

import numpy as np

from tetherdyn.control.closed_loop import compare_open_closed
from tetherdyn.control.performance import CASES as GUST_CASES
from tetherdyn.control.performance import gust_scenario
from tetherdyn.errors import ScenarioError

# (label, parameter, values): "scale" multiplies the nominal value, "set" replaces it
CASES: list[tuple[str, str, str, list[float]]] = [
    ("balloon Cd", "balloon.drag_coefficient", "set", [0.15, 0.4, 0.7]),
    ("wind scale", "environment.wind_scale", "scale", [0.7, 1.3]),
    ("balloon mass", "balloon_mass", "scale", [0.9, 1.1]),
    ("EA", "tether.youngs_modulus", "scale", [0.8, 1.2]),
    ("tether Cd", "tether.drag_coefficient", "set", [0.5, 0.8]),
]


def off_nominal(scenario, parameter: str, mode: str, value: float):
    """Copy of ``scenario`` with one parameter changed (see :data:`CASES`).

    ``balloon_mass`` scales the balloon's total mass (envelope + payload + gas) by changing
    the envelope's mass, so the lift gas (and the buoyancy) stays the same.
    """
    from tetherdyn.model.build import build_model  # noqa: PLC0415

    sc = scenario.model_copy(deep=True)
    sc._source_dir = scenario.source_dir
    if parameter == "balloon_mass":
        total = build_model(scenario).balloon.mass
        envelope = sc.balloon.envelope_mass + (value - 1.0) * total
        if envelope < 0.0:
            raise ScenarioError(f"balloon mass x {value}: the envelope mass would be {envelope:.4g} kg")
        sc.balloon.envelope_mass = envelope
        return sc
    section, key = parameter.rsplit(".", 1)
    owner = sc
    for part in section.split("."):
        owner = getattr(owner, part)
    setattr(owner, key, getattr(owner, key) * value if mode == "scale" else value)
    return sc


def evaluate_plant(lm, design, interval: float) -> dict:
    """Stability, sampled stability, disk margin and linear gust performance of ``design`` on
    ``lm`` (with a roll-off, of the loop with the thrusters' filter: :mod:`tetherdyn.control.rolloff`)."""
    from tetherdyn.control.lqr import closed_loop_matrix  # noqa: PLC0415
    from tetherdyn.control.margins import multiloop_disk_margin  # noqa: PLC0415
    from tetherdyn.control.performance import SampledPlant, linear_gust_table  # noqa: PLC0415
    from tetherdyn.control.rolloff import broken_at_thrust, sampled_radius  # noqa: PLC0415

    if list(lm.state_names) != list(design.state_names):
        raise ScenarioError("the off-nominal plant's states differ from the design's "
                            "(same tether.elements and ends needed)")
    plant = SampledPlant.from_linear_model(lm, interval)
    A, B = np.asarray(lm.A, float), np.asarray(lm.B, float)[:, : lm.n_control]
    if design.rolloff is None:
        loop = (A, B, design.K)
        poles = np.linalg.eigvals(closed_loop_matrix(lm, design.K))
    else:  # the thrusters' filter in the loop, broken at the physical thrust
        loop = broken_at_thrust(A, B, design.K, design.rolloff)
        poles = np.linalg.eigvals(loop[0] - loop[1] @ loop[2])
    return {"max_real_pole": float(np.max(poles.real)),
            "sampled_radius": sampled_radius(plant, design.K, design.rolloff, interval),
            "disk_margin": multiloop_disk_margin(*loop),
            "gusts": linear_gust_table(lm, design.K, interval, plant=plant, rolloff=design.rolloff)}


def plant_model(scenario, start=None):
    """(linear model, steady state) of ``scenario`` about its steady state, the solve started
    from the free coordinates ``start`` [m] when given (then the solver's own starts)."""
    from tetherdyn.model.build import build_model  # noqa: PLC0415
    from tetherdyn.solvers.linearize import linearize  # noqa: PLC0415
    from tetherdyn.solvers.steady import solve_steady  # noqa: PLC0415

    model = build_model(scenario)
    steady = solve_steady(model, start)
    return linearize(model, steady=steady), steady


def plants(cases=CASES) -> list[tuple[str, str | None, str | None, float]]:
    """(label, parameter, mode, value) of each plant, the nominal first."""
    return [("nominal", None, None, 1.0)] + [(label, p, mode, v) for label, p, mode, vals in cases
                                             for v in vals]


def robustness_steps(cases=CASES, nonlinear: bool = False) -> int:
    """How many times :func:`robustness_table` calls ``progress``."""
    return len(plants(cases)) * (1 + (len(GUST_CASES) if nonlinear else 0))


def robustness_table(scenario, design, *, interval: float = 1.0, nonlinear: bool = False,
                     duration: float = 1200.0, cases=CASES, nominal=None,
                     progress: Callable[[str], None] | None = None) -> list[dict]:
    """One row per plant (the nominal first): the case, its value and :func:`evaluate_plant`
    (plus ``nonlinear`` gust comparisons when asked). ``nominal`` is the design's (linear
    model, steady state), if known. ``progress(text)``, if given, is called as each plant
    (and each of its nonlinear gust runs) starts: :func:`robustness_steps` times."""
    report = progress or (lambda text: None)
    rows = []
    start = None
    for label, parameter, mode, value in plants(cases):
        name = label + ("" if parameter is None else f" = {value:g}")
        report(name)
        if parameter is None:
            lm, steady = nominal if nominal is not None else plant_model(scenario)
            sc = scenario
            start = steady.q if steady.converged else None
        else:
            sc = off_nominal(scenario, parameter, mode, value)
            lm, _ = plant_model(sc, start)
        row = {"case": label, "value": value, **evaluate_plant(lm, design, interval)}
        if nonlinear:
            row["nonlinear"] = {}
            for case in GUST_CASES:
                report(f"{name}: nonlinear gust run '{case}'")
                result = compare_open_closed(gust_scenario(sc, case, duration=duration), design,
                                             interval=interval)
                row["nonlinear"][case] = {k: v for k, v in result.items() if k.endswith("_pct")}
        rows.append(row)
    return rows


def flat_rows(rows: list[dict]) -> list[dict]:
    """Table rows: case, value, stability (``sampled_gap`` = 1 - sampled spectral radius, > 0:
    stable) and the reductions [%] per gust case (``<case>_<altitude|stress|lean>_<linear|nonlinear>_pct``)."""
    out = []
    for row in rows:
        flat = {"case": row["case"], "value": row["value"], "max_real_pole": row["max_real_pole"],
                "sampled_radius": row["sampled_radius"],
                "sampled_gap": 1.0 - row["sampled_radius"], "disk_margin": row["disk_margin"]}
        for kind, gusts in (("linear", row["gusts"]), ("nonlinear", row.get("nonlinear", {}))):
            for case, g in gusts.items():
                for key in (k for k in g if k.endswith("_reduction_pct")):
                    flat[f"{case}_{key.split('_')[0]}_{kind}_pct"] = g[key]
        out.append(flat)
    return out
