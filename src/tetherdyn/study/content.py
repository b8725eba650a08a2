"""The VHATB study report: its figures and the order of its sections (rendered by :mod:`.report`).

Every number in the prose comes from the data it describes: the scenario (:mod:`.facts`),
the steady state and the runs' records. Nothing about the system is written here as a literal.
The sections are in :mod:`.verdict`, :mod:`.steady_section`, :mod:`.runs_section` and
:mod:`.turbulence_section`.
"""
from __future__ import annotations

import math
from pathlib import Path

from tetherdyn.analysis import metrics as M
from tetherdyn.io.results import read_dataset
from tetherdyn.plotting import study as P
from tetherdyn.plotting import view3d as view
from tetherdyn.study.facts import MN, band_sentence, system_sentence, weights_sentence
from tetherdyn.study.report import write_report
from tetherdyn.study.runs_section import THESIS, case_rows, comparison_blocks, effort_table
from tetherdyn.study.steady_section import mode_blocks, steady_blocks, strength_check
from tetherdyn.study.turbulence_section import turbulence_blocks, worst_gust_blocks
from tetherdyn.study.verdict import summary_blocks, summary_lines


def _figures(study: dict, outdir: Path) -> dict:

    figdir = outdir / "figures"
    s = study["steady"]
    st = strength_check(study)
    figs = {"stress_profile": P.plot_stress_profile(s["profile"], st["required"],
                                                    figdir / "steady_stress.png", s["allowables"]),
            "sensitivity": P.plot_sensitivity(
                s["sensitivity"], figdir / "sensitivity.png",
                {"balloon drag coefficient": s["facts"].get("balloon_drag_coefficient"),
                 "tether drag coefficient": s["facts"].get("tether_drag_coefficient")})}
    fr = s.get("frequency_response", {})
    if fr.get("status") == "ok":
        figs["bode"] = P.plot_frequency_responses(fr, figdir / "frequency_response.png")
    by_case: dict = {}
    step = {r["case"] for r in study["runs"] if r.get("shape") == "step"}
    for r in study["runs"]:
        if r.get("file") and Path(r["file"]).exists() and r["loop"] in ("open", "closed"):
            runs = by_case.setdefault(r["case"], {}).setdefault((r["gust_duration_s"], r["title"]), {})
            runs[r["loop"]] = r["file"]
    views = {}
    for case, items in by_case.items():
        T, title = min(items)  # the shortest gust: the one nearest the system's periods
        dsets = {loop: read_dataset(f) for loop, f in items[(T, title)].items()}
        limits = {k: s["facts"].get(k) for k in ("ship_max_thrust_N", "ship_max_speed_m_s")}
        figs[f"history:{case}"] = P.plot_time_histories(
            dsets, f"{title}, {'rise time' if case in step else 'gust duration'} {T:g} s",
            figdir / f"history_{case}.png", limits)
        if case.endswith("-jet") or case == "vhatb-step":
            for loop, ds in dsets.items():
                figs[f"shape:{case}:{loop}"] = P.plot_shapes(
                    ds, f"tether shapes, {title}, {loop} loop", figdir / f"shape_{case}_{loop}.png")
            views[case] = items[(T, title)].get("closed") or items[(T, title)]["open"]
    red = [dict(r, label=f"{r['case'][6:]} {r['gust_duration_s']:g}s") for r in study["cases"]
           if math.isfinite(r["altitude_reduction_pct"])]
    if red:
        figs["reductions"] = P.plot_reductions(red, THESIS, figdir / "reductions.png")
    study["views"] = views
    return {k: str(v) for k, v in figs.items()}


def cost_blocks(rows: list[dict]) -> list:
    """The cost-function study's table (the nominal weighting, run as loop "closed", named so);
    the slowest closed-loop pole gets a column only where the weightings move it."""
    poles = {f"{r['max_real_pole']:.3g}" for r in rows}
    head = ["case", "weighting", "altitude red. [%]", "stress red. [%]", "ship displ. [m]",
            "ship speed [m/s]", "ship acc. [m/s2]", "thrust change [MN]"]
    table = [[r["case"], "nominal" if r["weighting"] == "closed" else r["weighting"],
              r["altitude_reduction_pct"], r["stress_reduction_pct"], r["ship_displacement_m"],
              r["ship_speed_m_s"], r["ship_acceleration_m_s2"], r["thrust_change_N"] * MN]
             for r in rows]
    if len(poles) > 1:
        head.append("max Re(pole) [1/s]")
        for row, r in zip(table, rows):
            row.append(r["max_real_pole"])
    head.append("margins")
    for row, r in zip(table, rows):
        row.append(r["margins"])
    b = [("table", head, table)]
    if len(poles) == 1:
        b.append(("p", f"The slowest closed-loop pole is the same for every weighting, Re = "
                       f"{poles.pop()} 1/s: a mode the weights do not move."))
    return b


def build_report(study: dict, outdir: Path) -> dict:
    """Draw the figures and the 3-D views, write report.md and report.html; returns
    {figure name: path}."""

    figs = _figures(study, outdir)
    s = study["steady"]
    f = s["facts"]
    b: list = [("h", 2, "Summary"), *summary_blocks(study),
               ("p", f"The system: {system_sentence(f)}. Mode: **{study['mode']}**, N = "
                     f"{study['elements']} elements, {study['workers']} worker process(es). Scenario: "
                     f"built-in `{s['scenario']}` with "
                     f"{', '.join(f'{k} = {v}' for k, v in s['overrides'].items()) or 'no overrides'}. "
                     "The ship holds the steady state with its trim thrust; open loop: that thrust "
                     "held constant; closed loop: LQR feedback with the nominal weights "
                     f"({weights_sentence(f)}), "
                     f"updated every {f.get('control_interval_s', math.nan):g} s. Every run is a netCDF "
                     "file in `runs/`; each disturbance case is a built-in scenario (`tetherdyn "
                     "scenarios`, names `vhatb-...`).")]
    b += steady_blocks(study, figs)
    b += [("h", 2, "System modes"), *mode_blocks(s["modes"])]
    b.append(("h", 2, "Frequency responses"))
    if "bode" in figs:
        b += [("p", "Bode magnitude of the linear model from a wind offset [m/s] in one altitude band "
                    f"({band_sentence(s['frequency_response'].get('bands', {}))}) to the critical "
                    "parameters, with the "
                    "trim thrust held (open) and with the nominal LQR (closed). Peaks mark the "
                    "frequencies a gust must avoid; the gust set's durations T excite up to about 1/T."),
              ("img", figs["bode"],
               "Disturbance-to-critical-parameter frequency responses: open loop as pale bands, "
               "closed loop as thin lines over them (a line inside its band: the controller does "
               "not act there).")]
    else:
        b.append(("p", f"Not available: {s.get('frequency_response', {}).get('status')}."))
    b += [("h", 2, "Disturbance cases: critical parameters"),
          ("p", "Relative to the equilibrium at t = 0: peak |balloon altitude deviation| and peak "
                "increase of the maximum longitudinal stress (axial + bending). Reduction = "
                "100 (1 - closed/open)."),
          ("table", ["case", "gust [s]", "status", "open: altitude dev. [m]",
                     "open: stress incr. [MPa]", "closed: altitude dev. [m]",
                     "closed: stress incr. [MPa]", "altitude reduction [%]",
                     "stress reduction [%]"], case_rows(study["cases"]))]
    b += worst_gust_blocks(study)
    if "reductions" in figs:
        b.append(("img", figs["reductions"], "Reductions by control against the thesis's values."))
    for k, v in figs.items():
        if k.startswith("history:"):
            b.append(("img", v, f"Time histories, open vs closed loop: {k.split(':')[1]} "
                                "(the gust window, or the step's rise, shaded; ship thrust against "
                                "its limit)."))
    b += turbulence_blocks(study, outdir, figs)
    head, rows = effort_table(study)
    b += [("h", 2, "Ship effort against its limits"),
          ("p", "Per horizontal axis, as the limits are defined (tetherdyn.scenarios.schema.ends.Ship). "
                "Saturated samples: output samples with a thrust axis at its limit. A run is cut "
                f"short when, in its last {100 * M.END_WINDOW:.0f} % of the time, the ship is still "
                f"moving away (its distance grew by more than {100 * M.DRIFT_GROWTH:.0f} % of its "
                f"peak at a mean speed above {100 * M.DRIFT_SPEED:g} % of its limit) or a critical "
                f"parameter still reaches {100 * M.UNSETTLED_FRACTION:.0f} % of its peak "
                "(tetherdyn.analysis.metrics.settling). The step is held, so its runs must instead "
                f"hold a new constant: over the last {M.HOLD_WINDOW / 60:.0f} min the drift and the "
                "oscillation of the ship's displacement and of the altitude deviation each within "
                f"{100 * M.HOLD_FRACTION:g} % of its peak, the thrust below its limit "
                "(tetherdyn.analysis.metrics.holding)."),
          ("table", head, rows)]
    b.append(("h", 2, "Tether shapes and 3-D views"))
    for k, v in figs.items():
        if k.startswith("shape:"):
            b.append(("img", v, f"Tether shapes, {k[6:].replace(':', ', ')} loop: the x-z plane at true "
                                "scale, and the x and y deflections from t = 0 in metres."))
    for case, path in study.get("views", {}).items():
        page = view.write_view(path, outdir / "views" / f"{case}.html", title=Path(path).stem)
        b.append(("view", path, str(page), f"Interactive 3-D view of {case} (play, scrub, rotate, "
                                           "zoom; colour: tension; exaggeration of the deflection "
                                           "from t = 0)."))
    b += [("h", 2, "Cost-function study")]
    if study["cost_study"]:
        b += cost_blocks(study["cost_study"])
    else:
        b.append(("p", "No cost-function runs in this study."))
    b += comparison_blocks(study)
    b += [("h", 2, "Reading this report"),
          ("p", "See docs/study.md. Rerun one case: `tetherdyn run vhatb-in-plane-jet --set "
                "environment.gusts[0].duration=480` (note: `tetherdyn run` starts from the scenario's "
                "own steady state; the study starts each run from the trimmed ship). Open a run in "
                "3-D: `tetherdyn view runs/FILE.nc`.")]
    write_report(b, outdir, "VHATB 20 km case study")
    study["summary"] = summary_lines(study)
    return figs
