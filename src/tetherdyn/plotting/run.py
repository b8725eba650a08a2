"""Standard figures of a run, drawn from its results dataset (see tetherdyn.io.results).

matplotlib is imported lazily, inside the functions, and only through its object API
(``Figure`` on an Agg canvas): no pyplot state, no global backend switch, no windows.
Lengths are drawn in m, or in km when the largest |coordinate| shown exceeds 5 km;
forces in N, or kN above 10 kN; stresses in MPa; time in s. Responses are drawn as changes
from t = 0 (a 20 kN change on 11 MN of tension must be visible), tick labels never carry an
offset, and an axis never spans less than the integration's resolution (:func:`readable`).
Shapes are drawn at true scale (equal axes) beside their deflection in metres.
"""
from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import xarray as xr

from tetherdyn.errors import ScenarioError
from tetherdyn.io.results import read_dataset
from tetherdyn.plotting.common import (
    KM_ABOVE,
    KN_ABOVE,
    force_floor,
    format_quantity,
    new_figure,
    plot_series,
    position_floor,
    readable,
    save_figure,
    shade_gusts,
    unit_scale,
)

DEFAULT_SHAPE_COUNT = 6
_MARK_NODES_UP_TO = 50  # shapes with more nodes are drawn as plain lines


def plot_run(source, outdir, times: Sequence[float] | None = None,
             animate: bool | str | Path | None = None) -> list[Path]:
    """Write the standard PNGs of a run into ``outdir``; returns the files written.

    ``source`` is a results Dataset or the path of a results file. ``times`` [s] picks
    the tether shapes drawn (the nearest stored sample to each); by default about
    six evenly spaced samples including the first and the last. Files: shape_xz.png,
    shape_yz.png (shape at true scale and the deflection from t = 0 in m),
    balloon_position.png (deviation from t = 0), tension.png, max_stress.png (changes from
    t = 0) and, for a ship base, ship.png (displacement, speed and thrust against the limits).
    ``animate``: also an animation (:mod:`tetherdyn.plotting.animation`), to that file, or to
    ``outdir/animation.gif`` when True.
    """
    movie = None
    if animate:
        from tetherdyn.plotting.animation import animation_path  # noqa: PLC0415 (animation imports this module)

        try:  # a bad file name is an input error, found before drawing anything
            movie = animation_path(Path(outdir) / "animation.gif" if animate is True else animate)
        except ValueError as exc:
            raise ScenarioError(str(exc)) from None
    ds = source if isinstance(source, xr.Dataset) else read_result(source)
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    shape_idx = select_time_indices(ds["time"].values, times)
    name = ds.attrs.get("scenario_name", "")
    files = [
        _plot_shape(ds, shape_idx, "x", outdir / "shape_xz.png", name),
        _plot_shape(ds, shape_idx, "y", outdir / "shape_yz.png", name),
        _plot_top_node(ds, outdir / "balloon_position.png", name),
        _plot_tension(ds, outdir / "tension.png", name),
        _plot_max_stress(ds, outdir / "max_stress.png", name),
    ]
    if "thrust" in ds:
        from tetherdyn.plotting.ship import plot_ship  # noqa: PLC0415 (ship imports this module)

        files.append(plot_ship(ds, outdir / "ship.png", name))
    if movie is not None:
        from tetherdyn.plotting.animation import animate_run  # noqa: PLC0415 (animation imports this module)

        files.append(animate_run(ds, movie))
    return files


RESULT_VARIABLES = {  # what the figures read: name -> dimensions
    "time": ("time",), "position": ("time", "node", "xyz"), "top_tension": ("time",),
    "base_tension": ("time",), "max_axial_stress": ("time",), "max_longitudinal_stress": ("time",),
}


def read_result(path) -> xr.Dataset:
    """A run's results file, checked to hold what the figures need; ScenarioError naming the
    file and the problem (never its contents) for a corrupt or foreign file."""
    try:
        ds = read_dataset(path)
    except FileNotFoundError:
        raise ScenarioError(f"result file {str(path)!r} not found") from None
    except Exception:  # noqa: BLE001 (any reader failure means: not a usable netCDF file)
        raise ScenarioError(f"result file {str(path)!r} is not a readable netCDF file") from None
    for name, dims in RESULT_VARIABLES.items():
        if name not in ds.variables or ds[name].dims != dims:
            raise ScenarioError(f"result file {str(path)!r} has no variable {name!r} over {dims} "
                                "(not a result of `tetherdyn run`)")
    if ds.sizes["time"] == 0 or ds.sizes.get("xyz") != 3 or ds.sizes["node"] == 0:
        raise ScenarioError(f"result file {str(path)!r} holds no samples")
    try:
        xyz = [str(c) for c in ds["xyz"].values]
        time = np.asarray(ds["time"].values, dtype=float)
    except Exception:  # noqa: BLE001 (text where numbers belong)
        raise ScenarioError(f"result file {str(path)!r}: its time or xyz coordinate is unreadable") from None
    if xyz != ["x", "y", "z"] or not np.all(np.isfinite(time)):
        raise ScenarioError(f"result file {str(path)!r}: its time or xyz coordinate is unreadable")
    return ds


def select_time_indices(time: np.ndarray, times: Sequence[float] | None = None) -> np.ndarray:
    """Sorted unique indices into ``time`` [s] of the samples nearest to ``times`` [s].

    With ``times=None``: about DEFAULT_SHAPE_COUNT evenly spaced indices including the
    first and last. Raises ValueError for a requested time outside the stored span.
    """
    time = np.asarray(time, dtype=float)
    if times is None:
        count = min(DEFAULT_SHAPE_COUNT, time.size)
        return np.unique(np.round(np.linspace(0, time.size - 1, count)).astype(int))
    wanted = np.atleast_1d(np.asarray(times, dtype=float))
    if wanted.size == 0:
        raise ValueError("times must name at least one time")
    if not np.all(np.isfinite(wanted)):
        raise ValueError(f"times {wanted.tolist()} s: every time must be a finite number")
    tol = 1e-9 * max(1.0, float(np.abs(time).max()))
    outside = wanted[(wanted < time[0] - tol) | (wanted > time[-1] + tol)]
    if outside.size:
        raise ValueError(
            f"times {outside.tolist()} s lie outside the run ({time[0]:g} .. {time[-1]:g} s)"
        )
    return np.unique(np.abs(time[None, :] - wanted[:, None]).argmin(axis=1))


# --------------------------------------------------------------------------- figures
def _plot_shape(ds: xr.Dataset, idx: np.ndarray, horizontal: str, path: Path, name: str) -> Path:
    """Tether shape in the ``horizontal``-z plane at true scale (equal axes), and the
    deflection along ``horizontal`` from t = 0 [m] against altitude, at samples ``idx``."""
    import matplotlib as mpl  # noqa: PLC0415 (matplotlib: the optional plot extra)

    pos = ds["position"].isel(time=idx)
    h, z = pos.sel(xyz=horizontal).values, pos.sel(xyz="z").values
    h0 = ds["position"].isel(time=0).sel(xyz=horizontal).values
    factor, unit = unit_scale(np.concatenate([h.ravel(), z.ravel()]), "m", KM_ABOVE)
    fig, (ax, ad) = new_figure(2, name, f"tether shape, {horizontal}-z plane", height=5.5,
                            ncols=True)
    colours = mpl.colormaps["viridis"](np.linspace(0.0, 0.9, len(idx)))
    marker = "." if ds.sizes["node"] <= _MARK_NODES_UP_TO else None
    for k, (t, colour) in enumerate(zip(ds["time"].values[idx], colours)):
        ax.plot(h[k] * factor, z[k] * factor, marker=marker, color=colour, label=f"{t:g} s")
        ad.plot(h[k] - h0, z[k] * factor, marker=marker, color=colour)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel(f"{horizontal} [{unit}] (true scale)")
    ax.set_ylabel(f"z [{unit}]")
    ad.set_xlabel(f"{horizontal} deflection from t = 0 [m]")
    ad.set_ylabel(f"z [{unit}]")
    readable(ax)
    readable(ad, floor_x=position_floor(ds))
    largest = float(np.max(np.abs(h - h0)))
    if largest < position_floor(ds):  # e.g. the cross-wind plane of an in-plane run
        ad.text(0.5, 0.5, f"no {horizontal} deflection: |largest| {largest:.2g} m is below\n"
                f"the integration's resolution ({position_floor(ds):.2g} m)", transform=ad.transAxes,
                ha="center", va="center", fontsize="small", bbox={"fc": "white", "ec": "0.6"})
    ax.legend(title="time", fontsize="small")
    return save_figure(fig, path)


def _plot_top_node(ds: xr.Dataset, path: Path, name: str) -> Path:
    """Deviation of the top node (where the balloon attaches) from t = 0, per axis [m]."""
    top = ds["position"].isel(node=-1)
    fig, axes = new_figure(3, name, "balloon position (top node): deviation from t = 0", height=7.0)
    for ax, comp in zip(axes, ("x", "y", "z")):
        values = top.sel(xyz=comp).values
        level = "" if abs(values[0]) < position_floor(ds) else f" - {format_quantity(values[0], 'm')}"
        plot_series(ax, ds, [(values - values[0], None)], f"{comp}{level} [m]")
        readable(ax, floor_y=position_floor(ds))
    return save_figure(fig, path)


def _plot_tension(ds: xr.Dataset, path: Path, name: str) -> Path:
    """Change of the tension at the top (element N) and at the base (element 1) from t = 0,
    one panel each (their levels differ by far more than their changes)."""
    fig, axes = new_figure(2, name, "tether tension: change from t = 0", height=5.5)
    for ax, key, what in zip(axes, ("top_tension", "base_tension"), ("top (element N)", "base (element 1)")):
        v = ds[key].values
        factor, unit = unit_scale(v - v[0], "N", KN_ABOVE)
        plot_series(ax, ds, [((v - v[0]) * factor, None)],
                f"{what}\n- {format_quantity(v[0], 'N')} [{unit}]")
        readable(ax, floor_y=force_floor(v) * factor)
    return save_figure(fig, path)


def _plot_max_stress(ds: xr.Dataset, path: Path, name: str) -> Path:
    """Change from t = 0 of the maximum longitudinal (axial + bending) and maximum axial
    stress over the tether [MPa]; the bending share is their difference."""
    fig, (ax,) = new_figure(1, name, "maximum tether stress: change from t = 0")
    sl, sa = ds["max_longitudinal_stress"].values, ds["max_axial_stress"].values
    t = ds["time"].values
    ax.plot(t, (sl - sl[0]) * 1e-6, lw=2.5, color="C0",
            label=f"longitudinal (axial + bending), {sl[0] * 1e-6:.4g} MPa at t = 0")
    ax.plot(t, (sa - sa[0]) * 1e-6, "--", lw=1.2, color="C1",
            label=f"axial T/A, {sa[0] * 1e-6:.4g} MPa at t = 0")
    ax.set_ylabel("stress change [MPa]")
    ax.legend(fontsize="small")
    shade_gusts(ax, ds)
    readable(ax, floor_y=force_floor(sl) * 1e-6)
    return save_figure(fig, path)
