"""The ship's input models side by side on one gust set (docs/control.md, "The thesis side by side").

For each input model (:data:`VARIANTS`) the scenario's ship is changed, its linear model and
LQR gain are made (the scenario's weights, Bryson's allowance for that input:
:func:`tetherdyn.control.lqr.input_allowance`), and every gust of the set is run on the
nonlinear model with the gain zero (the input's open loop) and fed back:

- ``ideal-motion``: the motion input through a DP loop of 1 rad/s, critically damped, with
  no thrust limit: the ideal kinematic base (its results agree with 0.5 and 2 rad/s to the
  figures the table prints, docs/control.md); only the reference's speed and acceleration
  limits bind. Its open loop is the ship held at its station (the fixed base).
- ``dp-motion``: the motion input through the schema's DP loop (0.05 rad/s, zeta 0.8) and
  the ship's thrust limits: a realistic DP vessel. Open loop: the DP loop holds station.
- ``thrust-isotropic``: today's thrust input, the isotropic ship. Open loop: the steady thrust
  held, the ship drifts.
- ``thrust-anisotropic``: the thrust input with head-on surge values (:data:`SURGE`).

Reported per run: the critical parameters open and closed, their reductions [%] and the
ship's effort (peak thrust, speed, acceleration, displacement) against its limits; per input
model, feedback and plane, the medians over the gusts. ``feedback`` names what the
controller feeds back (:data:`FEEDBACK`): ``"full-state"``, the scenario's LQR on the whole
state; ``"output"``, the gain flown on the Kalman estimate from the sensors of
``[control.estimator]`` (:mod:`tetherdyn.control.lqg`: its effort factor, noisy, sampled,
delayed measurements), against the same open loop.
"""
from __future__ import annotations

from typing import Callable

import numpy as np

from tetherdyn.errors import ScenarioError

# head-on (surge) values of the default drillship: added mass ~0.05 of the displaced mass
# (Faltinsen 1990, ch. 3-5) [R]; quadratic drag ~6e4 N s^2/m^2 (schema, Ship.quadratic_damping)
# [R]; linear damping at the sway time constant of 300 s, (1e8 + 5e6) kg / 300 s [A]
SURGE = {"surge_added_mass": 5.0e6, "surge_quadratic_damping": 6.0e4,
         "surge_linear_damping": 3.5e5}
IDEAL_DP = {"natural_frequency": 1.0, "damping_ratio": 1.0}
UNLIMITED_THRUST = 1.0e10  # N
# input model -> {"ship": base.ship changes, "weights": control.weights changes}
VARIANTS: dict[str, dict] = {
    "ideal-motion": {"ship": {"input": "motion", "dp": IDEAL_DP, "max_thrust": UNLIMITED_THRUST}},
    "dp-motion": {"ship": {"input": "motion"}},
    "thrust-isotropic": {"ship": {"input": "thrust"}},
    "thrust-anisotropic": {"ship": {"input": "thrust", **SURGE}},
}
# what it takes: the ideal motion with 100x cheaper control, then also looser ship limits
# (5 m/s, 0.2 m/s^2) and a looser speed and displacement allowance in the cost
ASSUMPTIONS: dict[str, dict] = {
    "ideal-cheap": {"ship": VARIANTS["ideal-motion"]["ship"], "weights": {"effort": 0.01}},
    "ideal-cheap-loose": {"ship": {**VARIANTS["ideal-motion"]["ship"], "max_speed": 5.0,
                                   "max_acceleration": 0.2},
                          "weights": {"effort": 0.01, "ship_speed": 3.0, "ship_displacement": 2000.0}},
}
FEEDBACK = ("full-state", "output")
JET_GUSTS = [(plane, duration) for plane in ("in-plane", "out-of-plane")
             for duration in (60.0, 120.0, 240.0, 480.0)]  # the study's jet-level durations [s]
GUST = {"shape": "one-minus-cosine", "amplitude": 10.0, "altitude": [10000.0, 14000.0],
        "taper": 1000.0}  # the study's jet-level gust (study/cases.py)
GUST_START = 60.0  # s
AFTER_GUST = 900.0  # s
EFFORT = ("ship_peak_thrust_N_horizontal", "ship_peak_speed_m_s_horizontal",
          "ship_peak_acceleration_m_s2_horizontal", "ship_peak_displacement_m_horizontal",
          "ship_thrust_fraction", "ship_speed_fraction", "ship_acceleration_fraction")


def ship_variant(scenario, variant: dict):
    """Copy of ``scenario`` with the ``base.ship`` keys of ``variant["ship"]`` and the
    ``control.weights`` keys of ``variant["weights"]`` changed (validated as a scenario)."""
    from tetherdyn.scenarios.schema.scenario import Scenario  # noqa: PLC0415

    if scenario.base.ship is None:
        raise ScenarioError(f"input models need base.kind = 'ship', not '{scenario.base.kind.value}'")
    data = scenario.model_dump(mode="json", exclude_none=True)
    data["base"]["ship"].update(variant.get("ship", {}))
    if variant.get("weights"):
        data.setdefault("control", {}).setdefault("weights", {}).update(variant["weights"])
    sc = Scenario.model_validate(data)
    sc._source_dir = scenario.source_dir
    return sc


def gust_case(scenario, plane: str, duration: float, after_gust: float = AFTER_GUST,
              gust: dict = GUST):
    """Copy of ``scenario`` with the 1-cos ``gust`` (default the jet-level one) of
    ``duration`` s in ``plane``, run for ``after_gust`` s after it ends."""
    from tetherdyn.scenarios.schema.environment import Gust  # noqa: PLC0415

    sc = scenario.model_copy(deep=True)
    sc.environment.gusts = [Gust(axis="x" if plane == "in-plane" else "y", start=GUST_START,
                                 duration=duration, **gust)]
    sc.simulation.duration = GUST_START + duration + after_gust
    sc._source_dir = scenario.source_dir
    return sc


def feedback_laws(sc, feedback: tuple[str, ...], interval: float) -> dict:
    """feedback -> (LqrDesign, LqgDesign or None, disk margin) for the input-model scenario ``sc``
    and the control ``interval`` [s]:
    the full-state LQR of its weights, the output-feedback gain and filter of its
    ``[control.estimator]`` (enabled for the design) and the disk margin at the plant input
    of the sampled loop each one flies (:func:`tetherdyn.control.margins.disk_margin`)."""
    from tetherdyn.control.design import design_for_scenario, linear_model_of  # noqa: PLC0415
    from tetherdyn.control.lqg import design_lqg, lqg_loop, sampled_omega, state_feedback_loop  # noqa: PLC0415
    from tetherdyn.control.margins import disk_margin  # noqa: PLC0415
    from tetherdyn.control.performance import SampledPlant  # noqa: PLC0415
    from tetherdyn.model.build import build_model  # noqa: PLC0415

    if sc.control is None and "output" in feedback:
        raise ScenarioError(f"{sc.name}: output feedback needs a [control] table (its [control.estimator])")
    lm = linear_model_of(sc)
    plant = SampledPlant.from_linear_model(lm, interval)
    omega = sampled_omega(interval)
    out = {}
    for kind in feedback:
        enabled = sc.model_copy(deep=True)
        if sc.control is not None:
            enabled.control.estimator.enabled = kind == "output"
        enabled._source_dir = sc.source_dir
        _, design = design_for_scenario(enabled, linear_model=lm)
        lqg = None
        if kind == "output":
            lqg = design_lqg(lm, design, build_model(enabled), enabled.control.estimator, interval,
                             plant=plant)
            margin = disk_margin(lqg_loop(lqg), omega)
        else:
            margin = disk_margin(state_feedback_loop(plant.Phi, plant.Gamma_u, design, interval), omega)
        out[kind] = (design, lqg, margin)
    return out


def compare_inputs(scenario, *, variants: dict[str, dict] = VARIANTS, gusts=JET_GUSTS,
                   feedback: str | tuple[str, ...] = "full-state", interval: float = 1.0,
                   after_gust: float = AFTER_GUST, gust: dict = GUST,
                   progress: Callable[[str], None] | None = None) -> dict:
    """Rows (one per input model, feedback, plane and gust duration) and medians (per input
    model, feedback and plane) of the open- and closed-loop critical parameters, reductions
    [%], ship effort and the loop's disk margin at the plant input; ``feedback`` is one of
    :data:`FEEDBACK` or a tuple of them (the open loop is run once for all)."""
    from tetherdyn.control.closed_loop import compare_open_closed  # noqa: PLC0415

    kinds = (feedback,) if isinstance(feedback, str) else tuple(feedback)
    bad = [k for k in kinds if k not in FEEDBACK]
    if bad or not kinds:
        raise ScenarioError(f"feedback = {feedback!r}: allowed are {', '.join(FEEDBACK)} or a tuple of them")
    report = progress or (lambda text: None)
    rows = []
    for name, changes in variants.items():
        report(f"{name}: linear model, LQR" + (" and Kalman filter" if "output" in kinds else ""))
        sc = ship_variant(scenario, changes)
        laws = feedback_laws(sc, kinds, interval)
        for plane, duration in gusts:
            case = gust_case(sc, plane, duration, after_gust, gust)
            opened = None
            for kind, (design, lqg, margin) in laws.items():
                report(f"{name}: {plane} gust of {duration:g} s, {kind} feedback")
                result = compare_open_closed(case, design, interval=interval, lqg=lqg, open_loop=opened)
                opened = result["open"]
                rows.append(comparison_row(result, sc, name, kind, plane, duration, margin))
    return {"rows": rows, "medians": medians(rows)}


def comparison_row(result: dict, sc, name: str, feedback: str, plane: str, duration: float,
                   margin: float) -> dict:
    """One row of :func:`compare_inputs` from a :func:`compare_open_closed` result."""
    row = {"input": name, "feedback": feedback, "plane": plane, "gust_s": duration, "disk_margin": margin}
    for loop in ("open", "closed"):
        for key in ("altitude_deviation_m", "stress_increase_Pa", *EFFORT):
            row[f"{loop}_{key}"] = result[loop].get(key)
    row["altitude_reduction_pct"] = result["altitude_deviation_m_reduction_pct"]
    row["stress_reduction_pct"] = result["stress_increase_Pa_reduction_pct"]
    row["max_thrust_N"] = float(min(sc.base.ship.max_thrust, sc.base.ship.surge("max_thrust")))
    row["max_speed_m_s"] = sc.base.ship.max_speed
    row["max_acceleration_m_s2"] = sc.base.ship.max_acceleration
    return row


def medians(rows: list[dict]) -> list[dict]:
    """Per (input, feedback, plane): median reductions [%] over the gusts and the peak effort
    (the largest over the gusts) against the limits."""
    out = []
    keys = list(dict.fromkeys((r["input"], r["feedback"], r["plane"]) for r in rows))
    for name, feedback, plane in keys:
        sel = [r for r in rows if (r["input"], r["feedback"], r["plane"]) == (name, feedback, plane)]
        m = {"input": name, "plane": plane, "feedback": feedback, "gusts": len(sel),
             "disk_margin": sel[0]["disk_margin"]}
        for key in ("altitude_reduction_pct", "stress_reduction_pct"):
            values = [r[key] for r in sel if r[key] is not None]
            m[key] = float(np.median(values)) if values else None
        for key in EFFORT:
            m[f"closed_{key}"] = max(r[f"closed_{key}"] for r in sel)
        for key in ("max_thrust_N", "max_speed_m_s", "max_acceleration_m_s2"):
            m[key] = sel[0][key]
        out.append(m)
    return out
