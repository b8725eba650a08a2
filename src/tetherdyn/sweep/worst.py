"""The worst 1-cos gust, searched: a coarse sweep over the gust duration for every amplitude
profile, axis and loop, then a bounded optimiser on the best candidates.

The search space (:class:`SearchSpace`): the gust duration T in [T_lo, T_hi] (by default from
half the shortest to twice the longest period of the scenario's lowest modes,
:func:`duration_range`), a set of amplitude profiles (:class:`Profile`: altitude band, taper and
amplitude of the 1-cos gust), the axes (x in-plane, y out-of-plane) and the loops (open,
closed). Each evaluation is one nonlinear run; its objectives are the peak increase of the
maximum longitudinal stress and the peak balloon altitude deviation (:data:`OBJECTIVES`).

Algorithm (:func:`search`): T on a logarithmic grid of ``coarse`` points for every discrete
combination (all on the cluster at once); where an objective's largest value of a combination
lies at an end of its grid, the grid is extended beyond that end by its own ratio, a point at a
time, until the maximum is inside or ``extend`` points were added (:func:`_extend`: a response
that still grows at twice the longest mode period, the quasi-static rise of a slow system, is
followed there, and one still at an end after that is flagged ``at_bound``); then, per
objective and loop, the ``refine``
largest local maxima along T are refined by ``scipy.optimize.minimize_scalar`` (bounded,
Brent's method on ln T between the grid neighbours of the maximum, to a relative tolerance
``xtol`` in T, at most ``max_evaluations`` runs each), the refinements running concurrently.
The worst found per objective and loop is placed against the mode periods (:func:`placement`).
The evaluator is a plain callable, so the search is tested on analytic objectives too.
"""
from __future__ import annotations

import itertools
import math
import threading
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict, dataclass, field, replace
from typing import Callable, Optional

import numpy as np
from scipy.optimize import minimize_scalar

from tetherdyn.errors import ScenarioError
from tetherdyn.io.results import write_text_atomic
from tetherdyn.sweep.spec import SweepSpec, resolve
from tetherdyn.sweep.store import csv_text

OBJECTIVES = {"stress": "stress_increase_Pa", "altitude": "altitude_deviation_m"}
AXES = {"x": "in-plane", "y": "out-of-plane"}


@dataclass(frozen=True)
class Profile:
    """Where and how strong the gust is: ``amplitude`` [m/s] inside ``altitude`` [m] (None:
    every altitude) with cosine tapers of ``taper`` [m] outside it."""

    name: str
    amplitude: float
    altitude: Optional[tuple[float, float]] = None
    taper: float = 0.0


@dataclass(frozen=True)
class Combo:
    """One discrete choice of the search: amplitude profile, gust axis, loop."""

    profile: Profile
    axis: str  # x | y
    loop: str  # open | closed


@dataclass(frozen=True)
class Candidate:
    combo: Combo
    duration: float  # s

    def inputs(self) -> dict:
        return {"profile": self.combo.profile.name, "axis": self.combo.axis, "loop": self.combo.loop,
                "gust_duration_s": self.duration}


@dataclass(frozen=True)
class SearchSpace:
    durations: tuple[float, float]  # s, the range of T
    profiles: tuple[Profile, ...]
    axes: tuple[str, ...] = ("x", "y")
    loops: tuple[str, ...] = ("open",)
    coarse: int = 8  # durations per combination on the coarse grid (log-spaced)
    refine: int = 2  # local maxima refined per objective and loop
    max_evaluations: int = 8  # runs per refinement
    xtol: float = 0.02  # relative tolerance in T of a refinement
    extend: int = 3  # grid points added at most beyond each end where a maximum sits (:func:`_extend`)

    def combos(self) -> list[Combo]:
        return [Combo(p, a, lp) for p, a, lp in itertools.product(self.profiles, self.axes, self.loops)]

    def grid(self) -> np.ndarray:
        return np.geomspace(self.durations[0], self.durations[1], self.coarse)

    def ratio(self) -> float:
        """The ratio of neighbouring durations of :meth:`grid`."""
        return (self.durations[1] / self.durations[0]) ** (1.0 / max(self.coarse - 1, 1))


Evaluate = Callable[[list[Candidate]], list[dict]]  # candidate -> metrics (OBJECTIVES' keys)


@dataclass
class Evaluation:
    candidate: Candidate
    metrics: dict
    stage: str  # coarse | refine


@dataclass
class SearchResult:
    evaluations: list[Evaluation] = field(default_factory=list)
    worst: dict = field(default_factory=dict)  # (objective, loop) "stress/open" -> entry

    def rows(self) -> list[dict]:
        """Every evaluation as a table row: inputs, stage, objectives, status."""
        return [{**e.candidate.inputs(), "stage": e.stage,
                 **{k: e.metrics.get(k, math.nan) for k in OBJECTIVES.values()},
                 "status": e.metrics.get("status", "completed"), "message": e.metrics.get("message", "")}
                for e in self.evaluations]


class _Memo:
    """The evaluations made so far (thread-safe); a candidate is evaluated once."""

    def __init__(self, evaluate: Evaluate):
        self.evaluate, self.lock = evaluate, threading.Lock()
        self.done: dict[Candidate, Evaluation] = {}
        self.order: list[Evaluation] = []

    def __call__(self, candidates: list[Candidate], stage: str) -> list[dict]:
        with self.lock:
            todo = [c for c in dict.fromkeys(candidates) if c not in self.done]
        for c, m in zip(todo, self.evaluate(todo) if todo else []):
            with self.lock:
                if c not in self.done:
                    self.done[c] = Evaluation(c, m, stage)
                    self.order.append(self.done[c])
        return [self.done[c].metrics for c in candidates]


def _value(metrics: dict, key: str) -> float:
    v = metrics.get(key, math.nan)
    return v if isinstance(v, (int, float)) and math.isfinite(v) else -math.inf


def local_maxima(values: np.ndarray) -> list[int]:
    """Indices of the local maxima of ``values`` along the grid (ends included)."""
    n = len(values)
    return [i for i in range(n) if np.isfinite(values[i]) and values[i] > -math.inf
            and (i == 0 or values[i] >= values[i - 1]) and (i == n - 1 or values[i] >= values[i + 1])]


def _refine(memo: _Memo, combo: Combo, key: str, lo: float, hi: float, space: SearchSpace) -> None:
    def negative(log_t: float) -> float:
        value = _value(memo([Candidate(combo, float(math.exp(log_t)))], "refine")[0], key)
        return -value if math.isfinite(value) else math.inf

    minimize_scalar(negative, bounds=(math.log(lo), math.log(hi)), method="bounded",
                    options={"xatol": math.log1p(space.xtol), "maxiter": space.max_evaluations})


def _values(memo: _Memo, combo: Combo, grid: list[float], key: str) -> np.ndarray:
    return np.array([_value(memo.done[Candidate(combo, T)].metrics, key) for T in grid])


def _extend(memo: _Memo, space: SearchSpace, grids: dict[Combo, list[float]]) -> None:
    """Extend each combination's grid (in place) beyond an end where the largest value of an
    objective lies (strictly larger than the rest), by the grid ratio, one point per round
    (a round's runs all at once), at most ``space.extend`` points each way; the new runs are
    of stage ``extend``."""
    ratio = space.ratio()
    for _ in range(space.extend):
        todo: list[Candidate] = []
        for combo, grid in grids.items():
            upper = lower = False
            for key in OBJECTIVES.values():
                values = _values(memo, combo, grid, key)
                upper |= bool(values[-1] > values[:-1].max())  # strictly the largest
                lower |= bool(values[0] > values[1:].max())
            if upper:
                todo.append(Candidate(combo, grid[-1] * ratio))
            if lower:
                todo.append(Candidate(combo, grid[0] / ratio))
        if not todo:
            return
        memo(todo, "extend")
        for c in todo:
            grid = grids[c.combo]
            if c.duration > grid[-1]:
                grid.append(c.duration)
            else:
                grid.insert(0, c.duration)


def search(space: SearchSpace, evaluate: Evaluate, modes: Optional[list[dict]] = None,
           threads: int = 8) -> SearchResult:
    """The worst gust per objective and loop (module docstring); ``modes`` (rows of
    :meth:`tetherdyn.solvers.modes.ModeSet.table`) place it against the mode periods."""
    memo = _Memo(evaluate)
    combos = space.combos()
    grids = {c: [float(T) for T in space.grid()] for c in combos}
    memo([Candidate(c, T) for c in combos for T in grids[c]], "coarse")
    _extend(memo, space, grids)
    jobs = []
    for key, loop in itertools.product(OBJECTIVES.values(), space.loops):
        peaks = []
        for combo in combos:
            if combo.loop == loop:
                values = _values(memo, combo, grids[combo], key)
                peaks += [(values[i], combo, i) for i in local_maxima(values)]
        peaks.sort(key=lambda p: -p[0])
        for _, combo, i in peaks[:space.refine]:
            grid = grids[combo]
            lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, len(grid) - 1)]
            if hi > lo:
                jobs.append((combo, key, float(lo), float(hi)))
    pool = ThreadPoolExecutor(max_workers=max(1, min(threads, len(jobs) or 1)))
    try:
        for fut in [pool.submit(_refine, memo, combo, key, lo, hi, space) for combo, key, lo, hi in jobs]:
            fut.result()
    except BaseException:  # Ctrl-C: do not wait for the refinements (their runs are cancelled)
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown()
    result = SearchResult(memo.order)
    for name, key in OBJECTIVES.items():
        for loop in space.loops:
            mine = [e for e in memo.order if e.candidate.combo.loop == loop
                    and math.isfinite(_value(e.metrics, key))]
            if not mine:
                continue
            best = max(mine, key=lambda e: _value(e.metrics, key))
            grid = grids[best.candidate.combo]
            T = best.candidate.duration
            result.worst[f"{name}/{loop}"] = {
                "objective": key, "loop": loop, "value": best.metrics[key],
                **best.candidate.inputs(), "profile_detail": asdict(best.candidate.combo.profile),
                "searched_durations_s": [grid[0], grid[-1]],
                "at_bound": "upper" if T >= grid[-1] else "lower" if T <= grid[0] else None,
                "placement": placement(T, modes or [])}
    return result


def placement(duration: float, modes: list[dict]) -> dict:
    """Where a gust of ``duration`` [s] sits against the mode periods: the mode whose period is
    nearest in ratio, T / its period, and the modes whose periods bracket T."""
    finite = [m for m in modes if math.isfinite(m.get("period_s", math.inf)) and m["period_s"] > 0]
    if not finite:
        return {}
    near = min(finite, key=lambda m: abs(math.log(duration / m["period_s"])))
    below = [m for m in finite if m["period_s"] <= duration]
    above = [m for m in finite if m["period_s"] > duration]

    def brief(m):
        return None if m is None else {k: m[k] for k in ("mode", "label", "period_s", "damping_ratio")}

    return {"nearest_mode": brief(near), "duration_over_period": duration / near["period_s"],
            "longer_mode": brief(min(above, key=lambda m: m["period_s"]) if above else None),
            "shorter_mode": brief(max(below, key=lambda m: m["period_s"]) if below else None)}


def duration_range(modes: list[dict], below: float = 0.5, beyond: float = 2.0) -> tuple[float, float]:
    """[``below`` x the shortest, ``beyond`` x the longest] finite mode period [s]."""
    periods = [m["period_s"] for m in modes
               if math.isfinite(m.get("period_s", math.inf)) and m["period_s"] > 0]
    if not periods:
        raise ValueError("no finite mode period to take the duration range from")
    return below * min(periods), beyond * max(periods)


def gust_overrides(candidate: Candidate, start: float, after: float, has_control: bool) -> dict:
    """The scenario overrides of one candidate: its gust alone, starting at ``start`` [s], and
    the run ``after`` [s] longer than the gust; the loop as control.enabled."""
    p = candidate.combo.profile
    gust = {"shape": "one-minus-cosine", "axis": candidate.combo.axis, "amplitude": p.amplitude,
            "start": start, "duration": candidate.duration}
    if p.altitude is not None:
        gust.update(altitude=list(p.altitude), taper=p.taper)
    out = {"environment.gusts": [gust], "simulation.duration": start + candidate.duration + after}
    if has_control:
        out["control.enabled"] = candidate.combo.loop == "closed"
    return out


@dataclass
class SweepEvaluator:
    """Evaluates candidates as runs of a sweep on a :class:`~tetherdyn.sweep.execute.Runner`:
    the scenario ``source`` with ``overrides`` and each candidate's gust."""

    source: str
    overrides: dict
    runner: object  # tetherdyn.sweep.execute.Runner
    start: float  # s, gust start
    after: float  # s simulated after the gust
    has_control: bool

    def tasks(self, candidates: list[Candidate]):
        points = [gust_overrides(c, self.start, self.after, self.has_control) for c in candidates]
        tasks = resolve(SweepSpec(self.source, points, self.overrides))
        return [replace(t, inputs=c.inputs()) for t, c in zip(tasks, candidates)]

    def __call__(self, candidates: list[Candidate]) -> list[dict]:
        records = self.runner.evaluate(self.tasks(candidates))
        return [{**r.metrics, "status": r.status, "message": r.message, "run_id": r.run_id} for r in records]


# --------------------------------------------------------------------------- set-up and run
def relevant_modes(table: list[dict]) -> list[dict]:
    """The oscillatory modes a gust can resonate with: not rigid, finite period, damping ratio
    below 1, from the longest period down to the first axial mode (the one the stress follows)
    when the table reaches it."""
    modes = sorted((m for m in table if m["label"] != "rigid" and math.isfinite(m["period_s"])
                    and m["period_s"] > 0 and 0.0 <= m["damping_ratio"] < 1.0), key=lambda m: -m["period_s"])
    axial = next((i for i, m in enumerate(modes) if m["label"] == "axial"), None)
    return modes if axial is None else modes[:axial + 1]


def parse_profile(text: str) -> Profile:
    """``NAME=LO:HI:TAPER:AMPLITUDE`` (a band [m], taper [m], amplitude [m/s]) or
    ``NAME=full:AMPLITUDE`` (every altitude)."""
    name, sep, raw = text.partition("=")
    parts = raw.split(":")
    try:
        if sep and name and parts[0] == "full" and len(parts) == 2:
            return Profile(name.strip(), float(parts[1]))
        if sep and name and len(parts) == 4:
            lo, hi, taper, amplitude = map(float, parts)
            if lo < hi and taper >= 0:
                return Profile(name.strip(), amplitude, (lo, hi), taper)
    except ValueError:
        pass
    raise ScenarioError(f"--profile {text!r}: expected NAME=LO:HI:TAPER:AMPLITUDE (m, m, m/s; LO < HI, "
                        "TAPER >= 0) or NAME=full:AMPLITUDE")


def profiles_of(scenario) -> tuple[Profile, ...]:
    """Default amplitude profiles: each gust of the scenario (its band, taper and amplitude)
    and the first gust's amplitude over the full height."""
    out, seen = [], set()
    for i, g in enumerate(scenario.environment.gusts):
        band = tuple(g.altitude) if g.altitude is not None else None
        if (band, g.taper, g.amplitude) in seen:
            continue
        seen.add((band, g.taper, g.amplitude))
        name = "full" if band is None else f"{band[0] / 1e3:g}-{band[1] / 1e3:g}km"
        out.append(Profile(name, abs(g.amplitude), band, g.taper if band is not None else 0.0))
    if out and all(p.altitude is not None for p in out):
        out.append(Profile("full", out[0].amplitude))
    return tuple(out)


@dataclass(frozen=True)
class WorstCaseSetup:
    """A search on a scenario: its source and overrides, the space, the gust start and the
    time simulated after the gust [s], and the mode table the result is placed against."""

    source: str
    overrides: dict
    space: SearchSpace
    start: float
    after: float
    modes: tuple = ()


def find_worst(setup: WorstCaseSetup, runner, has_control: bool) -> SearchResult:
    """:func:`search` with every evaluation a run of the sweep machinery on ``runner``."""
    evaluate = SweepEvaluator(setup.source, setup.overrides, runner, setup.start, setup.after, has_control)
    return search(setup.space, evaluate, list(setup.modes))


def summary_lines(result: SearchResult) -> list[str]:
    """One line per objective and loop: the worst gust and where it sits against the modes."""
    lines = []
    for name, w in result.worst.items():
        value = w["value"] / 1e6 if w["objective"] == "stress_increase_Pa" else w["value"]
        unit = "MPa" if w["objective"] == "stress_increase_Pa" else "m"
        where = w["placement"]
        near = where.get("nearest_mode")
        mode = "" if not near else (
            f"; T = {where['duration_over_period']:.2f} x the {near['period_s']:.1f} s period of mode "
            f"{near['mode']} ({near['label']}, damping {100 * near['damping_ratio']:.1f} %)")
        lines.append(f"worst {name}: +{value:.3g} {unit} for a {w['gust_duration_s']:.1f} s "
                     f"{AXES[w['axis']]} gust, profile {w['profile']}{mode}")
    return lines


def write_search(result: SearchResult, setup: WorstCaseSetup, store) -> dict:
    """``evaluations.csv`` (every run of the search) and the gathered ``sweep.nc`` /
    ``metrics.csv`` into the store's folder; returns the JSON document of the search."""
    rows = result.rows()
    table = write_text_atomic(csv_text(rows), store.folder / "evaluations.csv")
    records = [store.load(e.metrics["run_id"]) for e in result.evaluations if "run_id" in e.metrics]
    paths = store.write_outputs([r for r in records if r is not None])
    space = setup.space
    return {"scenario": setup.source, "overrides": setup.overrides, "summary": summary_lines(result),
            "worst": result.worst, "evaluations": len(rows),
            "space": {"durations_s": list(space.durations), "profiles": [asdict(p) for p in space.profiles],
                      "axes": list(space.axes), "loops": list(space.loops), "coarse": space.coarse,
                      "refine": space.refine, "max_evaluations": space.max_evaluations, "xtol": space.xtol,
                      "extend": space.extend,
                      "gust_start_s": setup.start, "after_gust_s": setup.after},
            "modes": list(setup.modes), **paths, "evaluations_table": str(table)}
