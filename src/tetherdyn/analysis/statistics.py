"""Statistics of many turbulent runs: per-run extremes, extreme-value fits and return values,
exceedance probabilities of limits, and fatigue damage of the tether wall.

* Per-run extremes (:func:`run_extremes`): the critical parameters of
  :mod:`tetherdyn.study.metrics` (peak balloon altitude deviation, peak increase of the maximum
  longitudinal stress), and the stress history the fatigue count uses.
* Extreme values (:func:`fit_extremes`): the per-run peaks are block maxima (one block per
  run); a GEV (or Gumbel) fit by maximum likelihood with pyextremes gives the return value
  x_T exceeded once in T runs on average, with bootstrap confidence intervals.
* Exceedance (:func:`exceedance`): the probability that one run's peak exceeds a limit, counted
  (with its Clopper-Pearson interval) and from the fitted distribution.
* Fatigue (:func:`fatigue_damage`): rainflow cycles of the stress history (ASTM E1049-85, the
  ``rainflow`` package) against the wall's S-N curve
  (:class:`~tetherdyn.scenarios.schema.tether.FatigueCurve`), summed by Miner's rule
  D = sum n_i / N_i; the life is the record's duration over D.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
from scipy import stats

from tetherdyn.scenarios.schema.tether import FatigueCurve

FIT_DISTRIBUTIONS = {"gev": "genextreme", "gumbel": "gumbel_r"}
FIT_NAMES = {"gev": "GEV", "gumbel": "Gumbel"}  # as the figures and the report write them
BOOTSTRAP_SEED = 20140  # the bootstrap intervals are reproducible
BOOTSTRAP_CHUNK = 50  # pyextremes computes up to this many resamples without a process pool


# --------------------------------------------------------------------------- per run
def run_extremes(ds) -> dict:
    """Peak balloon altitude deviation [m], peak increase of the maximum longitudinal stress
    [Pa] (both from t = 0, the steady state) and the peak stress [Pa] of one run."""
    z = ds["balloon_altitude"].values
    s = ds["max_longitudinal_stress"].values
    return {"altitude_deviation_m": float(np.max(np.abs(z - z[0]))),
            "stress_increase_Pa": float(np.max(s) - s[0]),
            "max_stress_Pa": float(np.max(s))}


# --------------------------------------------------------------------------- extremes
@dataclass(frozen=True)
class ExtremeFit:
    """A fitted block-maximum distribution: ``distribution`` (gev or gumbel), its scipy
    parameters ``params`` (shape first for the GEV, then location, scale), and the return
    values ``levels`` with their confidence bounds ``lower``, ``upper`` at ``periods`` (in
    blocks, i.e. runs)."""

    distribution: str
    params: tuple[float, ...]
    periods: np.ndarray
    levels: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    alpha: float

    def exceedance_probability(self, limit: float) -> float:
        """P(one block's maximum > ``limit``) of the fitted distribution."""
        return float(getattr(stats, FIT_DISTRIBUTIONS[self.distribution]).sf(limit, *self.params))


def fit_extremes(maxima, periods=(2.0, 10.0, 100.0, 1000.0), distribution: str = "gev",
                 alpha: float = 0.95, bootstrap: int = 200) -> ExtremeFit:
    """Fit the block maxima ``maxima`` (one per run) by maximum likelihood with pyextremes
    and return the values at ``periods`` [runs] with ``alpha`` bootstrap intervals (from
    ``bootstrap`` resamples, rounded up to a multiple of 50; reproducible).

    The fit is made on the maxima divided by their standard deviation and scaled back (both
    distributions are location-scale families): scipy's optimiser, started at scale 1,
    degenerates on maxima of order 1e7 (stresses in Pa: a shape of -15, a scale of 0.4 Pa);
    centring them as well makes it stall at location 0."""
    import pandas as pd  # noqa: PLC0415
    from pyextremes import EVA  # noqa: PLC0415

    x = np.asarray(maxima, float)
    if x.size < 3 or np.ptp(x) == 0.0:
        raise ValueError(f"an extreme-value fit needs at least 3 distinct maxima, got {x.size}")
    std = float(np.std(x))
    block = pd.Timedelta(days=1)  # one block per run; periods are counted in blocks
    index = pd.Timestamp("2000-01-01") + block * np.arange(x.size)
    eva = EVA.from_extremes(pd.Series(x / std, index=index), method="BM", extremes_type="high",
                            block_size=block)
    eva.fit_model("MLE", distribution=FIT_DISTRIBUTIONS[distribution])
    # pyextremes draws its bootstrap seeds from NumPy's global generator and forks a process
    # pool for more than 50 samples at once: seed it (and restore it after), and grow the
    # sample 50 at a time, in this process
    state = np.random.get_state()
    np.random.seed(BOOTSTRAP_SEED)
    try:
        with warnings.catch_warnings(), np.errstate(all="ignore"):
            warnings.simplefilter("ignore", RuntimeWarning)  # degenerate resamples
            n = BOOTSTRAP_CHUNK
            while n < bootstrap:
                eva.get_return_value(periods[0], return_period_size=block, alpha=alpha,
                                     n_samples=n)
                n += BOOTSTRAP_CHUNK
            table = eva.get_summary(return_period=list(periods), return_period_size=block,
                                    alpha=alpha, n_samples=n)
    finally:
        np.random.set_state(state)
    *shape, loc, scale = (float(v) for v in eva.model.fit_parameters.values())
    back = lambda column: std * table[column].to_numpy(float)  # noqa: E731
    return ExtremeFit(distribution, (*shape, std * loc, std * scale), np.asarray(periods, float),
                      back("return value"), back("lower ci"), back("upper ci"), alpha)


def exceedance(maxima, limit: float, fit: ExtremeFit | None = None,
               confidence: float = 0.95) -> dict:
    """P(a run's peak > ``limit``): the counted fraction with its Clopper-Pearson interval
    and, given ``fit``, the fitted distribution's value."""
    x = np.asarray(maxima, float)
    k = int(np.sum(x > limit))
    ci = stats.binomtest(k, x.size).proportion_ci(confidence, method="exact")
    out = {"limit": float(limit), "runs": int(x.size), "exceeded": k, "fraction": k / x.size,
           "fraction_low": float(ci.low), "fraction_high": float(ci.high)}
    if fit is not None:
        out["fitted"] = fit.exceedance_probability(limit)
    return out


# --------------------------------------------------------------------------- fatigue
def cycles(stress) -> np.ndarray:
    """Rainflow cycles (ASTM E1049-85) of a stress history [Pa]: rows (range [Pa], mean [Pa],
    count: 0.5 or 1)."""
    import rainflow  # noqa: PLC0415

    rows = [(rng, mean, count) for rng, mean, count, _, _ in rainflow.extract_cycles(
        np.asarray(stress, float))]
    return np.array(rows, float).reshape(-1, 3)


def cycles_to_failure(stress_range, mean, curve: FatigueCurve) -> np.ndarray:
    """N [-] of the S-N curve at ``stress_range`` [Pa] about ``mean`` [Pa]: Basquin with the
    Goodman correction (see :class:`~tetherdyn.scenarios.schema.tether.FatigueCurve`); 0 at or above
    the ultimate mean stress."""
    ds = np.asarray(stress_range, float)
    margin = 1.0 - np.asarray(mean, float) / curve.ultimate
    with np.errstate(divide="ignore"):
        equivalent = np.where(margin > 0.0, ds / np.where(margin > 0.0, margin, 1.0), np.inf)
        return np.where(equivalent > 0.0, curve.cycles_at_reference
                        * (curve.reference_range / equivalent) ** curve.exponent, np.inf)


def range_at_cycles(n, mean, curve: FatigueCurve) -> np.ndarray:
    """The stress range [Pa] about ``mean`` [Pa] that fails in ``n`` cycles: the inverse of
    :func:`cycles_to_failure`."""
    equivalent = curve.reference_range * (curve.cycles_at_reference / np.asarray(n, float)) ** (
        1.0 / curve.exponent)
    return equivalent * max(1.0 - mean / curve.ultimate, 0.0)


@dataclass(frozen=True)
class FatigueResult:
    """Miner damage ``damage`` [-] of a record of ``duration`` [s], the life [s] it implies,
    and the rainflow ``cycles`` (range, mean, count) behind it."""

    damage: float
    duration: float
    cycles: np.ndarray

    @property
    def life_s(self) -> float:
        return self.duration / self.damage if self.damage > 0.0 else math.inf


def fatigue_damage(stress, duration: float, curve: FatigueCurve | None = None) -> FatigueResult:
    """Miner's damage D = sum n_i / N_i of a stress history [Pa] lasting ``duration`` [s]."""
    curve = curve or FatigueCurve()
    c = cycles(stress)
    damage = float(np.sum(c[:, 2] / cycles_to_failure(c[:, 0], c[:, 1], curve))) if c.size else 0.0
    return FatigueResult(damage, float(duration), c)
