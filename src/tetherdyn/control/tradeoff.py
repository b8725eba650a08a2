"""Weight sweep: how the LQR cost moves the critical-parameter reduction, the ship's effort
and the margins (docs/control.md).

Each row redesigns the gain with one weight of the base :class:`ControlWeights` changed
and reports: the gain size, the slowest closed-loop pole, the sampled loop's spectral
radius, the smallest loop-at-input phase margin and disk margin over the thrust channels
and the simultaneous disk margin, and, per gust case, the linear reductions of the
critical parameters with the ship's peak displacement, speed and thrust change (linear
sampled loop, no saturation: compare the thrust change with the ship's limit).
"""
from __future__ import annotations

SWEEPS: dict[str, list[float]] = {
    "effort": [0.01, 0.1, 1.0, 10.0, 100.0],
    "ship_displacement": [100.0, 250.0, 500.0, 1000.0, 2000.0],
}


def design_row(lm, design, interval: float) -> dict:
    """Figures of one design on the linear model ``lm`` (see the module docstring)."""
    from tetherdyn.control.margins import design_margins  # noqa: PLC0415
    from tetherdyn.control.performance import SampledPlant, linear_gust_table  # noqa: PLC0415

    plant = SampledPlant.from_linear_model(lm, interval)
    margins = design_margins(lm, design)
    channels = [margins[name] for name in design.control_names]
    row = {"gain_norm": design.gain_norm, "max_real_pole": design.max_real_pole,
           "sampled_radius": plant.closed_loop_radius(design.K),
           "min_phase_margin_deg": min(m["phase_margin_deg"] for m in channels),
           "min_disk_margin": min(m["disk_margin"] for m in channels),
           "simultaneous_disk_margin": margins["simultaneous"]["disk_margin"]}
    for case, g in linear_gust_table(lm, design.K, interval, plant=plant).items():
        row[f"{case}_altitude_reduction_pct"] = g["altitude_deviation_m_reduction_pct"]
        row[f"{case}_stress_reduction_pct"] = g["stress_increase_Pa_reduction_pct"]
        row[f"{case}_lean_reduction_pct"] = g["lean_m_reduction_pct"]
        for key in ("ship_displacement_m", "ship_speed_m_s", "thrust_change_N"):
            row[f"{case}_{key}"] = g["closed"][key]
    return row


def tradeoff_table(lm, base_weights, *, max_thrust: float, interval: float = 1.0,
                   sweeps: dict[str, list[float]] = SWEEPS) -> list[dict]:
    """One row per (weight, value) of ``sweeps``, the others at ``base_weights``."""
    from tetherdyn.control.lqr import design_lqr, resolve_weights  # noqa: PLC0415

    base = resolve_weights(base_weights).model_dump()
    rows = []
    for key, values in sweeps.items():
        for value in values:
            weights = {**base, key: value}
            design = design_lqr(lm, weights, max_thrust=max_thrust)
            rows.append({"weight": key, "value": value, **design_row(lm, design, interval)})
    return rows

