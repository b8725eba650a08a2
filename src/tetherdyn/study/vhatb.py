"""`tetherdyn study vhatb`: the 20 km case study (thesis ch. 9) from steady state to report.

Sections: steady state and stress profiles, drag sensitivities, modes, disturbance cases open
and closed loop, LQR cost-function study, comparison with the thesis, report.
"""
from __future__ import annotations

import dataclasses
import math
import time
from pathlib import Path
from typing import Callable, Optional, Protocol

from tetherdyn.analysis.metrics import CRITICAL, reduction
from tetherdyn.control.comparison import compare_inputs
from tetherdyn.io.results import write_json_atomic
from tetherdyn.scenarios.loader import load_scenario
from tetherdyn.study import cases as C
from tetherdyn.study import control
from tetherdyn.study import turbulence as turb
from tetherdyn.study.content import build_report
from tetherdyn.study.facts import scenario_facts
from tetherdyn.study.linear import linear_section
from tetherdyn.study.manifest import Manifest, configuration_hash
from tetherdyn.study.runner import Interrupted, run_all
from tetherdyn.study.steady_profile import sensitivity, summary, trim
from tetherdyn.study.worst_gust import worst_gust_section

THESIS_REDUCTION = {"in-plane": 65.0, "out-of-plane": 90.0}  # %, the thesis's practical controllers
# drag-coefficient sweeps, each through the nominal value (0.2 and 1.2) and on both sides of it
BALLOON_CD = {"full": (0.15, 0.2, 0.3, 0.45, 0.7), "quick": (0.15, 0.2, 0.45)}
TETHER_CD = {"full": (0.5, 0.8, 1.2, 1.6), "quick": (0.8, 1.2, 1.6)}
COST_STUDY_CASES = ("vhatb-in-plane-jet", "vhatb-out-of-plane-jet")


def _steady_section(quick: bool) -> dict:

    base, extra = C.base_scenario_name()
    over = {**extra, "tether.elements": C.QUICK_ELEMENTS if quick else C.FULL_ELEMENTS,
            "environment.gusts": []}
    sc = load_scenario(base, over)
    tr = trim(sc)
    s = summary(tr)
    mode = "quick" if quick else "full"
    s["sensitivity"] = {
        "balloon drag coefficient": sensitivity(base, over, "balloon.drag_coefficient",
                                                BALLOON_CD[mode]),
        "tether drag coefficient": sensitivity(base, over, "tether.drag_coefficient",
                                               TETHER_CD[mode])}
    s["facts"] = scenario_facts(sc, tr.model.wind_field)
    s["scenario"] = base
    s["overrides"] = over
    s["steady_residual"] = tr.steady.residual
    s["positions"] = tr.positions
    s.update(linear_section(tr))
    return s


class Announce(Protocol):
    """Where the study says what it does: ``announce(text, bar=...)`` as a section starts
    (``bar``: the section draws a progress bar of its own), ``announce.detail(text)`` for a
    step inside one (:class:`tetherdyn.cli.progress.Phases` is one)."""

    def __call__(self, text: str, bar: bool = False) -> None: ...

    def detail(self, text: str) -> None: ...


class _Silent:
    def __call__(self, text: str, bar: bool = False) -> None:
        pass

    def detail(self, text: str) -> None:
        pass


def run_study(outdir: Path, quick: bool = False, workers: int = 2, progress: bool = True,
              announce: Optional[Announce] = None) -> dict:
    """Run every section; write netCDF runs, figures, study.json and the report into ``outdir``;
    each section is announced to ``announce`` (none: silent) and the runs draw bars when
    ``progress``.

    Runs finished by an earlier, interrupted call with the same configuration are reused
    (:mod:`.manifest`); a folder of another configuration is emptied first."""
    started = time.perf_counter()
    say = announce or _Silent()
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    say("steady state, drag sensitivities, linear model and modes")
    steady = _steady_section(quick)
    runs = C.study_runs(quick, ["open", "closed"])
    # cost-function study: every weighting on the jet cases
    extra = [w for w in control.WEIGHTINGS if w != "closed"]
    runs += [r for r in C.study_runs(quick, extra)
             if r.case.name in COST_STUDY_CASES and r.gust_duration == _mid(quick, r.case)]
    # the design (hence its margins) does not depend on the gust: compute them once per
    # weighting, and start those slower runs first
    runs = [dataclasses.replace(r, margins=True) if r.loop != "open" and r.case.name ==
            COST_STUDY_CASES[0] and r.gust_duration == _mid(quick, r.case) else r for r in runs]
    runs.sort(key=lambda r: not r.margins)
    runs += turb.runs(quick, ["open", "closed"], C.QUICK_ELEMENTS if quick else C.FULL_ELEMENTS)

    manifest = Manifest(outdir, configuration_hash(runs))
    say(f"{len(runs)} runs: gust cases open and closed loop, cost study, turbulence", bar=progress)
    everything = run_all(runs, outdir / "runs", workers, progress, manifest)
    records = [r for r in everything if "seed" not in r]
    turbulent = [r for r in everything if "seed" in r]
    try:
        say("worst-gust search (modes, coarse sweep, refinement)", bar=progress)
        searched = worst_gust_section(outdir, quick, ["open", "closed"], workers, progress, say.detail)
    except KeyboardInterrupt:  # the search's own runs are kept in outdir/worst-gust
        raise Interrupted(len(everything), len(everything)) from None
    facts = steady["facts"]
    limits = {"altitude_deviation_m": facts.get("weight_altitude_m", math.nan),
              "stress_increase_Pa": facts.get("weight_stress_Pa", math.nan)}
    study = {"mode": "quick" if quick else "full", "workers": workers,
             "elements": C.QUICK_ELEMENTS if quick else C.FULL_ELEMENTS,
             "steady": steady, "runs": records,
             "cases": case_table(records), "cost_study": cost_table(records), "worst_gust": searched,
             "turbulence": turb.section(turbulent, limits, _fatigue_curve()),
             "turbulence_runs": turbulent}
    say("input models side by side (serial runs)")
    study["input_models"] = input_models(quick, say.detail)
    say("figures and report")
    study["figures"] = build_report(study, outdir)
    study["wall_time_s"] = time.perf_counter() - started
    doc = {k: v for k, v in study.items() if k != "steady"}
    doc["steady"] = {k: v for k, v in steady.items() if k not in ("profile", "positions")}
    doc["turbulence"] = turb.serialisable(study["turbulence"])
    write_json_atomic(doc, outdir / "study.json")
    return study


def _fatigue_curve():
    """The base scenario's ``[tether.fatigue]`` (None: the defaults)."""

    base, extra = C.base_scenario_name()
    return load_scenario(base, extra).tether.fatigue


def input_models(quick: bool, progress: Optional[Callable[[str], None]] = None) -> dict:
    """The ship's input models side by side (:mod:`tetherdyn.control.comparison`) on the
    study's jet-level gusts, at the study's N and run length (serial, after the pool); each
    step told to ``progress``."""
    base, extra = C.base_scenario_name()
    elements = C.QUICK_ELEMENTS if quick else C.FULL_ELEMENTS
    sc = load_scenario(base, {**extra, "tether.elements": elements})
    durations = C.QUICK_DURATIONS if quick else C.FULL_DURATIONS
    return compare_inputs(sc, gusts=[(p, d) for p in C.AXES.values() for d in durations],
                          after_gust=C.QUICK_AFTER_GUST if quick else C.AFTER_GUST, progress=progress)


def _mid(quick: bool, case) -> float:
    if case.shape == "step":
        return case.duration
    d = C.QUICK_DURATIONS if quick else C.FULL_DURATIONS
    return d[len(d) // 2]


def case_table(records: list[dict]) -> list[dict]:
    """One row per case and gust duration: open- and closed-loop critical parameters, reductions."""
    by = {(r["case"], r["gust_duration_s"], r["loop"]): r for r in records}
    rows = []
    for (case, T, loop), r in by.items():
        if loop != "open":
            continue
        closed = by.get((case, T, "closed"), {})
        row = {"case": case, "title": r["title"], "plane": r["plane"], "shape": r.get("shape"),
               "gust_duration_s": T,
               "status": r["status"], "closed_status": closed.get("status", "not run")}
        for k in CRITICAL:
            row[f"open_{k}"] = r.get(k, math.nan)
            row[f"closed_{k}"] = closed.get(k, math.nan)
        row["altitude_reduction_pct"] = reduction(row["open_altitude_deviation_m"],
                                                  row["closed_altitude_deviation_m"])
        row["stress_reduction_pct"] = reduction(row["open_stress_increase_Pa"],
                                                row["closed_stress_increase_Pa"])
        for k in ("ship_displacement_m", "ship_speed_m_s", "ship_acceleration_m_s2",
                  "thrust_change_N"):
            row[f"closed_{k}"] = closed.get(k, math.nan)
        rows.append(row)
    return rows


def cost_table(records: list[dict]) -> list[dict]:
    """Rows of the cost-function study: each weighting on the cost-study cases at the duration
    the non-nominal weightings were run at; the margins come from the weighting's design."""
    open_by = {(r["case"], r["gust_duration_s"]): r for r in records if r["loop"] == "open"}
    studied = {r["gust_duration_s"] for r in records if r["loop"] not in ("open", "closed")}
    margins = {r["loop"]: r["margins"] for r in records if "margins" in r}
    rows = []
    for r in records:
        if (r["loop"] == "open" or r["case"] not in COST_STUDY_CASES
                or r["gust_duration_s"] not in studied):
            continue
        o = open_by.get((r["case"], r["gust_duration_s"]), {})
        rows.append({"case": r["case"], "gust_duration_s": r["gust_duration_s"],
                     "weighting": r["loop"], "status": r["status"],
                     "altitude_reduction_pct": reduction(o.get("altitude_deviation_m", math.nan),
                                                         r.get("altitude_deviation_m", math.nan)),
                     "stress_reduction_pct": reduction(o.get("stress_increase_Pa", math.nan),
                                                       r.get("stress_increase_Pa", math.nan)),
                     **{k: r.get(k, math.nan) for k in ("ship_displacement_m", "ship_speed_m_s",
                                                       "ship_acceleration_m_s2",
                                                       "thrust_change_N")},
                     "max_real_pole": r.get("max_real_pole", math.nan),
                     "margins": _margin_text(margins.get(r["loop"]))})
    return sorted(rows, key=lambda row: (row["case"], row["weighting"]))


def _margin_text(margins) -> str:
    """Short text of a design's margins: simultaneous disk margin, its gain and phase ranges."""
    if not isinstance(margins, dict):
        return str(margins or "not available")
    sim = margins.get("simultaneous", {})
    try:
        return (f"disk {sim['disk_margin']:.2f}: gain {sim['disk_gain_lower']:.2f}-"
                f"{sim['disk_gain_upper']:.2f}, phase {sim['disk_phase_margin_deg']:.0f} deg")
    except (KeyError, TypeError, ValueError):
        return str(margins)
