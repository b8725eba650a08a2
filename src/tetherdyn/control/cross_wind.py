"""An LQR that sees the out-of-plane critical parameters: designed about the gusted state
(docs/control.md, "Out-of-plane: designing for the altitude and the stress").

About the in-plane steady state the balloon altitude and the maximum stress are even in the
out-of-plane deflection: a cross-wind w_y changes them at second order (it adds to the
relative wind, so it raises the along-wind drag ~ |w| w), so their rows of the linear model
do not see the out-of-plane states and the default design weighs the lean instead. About
the steady state *under* a cross-wind offset w_c in the gust's band the same second-order
effect is first order, d(altitude)/d(w_y) ~ 2 c w_c: the LQR cost on the altitude and the
stress there sees how the out-of-plane motion moves them.

:func:`gusted_design` linearises about that state (the steady state of the scenario's wind
plus a held step of w_c along the gust's axis in its band) and designs the LQR with the
scenario's weights (the lean term kept: ``weights={"lean": NO_LEAN}`` takes it out);
:func:`gusted_comparison` applies it, about the plant's own (nominal) steady state, on the
nonlinear model next to the default lean-cost design about the nominal state. The gain is
fixed (no schedule): the design point is ``fraction`` of the gust set's peak cross-wind.
"""
from __future__ import annotations

import numpy as np

from tetherdyn.environment.wind import GUST_STEP, WindField

NO_LEAN = 1.0e6  # m: the lean allowance that takes the lean out of the cost


class HeldWind(WindField):
    """A wind field whose steady part includes held offsets (step gusts risen long ago):
    its ``without_gusts`` keeps them, so steady states and linear models are taken under
    the offset."""

    def without_gusts(self) -> "HeldWind":
        return HeldWind(self.spec.copy(), self.table.copy(), self.gusts.copy())


def held_offset(wind: WindField, axis: int, amplitude: float, band, taper: float) -> HeldWind:
    """The steady part of ``wind`` plus a held uniform offset of ``amplitude`` [m/s] along
    ``axis`` (0 x, 1 y) in the altitude ``band`` [m] with cosine ``taper`` [m]."""
    gust = np.array([[GUST_STEP, axis, amplitude, -1.0e9, 1.0, band[0], band[1], taper]])
    return HeldWind(wind.spec.copy(), wind.table.copy(), gust)


def gusted_design(scenario, *, amplitude: float, band=(10000.0, 14000.0), taper: float = 1000.0,
                  axis: int = 1, weights: dict | None = None):
    """(linear model, LqrDesign) about the steady state under a held cross-wind offset of
    ``amplitude`` [m/s] in ``band``; the scenario's weights with the changes ``weights``
    (a dict of ControlWeights keys)."""
    from tetherdyn.control.lqr import design_lqr, input_allowance, resolve_weights  # noqa: PLC0415
    from tetherdyn.model.build import build_model  # noqa: PLC0415
    from tetherdyn.solvers.linearize import linearize  # noqa: PLC0415

    model = build_model(scenario)
    model.wind_field = held_offset(model.wind_field, axis, amplitude, band, taper)
    lm = linearize(model, "closed-form")
    w = resolve_weights(scenario.control.weights if scenario.control else None).model_copy(
        update=weights or {})
    return lm, design_lqr(lm, w, max_thrust=input_allowance(scenario.base.ship))


def gusted_comparison(scenario, *, gusts, fraction: float = 0.5, weights: dict | None = None,
                      planes=("out-of-plane",), interval: float = 1.0, progress=None) -> list[dict]:
    """Per gust (plane, duration [s]): the nonlinear reductions [%] of the altitude and the
    stress (and the lean's) with the default lean-cost design and with the gusted-state
    design (cross-wind ``fraction`` x the gust amplitude, ``weights`` changes to the
    scenario's), the ship's effort, and the largest real part of the gusted design's
    closed-loop poles on the nominal linear model [1/s] (it runs there between gusts)."""
    from tetherdyn.control.closed_loop import compare_open_closed  # noqa: PLC0415
    from tetherdyn.control.comparison import GUST, gust_case  # noqa: PLC0415
    from tetherdyn.control.design import design_for_scenario  # noqa: PLC0415
    from tetherdyn.control.lqr import closed_loop_matrix  # noqa: PLC0415

    report = progress or (lambda text: None)
    report("lean-cost design (default)")
    nominal, lean = design_for_scenario(scenario)
    report("gusted-state design")
    _, gusted = gusted_design(scenario, amplitude=fraction * GUST["amplitude"],
                              band=GUST["altitude"], taper=GUST["taper"], weights=weights)
    nominal_pole = float(np.max(np.linalg.eigvals(closed_loop_matrix(nominal, gusted.K)).real))
    rows = []
    for plane, duration in ((p, d) for p in planes for d in gusts):
        row = {"plane": plane, "gust_s": duration, "gusted_nominal_max_real_pole": nominal_pole}
        for label, design in (("lean", lean), ("gusted", gusted)):
            report(f"{plane} gust of {duration:g} s, {label} design")
            sc = gust_case(scenario, plane, duration)
            r = compare_open_closed(sc, design, interval=interval)
            row[f"{label}_altitude_reduction_pct"] = r["altitude_deviation_m_reduction_pct"]
            row[f"{label}_stress_reduction_pct"] = r["stress_increase_Pa_reduction_pct"]
            row[f"{label}_lean_reduction_pct"] = _lean_reduction(r)
            row[f"{label}_thrust_fraction"] = r["closed"]["ship_thrust_fraction"]
            row[f"{label}_peak_displacement_m"] = r["closed"]["ship_peak_displacement_m_horizontal"]
            row["open_altitude_deviation_m"] = r["open"]["altitude_deviation_m"]
            row["open_stress_increase_Pa"] = r["open"]["stress_increase_Pa"]
        rows.append(row)
    return rows


def _lean_reduction(result) -> float | None:
    """Reduction [%] of the peak out-of-plane lean |y_balloon - y_ship| of a run pair (None
    when the open loop has none, e.g. an in-plane gust)."""
    def peak(ds):
        p = ds["position"].values
        lean = p[:, -1, 1] - p[:, 0, 1]
        return float(np.max(np.abs(lean - lean[0])))

    open_peak = peak(result["open"]["dataset"])
    if open_peak < 1e-6:  # m
        return None
    return 100.0 * (1.0 - peak(result["closed"]["dataset"]) / open_peak)
