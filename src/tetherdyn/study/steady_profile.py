"""Steady state of the study: the ship's trim, stress profiles, lift margin, sensitivities.

The steady state and its standard outputs come from :mod:`tetherdyn.solvers.steady` (a ship is held
at its position by the *trim thrust*, the opposite of the tether's horizontal pull). This
module adds what the study reports beyond them: the hoop stress
(:mod:`tetherdyn.physics.stresses`) and the Tsai-Hill strength ratio of the composite wall
(:mod:`.strength`) along the tether, the lift margin and the direction of the tether's force
on the ship. Open-loop runs hold the trim thrust constant; closed-loop
runs add the LQR feedback to it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tetherdyn.analysis.steady_report import steady_state
from tetherdyn.errors import SteadyStateError
from tetherdyn.model.build import build_model
from tetherdyn.model.extensible import TetherModel
from tetherdyn.physics.stresses import bore_pressure, hoop_stress
from tetherdyn.scenarios.loader import load_scenario
from tetherdyn.scenarios.schema.scenario import Scenario
from tetherdyn.solvers.steady import solve_steady, stresses
from tetherdyn.study.strength import allowables_of, strength_ratio


@dataclass
class Trim:
    """Ship model at the study's steady state."""

    model: TetherModel  # ship-based model
    state: np.ndarray  # y0 = [q, 0]
    thrust: np.ndarray  # N, 3-vector held by the ship (trim)
    positions: np.ndarray  # (n_nodes, 3) m
    steady: object  # tetherdyn.solvers.steady.SteadyState


def trim(scenario: Scenario) -> Trim:
    """Steady state of the ship-based ``scenario`` held by its trim thrust."""
    model = build_model(scenario)
    st = solve_steady(model)
    if not st.converged:

        raise SteadyStateError(f"no steady state for {scenario.name}: {st.message}", time=0.0)
    model.thrust[:] = st.thrust
    return Trim(model, st.state, st.thrust.copy(), st.positions, st)


def profile(model: TetherModel, positions: np.ndarray, top_pressure: float = 0.0) -> dict:
    """Stress profiles [Pa] per element (midpoint altitudes) of a configuration at rest.

    Axial, bending (larger of the two end nodes) and longitudinal stress as
    :func:`tetherdyn.solvers.steady.stresses`; Lame hoop stress at the bore from the bore pressure;
    Tsai-Hill strength ratio of (longitudinal, hoop) against the wall allowables.
    """
    sc = model.scenario
    model.nodes(0.0, model.pack(positions))
    tension = model.work.tension.copy()
    axial, bending_node, longitudinal = stresses(model, tension, model.work.moment.copy())
    z_mid = 0.5 * (positions[1:, 2] + positions[:-1, 2])
    p = bore_pressure(z_mid, float(positions[-1, 2]), sc.tether.fluid_density, model.gravity,
                      top_pressure)
    hoop = hoop_stress(p, sc.tether.outer_diameter, sc.tether.inner_diameter)
    allow, _ = allowables_of(sc.tether)
    return {"altitude_m": z_mid, "tension_N": tension, "axial_Pa": axial,
            "bending_Pa": np.maximum(bending_node[:-1], bending_node[1:]),
            "longitudinal_Pa": longitudinal, "bore_pressure_Pa": p, "hoop_Pa": hoop,
            "strength_ratio": strength_ratio(longitudinal, hoop, allow)}


def summary(tr: Trim) -> dict:
    """Scalar steady-state quantities (SI, angles in degrees), warnings and stress profiles."""
    model = tr.model
    rep = steady_state(model.scenario, model=model, q0=tr.steady.q)
    model.thrust[:] = tr.thrust
    prof = profile(model, tr.positions)
    b = model.balloon
    top = tr.positions[-1]
    net_lift = (float(model.atmosphere.density(top[2])) * b.volume - b.mass) * model.gravity
    tether_weight = model.tether.mass_per_length * model.tether.length * model.gravity
    e1 = np.diff(tr.positions[:2], axis=0)[0]
    e1 /= np.linalg.norm(e1)
    i_sf = int(np.nanargmin(prof["strength_ratio"]))
    allow, source = allowables_of(model.scenario.tether)
    return {
        "balloon_altitude_m": rep.balloon_altitude,
        "downwind_offset_m": rep.downwind_offset,
        "crosswind_offset_m": rep.crosswind_offset,
        "blowdown_angle_chord_deg": math.degrees(rep.blow_down_angle),
        "blowdown_angle_top_deg": math.degrees(rep.top_angle),
        "blowdown_angle_base_deg": math.degrees(rep.base_angle),
        "still_air_altitude_m": float(rep.still_air_positions[-1, 2]),
        "top_tension_N": float(prof["tension_N"][-1]),
        "base_tension_N": float(prof["tension_N"][0]),
        "min_tension_N": float(prof["tension_N"].min()),
        "max_axial_stress_Pa": float(prof["axial_Pa"].max()),
        "max_bending_stress_Pa": float(prof["bending_Pa"].max()),
        "max_longitudinal_stress_Pa": float(prof["longitudinal_Pa"].max()),
        "max_hoop_stress_Pa": float(prof["hoop_Pa"].max()),
        "min_strength_ratio": float(prof["strength_ratio"][i_sf]),
        "min_strength_ratio_altitude_m": float(prof["altitude_m"][i_sf]),
        "allowables": allow.model_dump(),
        "allowables_source": source,
        "net_lift_N": net_lift,
        "tether_weight_N": tether_weight,
        "lift_margin": net_lift / tether_weight,
        "base_force_N": rep.base_force.tolist(),
        "base_force_elevation_deg": math.degrees(math.atan2(
            rep.base_force[2], math.hypot(rep.base_force[0], rep.base_force[1]))),
        "trim_thrust_N": tr.thrust.tolist(),
        "warnings": list(rep.warnings),
        "profile": prof,
    }


SENSITIVITY_KEYS = ("balloon_altitude_m", "downwind_offset_m", "blowdown_angle_top_deg",
                    "top_tension_N", "max_longitudinal_stress_Pa", "min_strength_ratio")


def sensitivity(scenario_source: str, base_overrides: dict, key: str, values) -> list[dict]:
    """Steady-state quantities for each value of the scenario entry ``key`` (dotted)."""
    rows = []
    for v in values:
        sc = load_scenario(scenario_source, {**base_overrides, key: v})
        s = summary(trim(sc))
        rows.append({"value": float(v), **{k: s[k] for k in SENSITIVITY_KEYS}})
    return rows
