"""Shared pieces of every figure: a Figure on an Agg canvas (object API, no pyplot state),
unit scaling (m or km above 5 km, N or kN above 10 kN), readable axes (no offset notation, no
span below the integration's resolution), gust shading and saving."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr

KM_ABOVE = 5e3  # m
KN_ABOVE = 1e4  # N
DYNAMIC_RANGE = 1e-4  # smallest |G| drawn in a frequency response, relative to its panel's peak
# open vs closed loop on one axes: each open-loop curve a pale band, one channel's narrower than the
# one before, each closed-loop curve a thin line over all bands, so curves that coincide (a channel
# the controller does not act on, two channels with one response) all stay visible
CLOSED_WIDTH = 1.3  # pt
BAND_STEP = 1.6  # pt: each band this much wider than the next (0.8 pt shows either side)
CLOSED_STYLES = ("-", "--", ":")


def unit_scale(values: np.ndarray, unit: str, kilo_above: float) -> tuple[float, str]:
    """(factor, unit label): kilo-units when the largest finite |value| exceeds ``kilo_above``."""
    finite = np.abs(values[np.isfinite(values)])
    if finite.size and finite.max() > kilo_above:
        return 1e-3, f"k{unit}"
    return 1.0, unit


def blank_figure(width: float, height: float):
    """An empty Figure of ``width`` x ``height`` inches on an Agg canvas (constrained layout)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: PLC0415 (matplotlib on use)
    from matplotlib.figure import Figure  # noqa: PLC0415

    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def new_figure(nrows: int, name: str, what: str, xlabel: str = "time [s]", height: float = 4.0,
               ncols: bool = False):
    """A Figure on an Agg canvas: ``nrows`` gridded axes sharing x (side by side sharing y
    when ``ncols``), titled "name: what"."""
    fig = blank_figure(8.0, height)
    if ncols:
        axes = fig.subplots(1, nrows, sharey=True, squeeze=False)[0]
    else:
        axes = fig.subplots(nrows, 1, sharex=True, squeeze=False)[:, 0]
        axes[-1].set_xlabel(xlabel)
    for ax in axes:
        ax.grid(True, alpha=0.3)
    fig.suptitle(f"{name}: {what}" if name else what)
    return fig, axes


def format_quantity(value: float, unit: str) -> str:
    """A value with an SI prefix for a label: 19999.8 m -> '20.00 km', 1.16e7 N -> '11.61 MN'."""
    for factor, prefix in ((1e9, "G"), (1e6, "M"), (1e3, "k")):
        if abs(value) >= factor:
            return f"{value / factor:.4g} {prefix}{unit}"
    return f"{value:.4g} {unit}"


def position_floor(ds: xr.Dataset) -> float:
    """Smallest axis span [m] for positions: the integrator's default position tolerance,
    1e-6 of the tether's extent (Simulation.atol_position) - anything smaller is noise."""
    r = ds["position"].values[0]
    return max(1e-6 * float(np.linalg.norm(r[-1] - r[0])), 1e-9)


def force_floor(values: np.ndarray) -> float:
    """Smallest axis span for a force or stress: 1e-5 of its level (ten times the default
    relative tolerance, 1e-6) - changes below it are integration noise."""
    return max(1e-5 * float(np.max(np.abs(values))), 1e-12)


def readable(ax, floor_x: float | None = None, floor_y: float | None = None) -> None:
    """Plain tick labels (no offset, no scientific multiplier) and, where the data span less
    than ``floor``, an axis span of ``floor`` centred on them (noise is not magnified)."""
    for axis, floor, lim, setter in ((ax.xaxis, floor_x, ax.get_xlim, ax.set_xlim),
                                     (ax.yaxis, floor_y, ax.get_ylim, ax.set_ylim)):
        if axis.get_scale() != "linear":
            continue
        fmt = axis.get_major_formatter()
        if hasattr(fmt, "set_useOffset"):
            fmt.set_useOffset(False)
            fmt.set_scientific(False)
        if floor is not None:
            lo, hi = lim()
            if hi - lo < floor:
                mid = 0.5 * (lo + hi)
                setter(mid - 0.5 * floor, mid + 0.5 * floor)


def _gusts(ds: xr.Dataset) -> list[dict]:
    """The gust tables of the run's scenario (from its stored TOML)."""
    import tomllib  # noqa: PLC0415 (only figures with gusts read the TOML)

    try:
        return tomllib.loads(ds.attrs.get("scenario_toml", "")).get("environment", {}).get("gusts", [])
    except tomllib.TOMLDecodeError:
        return []


def gust_windows(ds: xr.Dataset) -> list[tuple[float, float]]:
    """(start, end) [s] of each gust of the run's scenario (from its stored TOML)."""
    return [(float(g["start"]), float(g["start"]) + float(g["duration"])) for g in _gusts(ds)
            if "start" in g and "duration" in g]


def shade_gusts(ax, ds: xr.Dataset) -> None:
    """Shade the gust windows on a time axis (the step's rise for a step)."""
    gusts = _gusts(ds)
    step = bool(gusts) and all(g.get("shape") == "step" for g in gusts)
    label = "step rise (then held)" if step else "gust window"
    for k, (a, b) in enumerate(gust_windows(ds)):
        ax.axvspan(a, b, color="0.85", alpha=0.6, lw=0, zorder=0, label=label if k == 0 else None)


def plot_series(ax, ds: xr.Dataset, lines: list[tuple[np.ndarray, str | None]], ylabel: str) -> None:
    """Plot time series against ``ds.time`` [s], gust windows shaded; a legend when the
    lines are labelled."""
    t = ds["time"].values
    marker = "." if t.size == 1 else None
    shade_gusts(ax, ds)
    for values, label in lines:
        ax.plot(t, values, marker=marker, label=label)
    ax.set_ylabel(ylabel)
    if any(label for _, label in lines):
        ax.legend(fontsize="small")


def plot_open_closed(ax, x: np.ndarray, curves: list[tuple[str, np.ndarray, np.ndarray]]) -> None:
    """Log-log |G| of each ``(label, open, closed)`` against ``x``, one colour per channel, in the
    band/line styles above; magnitudes below DYNAMIC_RANGE of the axes' peak (round-off, roll-off
    nobody designs for) are left out."""
    peak = max(float(np.max(g)) for _, g_open, g_closed in curves for g in (g_open, g_closed))
    n = len(curves)
    for loop, i in (("open", 1), ("closed", 2)):  # all open first: a two-column legend, open | closed
        for k, curve in enumerate(curves):
            g = np.asarray(curve[i], float)
            style = ({"lw": CLOSED_WIDTH + BAND_STEP * (n - k), "alpha": 0.4, "zorder": 2,
                      "solid_capstyle": "butt"} if loop == "open" else
                     {"lw": CLOSED_WIDTH, "ls": CLOSED_STYLES[k % len(CLOSED_STYLES)], "zorder": 3})
            ax.loglog(x, np.where(g >= DYNAMIC_RANGE * peak, g, np.nan), color=f"C{k}",
                      label=f"{curve[0]}, {loop} loop", **style)


def save_figure(fig, path: Path, dpi: int = 120) -> Path:
    """Write ``fig`` to ``path`` (folders made as needed) at ``dpi``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi)
    return path
