"""Figures of the validation cases (:mod:`tetherdyn.validation`): model against theory.

One function per kind of figure, ``plot_KIND(result, path) -> path``, drawing from
``result.data`` (what the case stored) on an Agg canvas; a case names its kind when it
registers. matplotlib is imported lazily, through tetherdyn.plotting.run's helpers.
"""
from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np

from tetherdyn.plotting.common import new_figure, readable, save_figure


def _title(result) -> str:
    """"name: title", wrapped to fit the figure."""
    return "\n".join(textwrap.wrap(f"{result.name}: {result.title}", 80))


def plot_mode_shapes(result, path: Path) -> Path:
    """Lateral mode shapes at the nodes (markers) and the reference curves, against s."""
    d = result.data
    fig, (ax,) = new_figure(1, "", _title(result), "lateral displacement, largest = 1 [-]",
                         height=5.0)
    for k, (shape, exact) in enumerate(zip(d["shapes"], d["theory_shapes"])):
        colour = f"C{k}"
        f_model, f_theory = d["omega"][k] / (2 * np.pi), d["theory_omega"][k] / (2 * np.pi)
        ax.plot(exact, d["fine_s"], color=colour, lw=1.0,
                label=f"mode {k + 1} theory, {f_theory:.4g} Hz")
        ax.plot(shape, d["s"], ".", color=colour, label=f"mode {k + 1} model, {f_model:.4g} Hz")
    ax.set_ylabel("distance from the free end s [m]")
    ax.legend(fontsize="small", title=d["model_label"])
    return save_figure(fig, path)


def plot_convergence(result, path: Path) -> Path:
    """|relative error| against N on log axes, with a reference slope of the expected order;
    one line style per model (the part of a label before ':')."""
    d = result.data
    n = np.asarray(d["elements"], float)
    fig, (ax,) = new_figure(1, "", _title(result), "elements N [-]", height=5.0)
    groups = list(dict.fromkeys(label.split(":")[0] for label in d["errors"]))
    for label, err in d["errors"].items():
        g = groups.index(label.split(":")[0])  # later models: larger open markers, so that a
        ax.loglog(n, np.abs(err), ("o-", "s--", "^:")[g % 3], ms=4 + 3 * g,  # curve on top of
                  mfc="none" if g else None, label=label)  # another stays visible
    first = np.abs(next(iter(d["errors"].values())))[0]
    ref = 0.5 * first * (n / n[0]) ** -d["order"]  # below the first curve, not on it
    ax.loglog(n, ref, "k-", lw=0.6, label=f"slope -{d['order']:g}")
    ax.set_ylabel("|error| (relative, or max shape deviation) [-]")
    ax.legend(fontsize="small", ncol=2)
    return save_figure(fig, path)


def plot_arrivals(result, path: Path) -> Path:
    """Arrival time of the pulse peak at each measured node against the theoretical line,
    and the difference."""
    d = result.data
    fig, (ax, ax_diff) = new_figure(2, "", _title(result), d["label"], height=6.0)
    s = np.asarray(d["position"])
    theory = (s - d["start"]) / d["theory_speed"]
    ax.plot(s, d["arrival"], ".", label="model (peak of the node's record)")
    ax.plot(s, theory, "k-", lw=1.0, label=f"theory, c = {d['theory_speed']:.5g} m/s")
    ax.set_ylabel("arrival time [s]")
    ax.legend(fontsize="small")
    ax_diff.plot(s, (np.asarray(d["arrival"]) - theory) * 1e3, ".", label="model - theory")
    ax_diff.plot(s, theory * d["dispersion"] * 1e3, "k--", lw=0.8,
                 label=f"lag of the lumped line's dispersion, {d['dispersion']:.3g} of the time")
    ax_diff.set_ylabel("difference [ms]")
    ax_diff.legend(fontsize="small")
    return save_figure(fig, path)


def plot_checks(result, path: Path) -> Path:
    """Each check's error as a fraction of its tolerance (the band |error| <= tolerance
    passes), labelled with the theory and model values."""
    checks = result.checks
    fig, (ax,) = new_figure(1, "", _title(result), "error / tolerance [-]",
                         height=1.2 + 0.45 * len(checks))
    y = np.arange(len(checks))[::-1]
    ratio = np.array([c.error / c.tolerance for c in checks])
    ax.axvspan(-1.0, 1.0, color="C2", alpha=0.15, label="|error| <= tolerance")
    ax.axvline(0.0, color="k", lw=0.6)
    ax.plot(np.clip(ratio, -1.5, 1.5), y, "o", color="C0")
    for yi, c in zip(y, checks):
        ax.annotate(f"theory {c.theory:.5g}, model {c.model:.5g} {c.unit}".rstrip(), (-1.45, yi),
                    xytext=(0, 6), textcoords="offset points", fontsize="x-small")
    ax.set_yticks(y, [c.quantity for c in checks], fontsize="small")
    ax.set_xlim(-1.5, 1.5)
    ax.set_ylim(-0.7, len(checks) - 0.3)
    ax.legend(fontsize="small", loc="lower right", title=result.data.get("note"), title_fontsize="small")
    return save_figure(fig, path)


def plot_tensioned_beam(result, path: Path) -> Path:
    """omega_n / omega_n(beam, T = 0) against T L^2 / EI: theory curves, model points."""
    d = result.data
    p = np.asarray(d["parameter"], float)
    shown = np.where(p > 0, p, d["curve_parameter"][0])  # T = 0 drawn at the left edge
    fig, (ax,) = new_figure(1, "", _title(result),
                         f"T L^2 / EI (T = 0 drawn at {d['curve_parameter'][0]:g}) [-]")
    for k in range(d["model"].shape[1]):
        ax.loglog(d["curve_parameter"], d["curve"][:, k], "-", color=f"C{k}", label=f"f{k + 1} theory")
        ax.loglog(shown, d["model"][:, k], "o", color=f"C{k}", label=f"f{k + 1} model")
    ax.set_ylabel("frequency / pinned-pinned beam frequency [-]")
    ax.legend(fontsize="small")
    return save_figure(fig, path)


def plot_decay(result, path: Path) -> Path:
    """Each analysed free-decay record of a case, one panel each."""
    records = result.data["records"]
    fig, axes = new_figure(len(records), "", _title(result), height=2.6 * len(records) + 1.0)
    for ax, (label, t, x, decay) in zip(axes, records):
        _decay_panel(ax, label, t, x, decay)
    return save_figure(fig, path)


def plot_decay_record(t, x, decay, path: Path, title: str) -> Path:
    """One free-decay record (``tetherdyn identify-damping --plot``), in the record's own unit
    (the command accepts any)."""
    fig, (ax,) = new_figure(1, "", title, height=4.0)
    _decay_panel(ax, "record", t, x, decay, unit="record's unit")
    return save_figure(fig, path)


def decay_envelope(t, decay) -> tuple[float, np.ndarray]:
    """(mean, envelope amplitude at ``t``) of a fitted free decay: the amplitude
    A(t) = A_0 exp(-rate (t - t_0)) through the first crest used, rate = delta / T_d.
    ``decay.amplitudes`` are already measured from the local mean, so the envelope is drawn at
    the mean +/- A(t); the mean is the median of the crests' local means (crest value minus its
    amplitude at a maximum, plus it at a minimum; maxima and minima alternate)."""
    v, e = decay.extremum_values, decay.amplitudes
    first = 1.0 if v[0] > v[1] else -1.0
    signs = first * (-1.0) ** np.arange(v.size)
    mid = float(np.median(v - signs * e))
    rate = decay.log_decrement / decay.damped_period
    amp = decay.amplitudes[0] * np.exp(-rate * (np.asarray(t, float) - decay.extremum_times[0]))
    return mid, amp


def _decay_panel(ax, label: str, t, x, decay, unit: str = "m") -> None:
    """The record, the crests used and the fitted exponential envelope (see decay_envelope)."""

    ax.plot(t, x, lw=0.8, label=label)
    ax.plot(decay.extremum_times, decay.extremum_values, "k.", ms=5, label="crests used")
    mid, amp = decay_envelope(t, decay)
    for sign in (1, -1):
        ax.plot(t, mid + sign * amp, "r--", lw=1.0, label="fitted envelope" if sign > 0 else None)
    ax.set_ylabel(f"displacement [{unit}]")
    ax.legend(fontsize="small", title=f"identified zeta = {decay.damping_ratio:.4g}", loc="upper right")
    readable(ax)


def plot_responses(result, path: Path) -> Path:
    """Deviations from the steady state against time, linear and nonlinear, one panel per
    output, with their difference as a percentage of the nonlinear peak on a second axis and,
    where the case checks it, its tolerance band."""

    d = result.data
    names = d["outputs"]
    units = d.get("units") or [output_unit(name) for name in names]
    tolerance = {c.quantity.rsplit(", ", 1)[-1]: c.tolerance for c in result.checks
                 if c.quantity.startswith("max |linear - nonlinear| / peak")}
    fig, axes = new_figure(len(names), "", _title(result), height=2.4 * len(names) + 1.0)
    for k, (ax, name, unit) in enumerate(zip(axes, names, units)):
        nonlinear, linear = d["nonlinear"][:, k], d["linear"][:, k]
        shown = [ax.plot(d["time"], nonlinear, lw=1.5, label="nonlinear")[0],
                 ax.plot(d["time"], linear, "--", lw=1.0, label="linear")[0]]
        ax.set_ylabel(f"{name.replace('_', ' ')} deviation [{unit}]", fontsize="small")
        diff = ax.twinx()
        peak = max(float(np.max(np.abs(nonlinear))), 1e-300)
        shown += diff.plot(d["time"], 100.0 * (linear - nonlinear) / peak, color="C3", lw=0.6,
                           label="linear - nonlinear (right)")
        if name in tolerance:
            for sign in (1, -1):
                diff.axhline(sign * 100.0 * tolerance[name], color="C3", ls=":", lw=0.8)
            shown.append(diff.get_lines()[-1])
            shown[-1].set_label("tolerance (right)")
        diff.set_ylabel("difference / peak [%]", color="C3", fontsize="small")
        readable(ax)
        readable(diff)
    fig.legend(handles=shown, fontsize="small", loc="outside lower center", ncol=len(shown))
    return save_figure(fig, path)


def output_unit(name: str) -> str:
    """SI unit of a linear-model output by its name (tetherdyn.solvers.linearize: tensions in N,
    stresses in Pa, positions and altitudes in m)."""
    if "tension" in name:
        return "N"
    return "Pa" if "stress" in name else "m"


def plot_catenary(result, path: Path) -> Path:
    """Model nodes on the reference elastic catenary in the x-z plane (equal axes)."""
    d = result.data
    fig, (ax,) = new_figure(1, "", _title(result), "x [m]", height=5.0)
    ax.plot(d["theory"][:, 0], d["theory"][:, 1], "k-", lw=1.0, label="Irvine's elastic catenary")
    ax.plot(d["model_nodes"][:, 0], d["model_nodes"][:, 2], "o", ms=4, mfc="none", label=d["label"])
    ax.set_aspect("equal", adjustable="datalim")  # a tall catenary widens the limits, not the box
    ax.set_ylabel("z [m]")
    ax.legend(fontsize="small", loc="upper left")
    return save_figure(fig, path)
