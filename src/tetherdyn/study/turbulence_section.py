"""The study report's worst-case sections: the searched worst gusts (:mod:`.worst_gust`) and
the continuous-turbulence runs (peaks, return values, exceedance, fatigue; :mod:`.turbulence`).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from tetherdyn.analysis.statistics import FIT_NAMES
from tetherdyn.plotting import statistics as PS
from tetherdyn.scenarios.schema.tether import FatigueCurve
from tetherdyn.study.facts import MPA
from tetherdyn.study.report import fmt
from tetherdyn.study.turbulence import PEAKS, RETURN_PERIODS


def worst_gust_blocks(study: dict) -> list:
    """The search's worst gusts (tetherdyn.study.worst_gust) against the mode periods, and
    where the search went beyond its range or stopped at a bound of it."""
    w = study.get("worst_gust", {})
    b = [("h", 2, "Worst gust, searched")]
    if w.get("status") != "ok":
        return b + [("p", f"Not available: {w.get('status', 'not run')}.")]
    lo, hi = w["durations_s"]
    b.append(("p", f"1-cos gusts of {fmt(lo)}-{fmt(hi)} s (half the shortest to twice the longest relevant "
                   f"mode period) over the case bands, both axes and loops: a coarse sweep, extended past "
                   f"an end of the range where a maximum lay there, refined by a bounded optimiser, "
                   f"{w['evaluations']} runs (`{w['folder']}`). The governing strength check above takes "
                   "the larger of this and the gust set."))
    rows = [[k, e["value"] * (MPA if e["objective"] == "stress_increase_Pa" else 1.0), e["gust_duration_s"],
             e["profile"], e["axis"], (e["placement"].get("nearest_mode") or {}).get("period_s", math.nan),
             e["placement"].get("duration_over_period", math.nan)] for k, e in w["worst"].items()]
    b.append(("table", ["objective/loop", "worst [MPa or m]", "gust [s]", "profile", "axis",
                        "nearest mode period [s]", "T / period"], rows))
    spans = {k: e["searched_durations_s"] for k, e in w["worst"].items()
             if e["searched_durations_s"] != [lo, hi]}
    if spans:
        b.append(("p", "Searched beyond the range: " + ", ".join(
            f"{k} over {fmt(a)}-{fmt(z)} s" for k, (a, z) in spans.items()) + "."))
    edge = [f"{k} ({fmt(e['gust_duration_s'])} s, the {e['at_bound']} end)" for k, e in w["worst"].items()
            if e["at_bound"]]
    if edge:
        b.append(("p", "Still at an end of the extended search, so the worst may lie beyond it (the "
                       f"response still grows with the duration there): {', '.join(edge)}."))
    return b


def turbulence_blocks(study: dict, outdir: Path, figs: dict) -> list:
    """The turbulence section: what was run, per-loop peaks, return values, exceedance of the
    allowed deviations and fatigue, with the figures of :mod:`tetherdyn.plotting.statistics`
    (added to ``figs``)."""

    sec = study.get("turbulence")
    b: list = [("h", 2, "Turbulence")]
    loops = {k: v for k, v in (sec or {}).get("loops", {}).items() if v.get("runs")}
    if not loops:
        b.append(("p", "Not available: no completed turbulence run."))
        return b
    t = sec["turbulence"]
    first = next(iter(loops.values()))
    counts = ", ".join(f"{k}: {v['runs']} completed, {v['failed']} failed" for k, v in loops.items())
    b.append(("p", f"Continuous turbulence ({t['model'].replace('_', ' ')}, MIL-F-8785C intensities "
                   f"at probability of exceedance {t['probability_of_exceedance']:g}, components "
                   f"{', '.join(t['components'])}, {t['coherence']} coherence, cut off at "
                   f"{t['cutoff_frequency']:g} Hz, ramped in over {t['ramp']:g} s) on the design wind, "
                   f"no gust; {first['runs']} seeds of {first['duration_s']:g} s per loop "
                   f"({counts}). "
                   "Peaks are per run, relative to the steady state at t = 0; return values are "
                   "exceeded once in T runs on average (maximum-likelihood fit, "
                   "bootstrap interval); limits are the allowed deviations of the LQR weights."))
    head = ["loop", "quantity", "mean peak", "largest peak", "fit"]
    head += [f"{T:g}-run value" for T in RETURN_PERIODS] + ["limit", "runs over limit",
                                                          "P(run > limit), fitted"]
    rows = []
    for loop, e in loops.items():
        for key, (label, unit, factor) in PEAKS.items():
            item = e[key]
            ex = item["exceedance"]
            levels = [f"{fmt(v * factor)} ({fmt(lo * factor)} to {fmt(hi * factor)})" for v, lo, hi
                      in zip(item.get("levels", []), item.get("lower", []), item.get("upper", []))]
            levels += ["-"] * (len(RETURN_PERIODS) - len(levels))
            rows.append([loop, f"{label} [{unit}]", item["mean"] * factor, item["max"] * factor,
                         FIT_NAMES.get(item.get("distribution"), item.get("fit_status", "-")), *levels,
                         ex["limit"] * factor, f"{ex['exceeded']} of {ex['runs']}",
                         ex.get("fitted", math.nan)])
    b.append(("table", head, rows))
    fig = outdir / "figures"
    for key, (label, unit, factor) in PEAKS.items():
        samples = {loop: np.array(e[key]["peaks"]) for loop, e in loops.items()}
        fits = {loop: e[key]["fit"] for loop, e in loops.items() if "fit" in e[key]}
        name = key.split("_")[0]
        figs[f"turbulence:{name}:extremes"] = str(PS.plot_extremes(
            samples, fits, label, unit, factor, fig / f"turbulence_{name}_extremes.png"))
        figs[f"turbulence:{name}:exceedance"] = str(PS.plot_exceedance(
            samples, fits, sec["limits"][key], label, unit, factor,
            fig / f"turbulence_{name}_exceedance.png"))
        b.append(("img", figs[f"turbulence:{name}:extremes"],
                  f"Per-run peak {label} in turbulence: distribution and return values."))
        b.append(("img", figs[f"turbulence:{name}:exceedance"],
                  f"Probability that a run's peak {label} exceeds a value, against the limit."))
    fat = {loop: e["fatigue"] for loop, e in loops.items()}

    curve = FatigueCurve(**sec["fatigue_curve"])
    b.append(("p", "Fatigue of the wall (rainflow count of the maximum longitudinal stress, Miner's "
                   f"rule, S-N curve: {curve.source}): "
                   + "; ".join(f"{loop} loop, mean damage {f['mean_damage']:.3g} per "
                               f"{loops[loop]['duration_s']:g} s run, i.e. a life of "
                               f"{f['life_years']:.3g} years in continuous turbulence of this level"
                               for loop, f in fat.items()) + "."))
    figs["turbulence:fatigue"] = str(PS.plot_fatigue(
        {loop: f["example"] for loop, f in fat.items()}, curve, fig / "turbulence_fatigue.png"))
    b.append(("img", figs["turbulence:fatigue"],
              "Rainflow spectrum of the wall stress of each loop's most damaging run against "
              "the S-N curve."))
    return b
