"""Figure of a ship base's effort in a run: displacement, speed and thrust per horizontal axis,
against the ship's limits (from the run's stored scenario; the schema's defaults otherwise).

Same conventions as :mod:`tetherdyn.plotting.run` (Agg canvas, no offsets, gust windows shaded).
"""
from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np

from tetherdyn.plotting.common import new_figure, position_floor, readable, save_figure, shade_gusts
from tetherdyn.scenarios.schema.ends import Ship


def ship_limits(ds):
    """The run's :class:`~tetherdyn.scenarios.schema.ends.Ship` (limits), from its stored TOML."""
    try:
        data = tomllib.loads(ds.attrs.get("scenario_toml", ""))
    except tomllib.TOMLDecodeError:
        data = {}
    return Ship(**data.get("base", {}).get("ship", {}))


def plot_ship(ds, path: Path, name: str = "") -> Path:
    """ship.png: displacement from t = 0 [m], speed [m/s] and thrust [MN] per axis (x, y),
    with the speed and thrust limits as dashed lines."""
    ship = ship_limits(ds)
    t = ds["time"].values
    r = ds["position"].values[:, 0, :2]
    v = ds["velocity"].values[:, 0, :2]
    f = ds["thrust"].values[:, :2]
    fig, (ax_r, ax_v, ax_f) = new_figure(3, name, "ship (base node): displacement, speed, thrust",
                                      height=7.5)
    ax_r.set_ylabel("displacement\nfrom t = 0 [m]")
    ax_v.set_ylabel("speed [m/s]")
    ax_f.set_ylabel("thrust [MN]")
    for a, (axis, style) in enumerate((("x", "-"), ("y", "--"))):
        ax_r.plot(t, r[:, a] - r[0, a], style, label=axis)
        ax_v.plot(t, v[:, a], style, label=axis)
        ax_f.plot(t, f[:, a] * 1e-6, style, label=axis)
    for ax, limit, what in ((ax_v, ship.max_speed, "speed limit"),
                            (ax_f, ship.max_thrust * 1e-6, "thrust limit")):
        unit = ax.get_ylabel().rsplit("[", 1)[-1].rstrip("]")
        for sign in (1, -1):
            ax.axhline(sign * limit, color="k", ls=":", lw=1.0,
                       label=f"{what} +/-{limit:g} {unit}" if sign > 0 else None)
    for ax in (ax_r, ax_v, ax_f):
        shade_gusts(ax, ds)
        ax.legend(fontsize="small", loc="center left", bbox_to_anchor=(1.01, 0.5))
    readable(ax_r, floor_y=position_floor(ds))
    readable(ax_v, floor_y=1e-3 * ship.max_speed)
    readable(ax_f, floor_y=1e-3 * ship.max_thrust * 1e-6)
    saturated = np.any(np.abs(f) >= (1 - 1e-6) * ship.max_thrust, axis=1)
    if saturated.any():
        ax_f.set_title(f"thrust at its limit in {100 * saturated.mean():.0f} % of the samples",
                       fontsize="small")
    return save_figure(fig, path)
