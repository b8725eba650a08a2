"""Figures of the VHATB study (see tetherdyn.study): steady stress profiles and strength ratio,
sensitivities, frequency responses, time histories open vs closed loop with the ship's thrust,
tether shapes at true scale beside their deflections, reductions by control.

matplotlib is imported lazily through its object API (Agg canvas), as in tetherdyn.plotting.run, and
every axis goes through :func:`tetherdyn.plotting.run.readable` (no offsets, a floor on the span).
Altitudes in km, deviations in m, stresses in MPa, forces in MN, time in s.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from tetherdyn.plotting.common import (
    blank_figure,
    force_floor,
    plot_open_closed,
    position_floor,
    readable,
    save_figure,
    shade_gusts,
)

MPA = 1e-6
FONT = 11  # pt at the figure's own size; the report shows the figures at about their width
LOOP_STYLE = {"open": ("0.45", "-", 3.0, "open loop (trim thrust held)"),
              "closed": ("tab:blue", "-", 1.4, "closed loop, nominal LQR"),
              "altitude-heavy": ("tab:green", "--", 1.4, "closed loop, altitude-heavy LQR"),
              "cheap-control": ("tab:red", ":", 1.6, "closed loop, cheap-control LQR")}


STUDY_DPI = 150  # the report shows these figures at full width


def _figure(nrows: int, width: float = 10.0, height: float = 3.0):
    return blank_figure(width, height * nrows)


def _save(fig, path: Path) -> Path:
    return save_figure(fig, path, STUDY_DPI)


def _style(loop: str):
    return LOOP_STYLE.get(loop, (None, "-", 1.4, loop))


def _in_style_order(datasets: dict) -> list:
    """``datasets`` items in LOOP_STYLE's order: the wide open-loop line under the closed-loop
    ones (which stay visible where they coincide with it), one legend order in every figure."""
    order = list(LOOP_STYLE)
    return sorted(datasets.items(), key=lambda item: order.index(item[0]) if item[0] in order else len(order))


def plot_stress_profile(profile: dict, required_ratio: float, path: Path,
                        allowables: dict | None = None) -> Path:
    """Steady stress components, with the tensile allowables divided by the required ratio
    (``allowables``: axial_tension, hoop_tension [Pa]; the stress each may carry alone), and the
    Tsai-Hill strength ratio with the required ratio, against altitude."""
    import matplotlib as mpl  # noqa: PLC0415 (matplotlib: the optional plot extra)

    with mpl.rc_context({"font.size": FONT}):
        fig = _figure(1, height=5.5)
        ax, ax2 = fig.subplots(1, 2, sharey=True, gridspec_kw={"width_ratios": [2, 1]})
        z = profile["altitude_m"] / 1e3
        ax.plot(profile["longitudinal_Pa"] * MPA, z, lw=3.0, color="C0",
                label="longitudinal (axial + bending)")
        ax.plot(profile["axial_Pa"] * MPA, z, "--", lw=1.3, color="C1", label="axial T/A")
        ax.plot(profile["hoop_Pa"] * MPA, z, lw=2.0, color="C2", label="hoop (Lame, at the bore)")
        ax.plot(profile["bending_Pa"] * MPA, z, lw=1.3, color="C3", label="bending (outer fibre)")
        for key, colour, what in (("axial_tension", "C0", "axial"), ("hoop_tension", "C2", "hoop")):
            if allowables and key in allowables:
                ax.axvline(allowables[key] * MPA / required_ratio, color=colour, ls=":", lw=1.5,
                           label=f"{what} allowable / {required_ratio:g}")
        ax.set_xlabel("stress [MPa]")
        ax.set_ylabel("altitude [km]")
        ax.legend(loc="upper center", fontsize="small", framealpha=0.9)
        ax.grid(alpha=0.3)
        ratio = profile["strength_ratio"]
        ax2.plot(ratio, z, color="tab:purple", lw=2.0, label="Tsai-Hill strength ratio")
        ax2.axvline(required_ratio, color="k", ls="--", lw=1.2,
                    label=f"required {required_ratio:g} (creep rupture)")
        ax2.set_xlim(0.0, max(1.15 * float(np.max(ratio[np.isfinite(ratio)])), 1.2 * required_ratio))
        ax2.set_xlabel("strength ratio [-]")
        ax2.legend(loc="lower right", fontsize="small")  # clear of the ratio's minimum at the top
        ax2.grid(alpha=0.3)
        for a in (ax, ax2):
            readable(a)
        fig.suptitle("steady state in the design wind: wall stresses and strength along the tether")
        return _save(fig, path)


SENSITIVITY_KEYS = (("balloon_altitude_m", "altitude change [m]", 1.0),
                    ("downwind_offset_m", "downwind offset change [m]", 1.0),
                    ("top_tension_N", "top tension change [kN]", 1e-3),
                    ("max_longitudinal_stress_Pa", "max long. stress change [MPa]", MPA))


def plot_sensitivity(rows_by_parameter: dict, path: Path, nominal: dict | None = None) -> Path:
    """Change of the steady altitude, offset, top tension and max stress from the value at the
    nominal coefficient (``nominal``: {parameter: value}; default the sweep's middle), against
    each swept coefficient."""
    import matplotlib as mpl  # noqa: PLC0415 (matplotlib: the optional plot extra)

    with mpl.rc_context({"font.size": FONT}):
        ncols = len(rows_by_parameter)
        fig = _figure(len(SENSITIVITY_KEYS), width=10.0, height=2.3)
        axes = np.atleast_2d(fig.subplots(len(SENSITIVITY_KEYS), ncols, squeeze=False, sharex="col"))
        for j, (name, rows) in enumerate(rows_by_parameter.items()):
            x = np.array([r["value"] for r in rows])
            ref_value = (nominal or {}).get(name, x[len(x) // 2])
            ref = rows[int(np.argmin(np.abs(x - ref_value)))]
            for i, (k, label, f) in enumerate(SENSITIVITY_KEYS):
                ax = axes[i, j]
                ax.plot(x, [(r[k] - ref[k]) * f for r in rows], "o-")
                ax.axvline(ref["value"], color="k", lw=0.8, ls=":", label="nominal")
                ax.axhline(0.0, color="k", lw=0.5)
                ax.grid(alpha=0.3)
                ax.set_ylabel(label, fontsize="small")
                floor = position_floor_m(ref) if f == 1.0 else 1e-5 * abs(ref[k]) * f
                readable(ax, floor_y=floor)
            axes[0, j].set_title(f"{name} (nominal {ref['value']:g})", fontsize="medium")
            axes[-1, j].set_xlabel(f"{name} [-]")
        fig.suptitle("steady-state sensitivity: change from the nominal design")
        return _save(fig, path)


def position_floor_m(row: dict) -> float:
    """Smallest axis span [m] of a steady length: 1e-6 of the balloon's altitude."""
    return 1e-6 * abs(row["balloon_altitude_m"])


def plot_frequency_responses(fr: dict, path: Path) -> Path:
    """Bode magnitude |G(j omega)| from each wind band to each critical parameter, open loop
    (pale bands) vs closed loop (thin lines over them: :func:`.common.plot_open_closed`), one panel
    per parameter (``fr`` of :func:`tetherdyn.study.linear.linear_section`)."""
    import matplotlib as mpl  # noqa: PLC0415 (matplotlib: the optional plot extra)

    omega = np.asarray(fr["omega_rad_s"])
    period = 2 * np.pi / omega
    with mpl.rc_context({"font.size": FONT}):
        panels = fr["panels"]
        fig = _figure(len(panels), width=10.0, height=2.8)
        axes = fig.subplots(len(panels), 1, sharex=True, squeeze=False)[:, 0]
        for ax, p in zip(axes, panels):
            plot_open_closed(ax, period, [(ch.replace("_", " "), p["open"][k], p["closed"][k])
                                          for k, ch in enumerate(p["channels"])])
            ax.set_ylabel(f"|{p['output'].replace('_', ' ')}| per wind\n[{p['unit']} per m/s]",
                          fontsize="small")
            ax.grid(True, which="both", alpha=0.3)
            ax.legend(fontsize="small", ncol=2, loc="best", framealpha=0.9)  # inside: full-width panels
        axes[-1].set_xlabel("period 2 pi / omega [s]")
        axes[-1].invert_xaxis()
        fig.suptitle("frequency response from wind-band offsets to the critical parameters")
        return _save(fig, path)


def plot_time_histories(datasets: dict, title: str, path: Path, limits: dict | None = None) -> Path:
    """Altitude deviation, max longitudinal stress increase, ship displacement and ship thrust
    per axis (with the thrust limit), one line style per loop, gust window shaded."""
    import matplotlib as mpl  # noqa: PLC0415 (matplotlib: the optional plot extra)

    limits = limits or {}
    with mpl.rc_context({"font.size": FONT}):
        has_thrust = any("thrust" in ds for ds in datasets.values())
        n = 4 if has_thrust else 3
        fig = _figure(n, width=10.0, height=2.1)
        axes = fig.subplots(n, 1, sharex=True)
        first = next(iter(datasets.values()))
        moving = _moving_axes(datasets, position_floor(first))
        for loop, ds in _in_style_order(datasets):
            color, ls, lw, label = _style(loop)
            t = ds["time"].values
            z = ds["balloon_altitude"].values
            s = ds["max_longitudinal_stress"].values
            ship = ds["position"].values[:, 0, :2]
            axes[0].plot(t, z - z[0], color=color, ls=ls, lw=lw, label=label)
            axes[1].plot(t, (s - s[0]) * MPA, color=color, ls=ls, lw=lw, label=label)
            for a in moving:
                style = ls if a == 0 else ":"
                axes[2].plot(t, ship[:, a] - ship[0, a], color=color, ls=style, lw=lw,
                             label=f"{label}, {'xy'[a]}")
                if has_thrust and "thrust" in ds:
                    axes[3].plot(t, ds["thrust"].values[:, a] * 1e-6, color=color, ls=style, lw=lw,
                                 label=f"{label}, {'xy'[a]}")
        axes[0].set_ylabel("balloon altitude\ndeviation [m]")
        axes[1].set_ylabel("max long. stress\nincrease [MPa]")
        axes[2].set_ylabel("ship displacement\n[m]")
        floors = [position_floor(first), force_floor(first["max_longitudinal_stress"].values) * MPA,
                  position_floor(first)]
        if has_thrust:
            axes[3].set_ylabel("ship thrust\n[MN]")
            if limits.get("ship_max_thrust_N"):
                lim = limits["ship_max_thrust_N"] * 1e-6
                for sign in (1, -1):
                    axes[3].axhline(sign * lim, color="k", ls="--", lw=1.0,
                                    label=f"thrust limit +/-{lim:g} MN" if sign > 0 else None)
            floors.append(1e-3)
        still = [a for a in (0, 1) if a not in moving]
        if still:  # an axis the ship never moves or pushes along (an in-plane case's y)
            axes[2].set_title(f"{'/'.join('xy'[a] for a in still)}: no ship motion or thrust change "
                              "(not drawn)", fontsize="small")
        axes[-1].set_xlabel("time [s]")
        for ax, floor in zip(axes, floors):
            shade_gusts(ax, first)
            ax.grid(alpha=0.3)
            ax.legend(fontsize="small", loc="center left", bbox_to_anchor=(1.01, 0.5))
            readable(ax, floor_y=floor)
        fig.suptitle(title)
        return _save(fig, path)


def _moving_axes(datasets: dict, floor: float) -> list[int]:
    """The horizontal axes (0: x, 1: y) along which the ship moves by more than ``floor`` [m]
    or its thrust changes by more than 1 kN in any of ``datasets``."""
    out = []
    for a in (0, 1):
        for ds in datasets.values():
            r = ds["position"].values[:, 0, a]
            f = ds["thrust"].values[:, a] if "thrust" in ds else np.zeros(1)
            if np.ptp(r) > floor or np.ptp(f) > 1e3:
                out.append(a)
                break
    return out


def plot_shapes(ds, title: str, path: Path, count: int = 5) -> Path:
    """Tether shape snapshots: the x-z plane at true scale (equal axes, km), and the x and y
    deflections from t = 0 [m] against altitude (not exaggerated: in metres)."""
    import matplotlib as mpl  # noqa: PLC0415 (matplotlib: the optional plot extra)

    r = ds["position"].values
    t = ds["time"].values
    z = ds["balloon_altitude"].values
    peak = int(np.argmax(np.abs(z - z[0])))
    idx = np.unique(np.r_[np.linspace(0, len(t) - 1, count).round().astype(int), peak])
    with mpl.rc_context({"font.size": FONT}):
        fig = _figure(1, width=10.0, height=5.5)
        axz, adx, ady = fig.subplots(1, 3, sharey=True, gridspec_kw={"width_ratios": [1, 2, 2]})
        colours = mpl.colormaps["viridis"](np.linspace(0.0, 0.9, len(idx)))
        for i, c in zip(idx, colours):
            label = f"t = {t[i]:.0f} s" + (" (peak)" if i == peak else "")
            zz = r[i, :, 2] / 1e3
            axz.plot(r[i, :, 0] / 1e3, zz, color=c, label=label)
            adx.plot(r[i, :, 0] - r[0, :, 0], zz, color=c, label=label)
            ady.plot(r[i, :, 1] - r[0, :, 1], zz, color=c, label=label)
        axz.set_aspect("equal", adjustable="datalim")
        axz.set_xlabel("x downwind [km]\n(true scale)")
        axz.set_ylabel("altitude z [km]")
        adx.set_xlabel("x deflection from t = 0 [m]")
        ady.set_xlabel("y deflection from t = 0 [m]")
        floor = position_floor(ds)
        for ax in (axz, adx, ady):
            ax.grid(alpha=0.3)
        readable(axz)
        readable(adx, floor_x=floor)
        readable(ady, floor_x=floor)
        for ax, k in ((adx, 0), (ady, 1)):
            largest = float(np.max(np.abs(r[:, :, k] - r[0, :, k])))
            if largest < floor:  # an in-plane case: say so rather than leave an empty panel
                ax.text(0.5, 0.5, f"no {'xy'[k]} deflection\n(largest {largest:.1g} m,\nbelow the "
                                  f"{floor:.1g} m tolerance)", transform=ax.transAxes,
                        ha="center", va="center", color="0.3", bbox={"fc": "white", "ec": "none"})
        ady.legend(fontsize="small", loc="center left", bbox_to_anchor=(1.01, 0.5))
        fig.suptitle(title)
        return _save(fig, path)


def plot_reductions(rows: list[dict], thesis: dict, path: Path) -> Path:
    """Bar chart of the control reductions [%] of both critical parameters, per run, with the
    thesis's values (``thesis``: {plane: percent}) as lines."""
    import matplotlib as mpl  # noqa: PLC0415 (matplotlib: the optional plot extra)

    with mpl.rc_context({"font.size": FONT}):
        fig = _figure(1, width=10.0, height=4.5)
        ax = fig.subplots()
        labels = [r["label"] for r in rows]
        x = np.arange(len(rows))
        ax.bar(x - 0.2, [r["altitude_reduction_pct"] for r in rows], 0.4, label="altitude deviation")
        ax.bar(x + 0.2, [r["stress_reduction_pct"] for r in rows], 0.4, label="stress increase")
        for (plane, value), colour in zip(thesis.items(), ("tab:blue", "tab:orange")):
            ax.axhline(value, color=colour, ls="--", lw=1.2, label=f"thesis {plane} ~{value:g} %")
        ax.set_xticks(x, labels, rotation=60, ha="right", fontsize="small")
        ax.set_ylabel("reduction by control [%]")
        ax.legend(fontsize="small", loc="center left", bbox_to_anchor=(1.01, 0.5))
        ax.grid(alpha=0.3, axis="y")
        readable(ax)
        return _save(fig, path)
