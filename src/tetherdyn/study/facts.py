"""The scenario's values that the study report quotes, and the sentences built from them
(the system, the linear model's wind bands, the LQR weights); units: SI in, MPa and MN out
through the factors :data:`MPA` and :data:`MN`.
"""
from __future__ import annotations

import numpy as np

MPA = 1e-6  # MPa per Pa
MN = 1e-6  # MN per N


def scenario_facts(sc, wind_field=None) -> dict:
    """The scenario's values that the report's prose quotes (SI units)."""
    t, b = sc.tether, sc.balloon
    facts = {"tether_length_m": t.length, "elements": t.elements,
             "outer_diameter_m": t.outer_diameter, "inner_diameter_m": t.inner_diameter,
             "wall_density_kg_m3": t.wall_density, "fluid_density_kg_m3": t.fluid_density,
             "youngs_modulus_Pa": t.youngs_modulus,
             "tether_drag_coefficient": t.drag_coefficient}
    if b is not None:
        facts.update(balloon_diameter_m=b.diameter, balloon_gas=b.gas.value,
                     balloon_drag_coefficient=b.drag_coefficient)
    ship = sc.base.ship
    if ship is not None:
        facts.update(ship_mass_kg=ship.mass, ship_added_mass_kg=ship.added_mass,
                     ship_max_thrust_N=ship.max_thrust, ship_max_speed_m_s=ship.max_speed,
                     ship_max_acceleration_m_s2=ship.max_acceleration)
    if sc.control is not None:
        w = sc.control.weights
        facts.update(weight_altitude_m=w.altitude, weight_stress_Pa=w.stress,
                     weight_ship_displacement_m=w.ship_displacement,
                     weight_ship_speed_m_s=w.ship_speed, weight_lean_m=w.lean,
                     weight_effort=w.effort, control_interval_s=sc.control.interval)
    if wind_field is not None:
        z = np.linspace(0.0, 25e3, 501)
        speed = np.linalg.norm(wind_field.steady(z), axis=1)
        k = int(np.argmax(speed))
        facts.update(wind_peak_m_s=float(speed[k]), wind_peak_altitude_m=float(z[k]))
    return facts


def system_sentence(f: dict) -> str:
    """One sentence naming the system from its facts."""
    parts = [f"a {f['balloon_diameter_m']:.0f} m {f['balloon_gas']} sphere"
             if "balloon_diameter_m" in f else "",
             f"a {1e3 * f['outer_diameter_m']:.0f}/{1e3 * f['inner_diameter_m']:.0f} mm pipe-tether "
             f"{f['tether_length_m']:.0f} m long (unstretched) filled with fluid of "
             f"{f['fluid_density_kg_m3']:.0f} kg/m3"]
    if "ship_mass_kg" in f:
        parts.append(f"a ship of {f['ship_mass_kg'] / 1e3:,.0f} t plus "
                     f"{f['ship_added_mass_kg'] / 1e3:,.0f} t of added mass with "
                     f"{f['ship_max_thrust_N'] * MN:.3g} MN of thrust per axis")
    if "wind_peak_m_s" in f:
        parts.append(f"a design wind peaking at {f['wind_peak_m_s']:.0f} m/s at "
                     f"{f['wind_peak_altitude_m'] / 1e3:.1f} km")
    return ", ".join(p for p in parts if p)


def band_sentence(bands: dict) -> str:
    """The linear model's wind bands in words: {name: [lower, upper] m (None: unbounded)}."""
    def span(lo, hi):
        if lo is None and hi is None:
            return "every altitude"
        if hi is None:
            return f"above {lo / 1e3:.1f} km"
        return f"{lo / 1e3:.1f}-{hi / 1e3:.1f} km"

    names = dict.fromkeys(n.rsplit("_", 1)[-1] for n in bands)
    return "; ".join(f"{n}: {span(*bands[next(k for k in bands if k.endswith('_' + n))])}"
                     for n in names)


def weights_sentence(f: dict) -> str:
    """The nominal LQR weights (Bryson allowances) in words."""
    if "weight_altitude_m" not in f:
        return "the scenario has no [control] table"
    return (f"{f['weight_altitude_m']:g} m of altitude, {f['weight_stress_Pa'] * MPA:g} MPa of stress, "
            f"{f['weight_lean_m']:g} m of lean, {f['weight_ship_displacement_m']:g} m of ship "
            f"motion and {f['weight_ship_speed_m_s']:g} m/s of ship speed, effort factor "
            f"{f['weight_effort']:g}")
