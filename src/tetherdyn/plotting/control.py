"""Figures of an LQR design: disturbance frequency responses, poles, trade-off.

Same conventions as :mod:`tetherdyn.plotting.run` (Figure on an Agg canvas, no pyplot state, no
offsets); each function writes PNG files into ``outdir`` and returns their paths.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from tetherdyn.plotting.common import blank_figure, plot_open_closed, readable, save_figure

OMEGA = np.logspace(-4.0, 1.0, 600)  # rad/s
# (output, unit, scale, wind channels): out-of-plane winds drive the lean, in-plane the rest
PANELS = [
    ("balloon_altitude", "m", 1.0, ["wind_x_full", "wind_x_jet", "wind_x_top"]),
    ("max_stress", "MPa", 1e-6, ["wind_x_full", "wind_x_jet", "wind_x_top"]),
    ("lean_y", "m", 1.0, ["wind_y_full", "wind_y_jet", "wind_y_top"]),
]


def plot_frequency_responses(lm, design, outdir, omega: np.ndarray = OMEGA) -> list[Path]:
    """|G(j omega)| from the wind-band offsets to the critical outputs, open vs closed loop
    (:func:`.common.plot_open_closed`)."""
    from tetherdyn.control.margins import frequency_response  # noqa: PLC0415 (tetherdyn.control needs the optional control extra)
    from tetherdyn.control.performance import disturbance_system  # noqa: PLC0415 (tetherdyn.control needs the optional control extra)

    outdir = Path(outdir)
    fig = blank_figure(7.5, 9.0)
    axes = fig.subplots(len(PANELS), 1, sharex=True)
    zero = np.zeros_like(design.K)
    for ax, (output, unit, scale, channels) in zip(axes, PANELS):
        g_open, g_closed = (np.abs(frequency_response(disturbance_system(lm, K, channels, [output]), omega))
                            [:, 0, :] * scale for K in (zero, design.K))
        plot_open_closed(ax, omega, [(channel.replace("_", " "), g_open[:, k], g_closed[:, k])
                                     for k, channel in enumerate(channels)])
        ax.set_ylabel(f"|{output.replace('_', ' ')}| per wind\n[{unit} per m/s]")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize="x-small", ncol=2)
    axes[-1].set_xlabel("frequency [rad/s]")
    fig.suptitle(f"{design.scenario_name}: wind-band offset to critical outputs")
    return [save_figure(fig, outdir / "frequency_response.png")]


def plot_poles(design, outdir, radius: float = 1.0) -> list[Path]:
    """Open- and closed-loop poles within |s| < ``radius`` [1/s] (the slow, controlled ones)."""
    outdir = Path(outdir)
    fig = blank_figure(7.0, 5.0)
    ax = fig.subplots()
    for poles, marker, label in ((design.open_loop_poles, "x", "open loop"),
                                 (design.poles, "o", "closed loop")):
        near = poles[np.abs(poles) < radius]
        ax.plot(near.real, near.imag, marker, mfc="none", label=label)
    ax.axvline(0.0, color="k", lw=0.5)
    ax.set_xlabel("real part [1/s]")
    ax.set_ylabel("imaginary part [rad/s]")
    ax.set_title(f"{design.scenario_name}: poles with |s| < {radius:g} 1/s\n"
                 f"(closed-loop max real part {design.max_real_pole:.3g} 1/s)", fontsize="medium")
    ax.grid(True, alpha=0.3)
    ax.legend()
    readable(ax)
    return [save_figure(fig, outdir / "poles.png")]


def plot_tradeoff(rows: list[dict], outdir, max_thrust: float) -> list[Path]:
    """Reductions of the critical parameters (linear) against the ship's peak thrust change,
    one line per swept weight, annotated with the simultaneous disk margin."""
    outdir = Path(outdir)
    fig = blank_figure(11.0, 4.5)
    axes = fig.subplots(1, 2)
    series = [("in-plane", "in-plane_altitude_reduction_pct", "altitude"),
              ("in-plane", "in-plane_stress_reduction_pct", "stress"),
              ("out-of-plane", "out-of-plane_lean_reduction_pct", "lean")]
    for ax, case in zip(axes, ("in-plane", "out-of-plane")):
        for weight in dict.fromkeys(r["weight"] for r in rows):
            sel = [r for r in rows if r["weight"] == weight]
            du = np.array([r[f"{case}_thrust_change_N"] for r in sel]) / 1e6
            for c, key, what in series:
                if c == case:
                    ax.plot(du, [r[key] for r in sel], "o-", label=f"{what}, sweep of {weight}")
            for r, x in zip(sel, du):
                ax.annotate(f"{r['value']:g}", (x, r[series[0 if case == 'in-plane' else 2][1]]),
                            fontsize="x-small", textcoords="offset points", xytext=(3, 3))
        ax.axvline(max_thrust / 1e6, color="k", ls="--", lw=0.8, label="max thrust")
        ax.set_xlabel("peak thrust change [MN] (linear, unsaturated)")
        ax.set_ylabel("reduction [%]")
        ax.set_title(f"{case} gust")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize="x-small")
        readable(ax)
    return [save_figure(fig, outdir / "tradeoff.png")]
