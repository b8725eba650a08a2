"""The points of a sweep: a full grid, a Latin hypercube, and their expansion over turbulence
seeds and open/closed loop.

A point is a dict of dotted scenario keys to values (:mod:`.spec`). The Latin hypercube is
scipy's (``scipy.stats.qmc.LatinHypercube``, McKay, Beckman & Conover 1979): each factor's
range is cut into ``n`` equal strata and every stratum holds exactly one of the ``n`` points;
``seed`` makes it reproducible. Factors written as integer bounds are rounded to integers.
"""
from __future__ import annotations

import itertools

import numpy as np
from scipy.stats import qmc

from tetherdyn.errors import ScenarioError
from tetherdyn.sweep.spec import CONTROL_KEY, SEED_KEY, Vary


def grid(factors: list[Vary]) -> list[dict]:
    """Every combination of the factors' values (the last factor varies fastest)."""
    ranged = [f.key for f in factors if f.bounds is not None]
    if ranged:
        raise ScenarioError(f"--vary {ranged[0]}=lo:hi is a range: it needs --lhs N (or give "
                            "a list of values v1,v2,...)")
    keys = [f.key for f in factors]
    return [dict(zip(keys, combo)) for combo in itertools.product(*(f.values for f in factors))]


def latin_hypercube(factors: list[Vary], n: int, seed: int) -> list[dict]:
    """``n`` points of a Latin hypercube over the factors' ranges (every factor needs lo:hi)."""
    listed = [f.key for f in factors if f.bounds is None]
    if listed:
        raise ScenarioError(f"--lhs: --vary {listed[0]} gives a list of values; a Latin hypercube "
                            "needs a range KEY=lo:hi for every factor")
    if n < 1:
        raise ScenarioError(f"--lhs = {n}: must be at least 1")
    unit = qmc.LatinHypercube(d=len(factors), seed=seed).random(n)
    lo = np.array([f.bounds[0] for f in factors])
    hi = np.array([f.bounds[1] for f in factors])
    sample = lo + unit * (hi - lo)
    return [{f.key: (int(round(v)) if f.integer else float(v)) for f, v in zip(factors, row)}
            for row in sample]


def expand(points: list[dict], seeds: int | None = None, open_and_closed: bool = False) -> list[dict]:
    """Each point once per turbulence seed 0..seeds-1 and once open (control off), once
    closed loop (on); the seed and loop keys are added to the point's inputs."""
    if seeds is not None and seeds < 1:
        raise ScenarioError(f"--seeds = {seeds}: must be at least 1")
    extra: list[list[tuple[str, object]]] = []
    if seeds is not None:
        extra.append([(SEED_KEY, s) for s in range(seeds)])
    if open_and_closed:
        extra.append([(CONTROL_KEY, False), (CONTROL_KEY, True)])
    clash = [key for options in extra for key, _ in options[:1] if any(key in p for p in points)]
    if clash:
        raise ScenarioError(f"{clash[0]} is varied twice: by --vary/--list and by "
                            f"{'--seeds' if clash[0] == SEED_KEY else '--open-and-closed'}")
    return [{**p, **dict(combo)} for p in points for combo in itertools.product(*extra)]
