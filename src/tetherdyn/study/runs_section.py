"""The study report's sections on the disturbance runs: the case table, the ship's effort
against its limits, and the comparison of the control's reductions with the thesis.
"""
from __future__ import annotations

import math

import numpy as np

from tetherdyn.control.comparison import UNLIMITED_THRUST
from tetherdyn.study.facts import MN, MPA, system_sentence, weights_sentence

THESIS = {"in-plane": 65.0, "out-of-plane": 90.0}  # %, the thesis's practical controllers


def _pct(value) -> str:
    return "-" if value is None or not math.isfinite(value) else f"{value:.0f} %"


def effort_rows(study: dict) -> list[dict]:
    """The ship's effort in every run of the gust cases, open and nominal closed loop (sorted
    by case, gust duration, open first)."""
    rows = [r for r in study["runs"] if r["loop"] in ("open", "closed") and r["status"] == "completed"]
    return sorted(rows, key=lambda r: (r["case"], r["gust_duration_s"], r["loop"] != "open"))


def case_rows(rows: list[dict]) -> list[list]:
    return [[r["title"], r["gust_duration_s"], r["status"], r["open_altitude_deviation_m"],
             r["open_stress_increase_Pa"] * MPA, r["closed_altitude_deviation_m"],
             r["closed_stress_increase_Pa"] * MPA, r["altitude_reduction_pct"],
             r["stress_reduction_pct"]] for r in rows]


def effort_table(study: dict) -> list[list]:
    f = study["steady"]["facts"]
    rows = []
    for r in effort_rows(study):
        pct = lambda k: 100 * r[k] if k in r else math.nan  # noqa: E731
        rows.append([r["case"][6:], r["gust_duration_s"], r["loop"],
                     r.get("ship_thrust_axis_N", math.nan) * MN, pct("ship_thrust_fraction"),
                     pct("ship_saturated_fraction"), r.get("ship_speed_axis_m_s", math.nan),
                     pct("ship_speed_fraction"), r.get("ship_acceleration_axis_m_s2", math.nan),
                     pct("ship_acceleration_fraction"), r.get("ship_displacement_m", math.nan),
                     r.get("ship_end_speed_m_s", math.nan),
                     "CUT SHORT: " + "; ".join(r["cut_short_reasons"]) if r.get("cut_short") else "settled"])
    head = ["case", "gust [s]", "loop", "peak thrust/axis [MN]",
            f"of {f.get('ship_max_thrust_N', math.nan) * MN:.3g} MN [%]", "saturated samples [%]",
            "peak speed/axis [m/s]", f"of {f.get('ship_max_speed_m_s', math.nan):g} m/s [%]",
            "peak acc./axis [m/s2]", f"of {f.get('ship_max_acceleration_m_s2', math.nan):g} m/s2 [%]",
            "peak displacement [m]", "speed at the end [m/s]", "end of run"]
    return head, rows


def comparison_blocks(study: dict) -> list:
    f = study["steady"]["facts"]
    swept = {name: [r["value"] for r in rows]
             for name, rows in study["steady"].get("sensitivity", {}).items()}
    drag = "; ".join(f"{name} swept over {min(v):g}-{max(v):g} in the sensitivity section"
                     for name, v in swept.items() if v)
    b = [("h", 2, "Comparison with the thesis"),
         ("p", f"Our system: {system_sentence(f)}. The thesis's chapter 9 parameters are not all "
               "known; ours are documented in the scenario files. Differences to expect: the "
               f"balloon and tether drag{f' ({drag})' if drag else ''}, the "
               "ship model (mass, damping, thrust limit), the gust set and the LQR weights.")]
    rows = []
    models = study.get("input_models") or {}
    medians = models.get("medians", [])
    for plane, ref in THESIS.items():
        p = [r for r in study["cases"] if r["plane"] == plane and math.isfinite(r["altitude_reduction_pct"])]
        ours = (f"{np.median([r['altitude_reduction_pct'] for r in p]):.0f} % / "
                f"{np.median([r['stress_reduction_pct'] for r in p]):.0f} %") if p else "-"
        per_input = "; ".join(f"{m['input']} {_pct(m['altitude_reduction_pct'])} / "
                              f"{_pct(m['stress_reduction_pct'])}" for m in medians
                              if m["plane"] == plane) or models.get("status", "not run")
        rows.append([f"{plane}: reduction of the critical parameters by control",
                     f"about {ref:.0f} %", ours, per_input])
    b.append(("table", ["claim", "thesis", "ours, force-driven ship, LQR (median altitude / stress)",
                        "ours under each ship input model, jet-level gusts (median altitude / stress)"],
              rows))
    if medians:
        b.append(("p", "The ship's input models side by side (tetherdyn.control.comparison; "
                       "docs/control.md): the same LQR weights, full-state feedback (output "
                       "feedback is not in this table), each input's own open loop (thrust: the "
                       "steady thrust held; motion: the DP loop holding the station), jet-level "
                       "1-cos gusts of the study's durations. Effort: the largest peak over the "
                       "gusts, against the limit."))
        b.append(("table", ["input model", "plane", "altitude [%]", "stress [%]",
                            "peak thrust [MN] / limit", "peak speed [m/s]",
                            "peak acceleration [m/s2]", "peak displacement [m]"],
                  [[m["input"], m["plane"], _pct(m["altitude_reduction_pct"]),
                    _pct(m["stress_reduction_pct"]),
                    f"{m['closed_ship_peak_thrust_N_horizontal'] * MN:.3g} / "
                    + ("none (motion commanded)" if m["max_thrust_N"] >= UNLIMITED_THRUST
                       else f"{m['max_thrust_N'] * MN:.3g}"),
                    m["closed_ship_peak_speed_m_s_horizontal"],
                    m["closed_ship_peak_acceleration_m_s2_horizontal"],
                    m["closed_ship_peak_displacement_m_horizontal"]] for m in medians]))
    if study["cost_study"]:
        best = {}
        for r in study["cost_study"]:
            if math.isfinite(r["altitude_reduction_pct"]):
                if (r["case"] not in best
                        or r["altitude_reduction_pct"] > best[r["case"]]["altitude_reduction_pct"]):
                    best[r["case"]] = r
        for r in best.values():
            b.append(("p", f"Best weighting of the cost study on {r['case']}: {r['weighting']}, "
                           f"altitude {r['altitude_reduction_pct']:.0f} %, stress "
                           f"{r['stress_reduction_pct']:.0f} %, for {r['ship_displacement_m']:.0f} m "
                           f"of ship motion and {r['thrust_change_N'] * MN:.2g} MN of thrust change."))
        sat = [r for r in effort_rows(study)
               if r["loop"] == "closed" and r.get("ship_saturated_fraction", 0) > 0]
        b.append(("p", f"Why ours can be lower: the nominal weights ({weights_sentence(f)}) are "
                       "loose against gust responses of a few to tens of metres; the ship is a "
                       "force-driven mass of "
                       f"{(f.get('ship_mass_kg', 0) + f.get('ship_added_mass_kg', 0)) / 1e3:,.0f} t "
                       f"(with added mass) whose {f.get('ship_max_thrust_N', math.nan) * MN:.3g} MN "
                       f"thrust limit is reached in {len(sat)} of the closed-loop runs, while a "
                       "displacement-commanded base would act faster; and the stress reductions are "
                       "ratios of small numbers where the open-loop increase is a few MPa."))
    return b
