"""The study's turbulence section: design-level continuous turbulence at the design wind, over
N seeds, open and closed loop.

Each run is the ship-based VHATB scenario without gusts, with ``[environment.turbulence]`` at
its defaults (:class:`~tetherdyn.scenarios.schema.environment.Turbulence`: von Karman, MIL-F-8785C
probability of exceedance 1e-5, "severe", the fact sheet's design/stress level) and one seed.
The section gives, per loop, the distribution of the per-run peaks of the critical parameters,
their extreme-value fit and return values (GEV from :data:`GEV_MIN_RUNS` runs on, Gumbel
below), the probability that a run exceeds the allowed deviations of the scenario's LQR
weights, and the Miner fatigue damage of the wall from the rainflow count of the maximum
longitudinal stress history (:mod:`tetherdyn.analysis.statistics`).
"""
from __future__ import annotations

import math

import numpy as np

from tetherdyn.analysis.statistics import exceedance, fatigue_damage, fit_extremes
from tetherdyn.io.results import read_dataset
from tetherdyn.scenarios.schema.environment import Turbulence
from tetherdyn.scenarios.schema.tether import FatigueCurve
from tetherdyn.study.cases import Case, Run

SEEDS = {"full": 20, "quick": 3}
DURATION = {"full": 1200.0, "quick": 300.0}  # s per run
GEV_MIN_RUNS = 20  # a three-parameter fit needs this many maxima; fewer get the Gumbel
RETURN_PERIODS = (10.0, 100.0, 1000.0)  # runs
SECONDS_PER_YEAR = 365.25 * 86400.0
PEAKS = {"altitude_deviation_m": ("altitude deviation", "m", 1.0),
         "stress_increase_Pa": ("stress increase", "MPa", 1e-6)}


def case() -> Case:
    """The turbulence case, titled from the turbulence defaults."""
    t = Turbulence()
    title = (f"design-level turbulence, {t.model.replace('_', ' ')}, probability of exceedance "
             f"{t.probability_of_exceedance:g}")
    return Case("vhatb-turbulence", title, "x", "turbulence", 0.0, None, 0.0, 0.0)


def runs(quick: bool, loops: list[str], elements: int) -> list[Run]:
    """N seeds x ``loops`` turbulent runs at ``elements`` elements."""
    mode = "quick" if quick else "full"
    c = case()
    return [Run(c, 0.0, elements, DURATION[mode], loop, seed=seed)
            for seed in range(SEEDS[mode]) for loop in loops]


def section(records: list[dict], limits: dict, curve: FatigueCurve | None = None,
            bootstrap: int = 200) -> dict:
    """Statistics of the turbulence ``records`` (completed runs only) per loop: peaks, fits,
    return values, exceedance of ``limits`` (keys of :data:`PEAKS`, SI) and fatigue."""
    curve = curve or FatigueCurve()
    out = {"turbulence": Turbulence().model_dump(), "limits": limits, "loops": {},
           "fatigue_curve": curve.model_dump()}
    for loop in sorted({r["loop"] for r in records}, key=lambda name: (name != "open", name)):
        done = [r for r in records if r["loop"] == loop and r["status"] == "completed"]
        entry = {"runs": len(done), "failed": sum(1 for r in records if r["loop"] == loop
                                                  and r["status"] != "completed")}
        if not done:
            out["loops"][loop] = entry
            continue
        entry["duration_s"] = float(done[0]["sim_duration_s"])
        entry["wall_time_s"] = float(np.mean([r["wall_time_s"] for r in done]))
        dist = "gev" if len(done) >= GEV_MIN_RUNS else "gumbel"
        for key in PEAKS:
            x = np.array([r[key] for r in done], float)
            item = {"peaks": x.tolist(), "mean": float(x.mean()), "max": float(x.max())}
            try:
                fit = fit_extremes(x, RETURN_PERIODS, dist, bootstrap=bootstrap)
                item.update(distribution=dist, params=list(fit.params),
                            return_periods=list(RETURN_PERIODS), levels=fit.levels.tolist(),
                            lower=fit.lower.tolist(), upper=fit.upper.tolist(), fit=fit)
            except ValueError as exc:
                fit = None
                item["fit_status"] = str(exc)
            item["exceedance"] = exceedance(x, limits[key], fit)
            entry[key] = item
        damage = [fatigue_damage(read_dataset(r["file"])["max_longitudinal_stress"].values,
                                 r["sim_duration_s"], curve) for r in done]
        d = np.array([f.damage for f in damage])
        entry["fatigue"] = {"damage_per_run": d.tolist(), "mean_damage": float(d.mean()),
                            "life_years": (entry["duration_s"] / d.mean() / SECONDS_PER_YEAR
                                           if d.mean() > 0 else math.inf),
                            "example": damage[int(np.argmax(d))]}
        out["loops"][loop] = entry
    return out


def serialisable(sec: dict) -> dict:
    """The section without the fit and fatigue objects (for study.json)."""
    loops = {}
    for loop, entry in sec["loops"].items():
        e = {k: ({kk: vv for kk, vv in v.items() if kk != "fit"} if k in PEAKS else v)
             for k, v in entry.items()}
        if "fatigue" in e:
            e["fatigue"] = {k: v for k, v in e["fatigue"].items() if k != "example"}
        loops[loop] = e
    return {**sec, "loops": loops}
