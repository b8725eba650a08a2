"""Figures of steady states and mode shapes (matplotlib imported lazily, Agg canvas only).

Same conventions as :mod:`tetherdyn.plotting.run`: lengths in km above 5 km, forces in kN
above 10 kN, stresses in MPa.
"""
from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from tetherdyn.plotting.common import KM_ABOVE, KN_ABOVE, new_figure, readable, save_figure, unit_scale
from tetherdyn.solvers.modes import ROUNDOFF


def plot_steady(report, outdir) -> list[Path]:
    """steady_shape.png (x-z and y-z at true scale, with the still-air shape) and
    steady_tension.png (tension, and the longitudinal stress on its own axis, against
    altitude) of a SteadyStateReport."""
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    name = report.scenario_name
    r, r0 = report.positions, report.still_air_positions
    factor, unit = unit_scale(np.concatenate([r.ravel(), r0.ravel()]), "m", KM_ABOVE)
    fig, (ax_x, ax_y) = new_figure(2, name, "steady state (true scale)", height=5.5, ncols=True)
    for ax, a, what in ((ax_x, 0, "x"), (ax_y, 1, "y")):
        ax.plot(r[:, a] * factor, r[:, 2] * factor, ".-", lw=2.5, label="steady wind")
        ax.plot(r0[:, a] * factor, r0[:, 2] * factor, "k--", lw=1.0, zorder=3, label="still air")
        ax.axhline(0.0, color="tab:blue", lw=0.6, alpha=0.6)
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel(f"{what} [{unit}]")
        ax.set_ylabel(f"z [{unit}]")
        readable(ax)
    ax_x.legend(fontsize="small")
    files = [save_figure(fig, outdir / "steady_shape.png")]

    zm = 0.5 * (r[1:, 2] + r[:-1, 2]) * factor
    tf, tunit = unit_scale(report.tension, "N", KN_ABOVE)
    fig, (ax, ax_s) = new_figure(2, name, "steady tension and stress", height=5.0, ncols=True)
    ax.plot(report.still_air_tension * tf, zm, "k--", lw=1.0, label="still air")
    ax.plot(report.tension * tf, zm, ".-", label="steady wind")
    ax.set_xlabel(f"tension [{tunit}]")
    ax.set_ylabel(f"altitude [{unit}]")
    ax.legend(fontsize="small", loc="upper left")
    ax_s.plot(report.longitudinal_stress * 1e-6, zm, ".-", color="tab:red", label="steady wind")
    ax_s.set_xlabel("longitudinal stress (axial + bending) [MPa]")
    ax_s.set_ylabel(f"altitude [{unit}]")
    ax_s.legend(fontsize="small", loc="upper left")
    for a in (ax, ax_s):
        readable(a)
    files.append(save_figure(fig, outdir / "steady_tension.png"))
    return files


def plot_modes(modeset, outdir, modes: Sequence[int] | None = None) -> Path:
    """modes_<condition>.png: the mode shapes numbered ``modes`` (1-based, in that order;
    default: every mode of the set) against altitude, each the component of its kind (y for
    out-of-plane, along the tether for axial, x otherwise), real part, scaled to a largest
    |value| of 1 (a shape has no physical amplitude)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: PLC0415 (matplotlib: the optional plot extra)
    from matplotlib.figure import Figure  # noqa: PLC0415 (matplotlib: the optional plot extra)


    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    numbers = list(range(1, len(modeset.labels) + 1)) if modes is None else list(modes)
    if not numbers or not all(1 <= m <= len(modeset.labels) for m in numbers):
        raise ValueError(f"modes {numbers}: each must be a mode number in 1..{len(modeset.labels)}")
    k = len(numbers)
    cols = min(k, 4)
    rows = max(1, -(-k // cols))
    fig = Figure(figsize=(3.2 * cols, 3.8 * rows), layout="constrained")
    FigureCanvasAgg(fig)
    axes = np.atleast_1d(fig.subplots(rows, cols, squeeze=False, sharey=True).ravel())
    r = modeset.positions
    factor, unit = unit_scale(r, "m", KM_ABOVE)
    d = np.diff(r, axis=0)
    tangent = np.vstack([d[:1], 0.5 * (d[1:] + d[:-1]), d[-1:]])
    tangent /= np.maximum(np.linalg.norm(tangent, axis=1), 1e-300)[:, None]
    for j, ax in enumerate(axes):
        if j >= k:
            ax.set_visible(False)
            continue
        m = numbers[j] - 1
        label = modeset.labels[m]
        shape = modeset.shapes[m].real
        if label == "axial":
            value, what = np.sum(shape * tangent, axis=1), "along the tether"
        else:
            axis = 1 if label == "out-of-plane" else 0
            value, what = shape[:, axis], "xy"[axis]
        value = value / max(float(np.max(np.abs(value))), 1e-300)
        ax.axvline(0.0, color="0.6", lw=0.8)
        ax.plot(value, r[:, 2] * factor, ".-", ms=3)
        lam = modeset.eigenvalues[m]
        zeta = "-" if abs(lam.real) <= ROUNDOFF * abs(lam) else f"{modeset.damping_ratio[m]:.3g}"
        # a damping ratio only for an oscillation: a real pole's is 1 by definition
        timing = (f"period {modeset.period[m]:.4g} s, zeta {zeta}" if abs(lam.imag) > ROUNDOFF * abs(lam)
                  else (f"real pole, time constant {-1 / lam.real:.3g} s" if lam.real else "rigid"))
        ax.set_title(f"{m + 1}: {label}\n{timing}", fontsize="small")
        ax.set_xlabel(f"shape {what} (largest = 1) [-]", fontsize="small")
        ax.set_ylabel(f"z [{unit}]")
        ax.grid(True, alpha=0.3)
        readable(ax)
    fig.suptitle(f"{modeset.scenario_name}: mode shapes, {modeset.condition}")
    return save_figure(fig, outdir / f"modes_{modeset.condition.replace(' ', '_')}.png")
