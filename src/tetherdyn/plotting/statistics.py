"""Figures of the turbulence statistics (:mod:`tetherdyn.analysis.statistics`): distributions of
per-run peaks with their extreme-value fit, return values, exceedance curves against a limit,
and the rainflow spectrum of the wall stress against its S-N curve.

Built on the helpers of :mod:`tetherdyn.plotting.run` (Agg canvas, plain tick labels, units in
every label).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy import stats

from tetherdyn.analysis.statistics import FIT_DISTRIBUTIONS, FIT_NAMES, range_at_cycles
from tetherdyn.plotting.common import new_figure, readable, save_figure

COLOURS = {"open": "0.35", "closed": "tab:blue"}
MIN_PROBABILITY = 1e-4  # fitted exceedance curves are drawn down to this probability
SN_CYCLES = 1e12  # the S-N curve is drawn up to this many cycles


def _dist(fit):
    return getattr(stats, FIT_DISTRIBUTIONS[fit.distribution])(*fit.params)


def plot_extremes(samples: dict, fits: dict, label: str, unit: str, factor: float,
                  path: Path, name: str = "") -> Path:
    """Left: histogram of the per-run peaks of each loop (``samples[loop]`` in SI, shown times
    ``factor`` in ``unit``) with the fitted density; right: return value against return period
    [runs], fitted with its confidence band, and the peaks at their Weibull plotting positions."""
    fig, axes = new_figure(2, name, f"per-run peak {label}", ncols=True, height=4.2)
    dens, ret = axes
    shown = []  # values drawn as lines or points: the y axis spans these, not the whole band
    for loop, x in samples.items():
        x = np.sort(np.asarray(x, float))
        colour = COLOURS.get(loop, None)
        fit = fits.get(loop)
        dens.hist(x * factor, bins=max(5, int(np.sqrt(x.size))), orientation="horizontal",
                  density=True, alpha=0.4, color=colour, label=f"{loop} loop, {x.size} runs")
        periods = (x.size + 1) / np.arange(x.size, 0, -1)  # Weibull: 1 / (1 - i/(n+1))
        ret.plot(periods, x * factor, "o", ms=4, color=colour, label=f"{loop} loop runs")
        shown.append(x * factor)
        if fit is not None:
            grid = np.linspace(x[0] - 0.1 * np.ptp(x), x[-1] + 0.3 * np.ptp(x), 200)
            shown += [grid * factor, fit.levels * factor]
            dens.plot(_dist(fit).pdf(grid) / factor, grid * factor, color=colour,
                      label=f"{loop} loop {FIT_NAMES[fit.distribution]} fit")
            ret.plot(fit.periods, fit.levels * factor, "-", color=colour,
                     label=f"{loop} loop fit, {100 * fit.alpha:.0f} % interval")
            ret.fill_between(fit.periods, fit.lower * factor, fit.upper * factor, color=colour,
                             alpha=0.15, lw=0)
    dens.set_xlabel(f"probability density [1/{unit}]")
    dens.set_ylabel(f"{label} [{unit}]")
    ret.set_xscale("log")
    ret.set_xlabel("return period [runs]")
    values = np.concatenate(shown)
    lo, hi = float(np.min(values)), float(np.max(values[np.isfinite(values)]))
    ret.set_ylim(lo - 0.05 * (hi - lo), hi + 0.15 * (hi - lo))  # a wide band runs off the top
    dens.legend(fontsize="small")
    ret.legend(fontsize="small", loc="upper left")
    for ax in axes:
        readable(ax)
    return save_figure(fig, path)


def plot_exceedance(samples: dict, fits: dict, limit: float, label: str, unit: str,
                    factor: float, path: Path, name: str = "") -> Path:
    """Probability that a run's peak exceeds x, counted and fitted, per loop, with the limit."""
    fig, (ax,) = new_figure(1, name, f"exceedance of the {label} limit", xlabel=f"{label} [{unit}]",
                         height=3.8)
    hi = limit
    for loop, x in samples.items():
        x = np.sort(np.asarray(x, float))
        colour = COLOURS.get(loop, None)
        p = 1.0 - np.arange(1, x.size + 1) / (x.size + 1)
        ax.step(x * factor, p, where="post", color=colour, label=f"{loop} loop, counted")
        hi = max(hi, float(x[-1]))
        fit = fits.get(loop)
        if fit is not None:
            grid = np.linspace(0.0 if x[0] >= 0 else x[0], 1.3 * max(hi, limit), 200)
            sf = _dist(fit).sf(grid)
            ax.plot(grid * factor, np.where(sf >= MIN_PROBABILITY, sf, np.nan), "--", color=colour,
                    label=f"{loop} loop, {FIT_NAMES[fit.distribution]} fit")
    ax.axvline(limit * factor, color="tab:red", lw=1.2, label=f"limit {limit * factor:g} {unit}")
    ax.set_yscale("log")
    ax.set_ylabel("P(peak > x) [-]")
    ax.legend(fontsize="small")
    readable(ax)
    return save_figure(fig, path)


def plot_fatigue(results: dict, curve, path: Path, name: str = "") -> Path:
    """The rainflow spectrum of each loop's stress history (number of cycles whose range is at
    least the ordinate) beside the wall's S-N curve at the cycles' mean stress: the engineer's
    picture of how far the counted cycles sit from failure."""
    fig, (ax,) = new_figure(1, name, "rainflow spectrum of the wall stress against its S-N curve",
                         xlabel="cycles [-]", height=4.0)
    means = []
    for loop, res in results.items():
        c = res.cycles
        if not c.size:
            continue
        order = np.argsort(c[:, 0])[::-1]
        ranges, counts = c[order, 0] * 1e-6, np.cumsum(c[order, 2])
        ax.step(counts, ranges, where="post", color=COLOURS.get(loop, None),
                label=f"{loop} loop, Miner damage {res.damage:.3g}")
        means.append(float(np.average(c[:, 1], weights=c[:, 2])))
    mean = float(np.mean(means)) if means else 0.0
    life = np.geomspace(1.0, SN_CYCLES, 100)
    ax.plot(life, range_at_cycles(life, mean, curve) * 1e-6, color="k",
            label=f"S-N curve at mean {mean * 1e-6:.0f} MPa")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_ylabel("stress range [MPa]")
    ax.legend(fontsize="small")
    return save_figure(fig, path)
