"""Figure of the extensible-vs-inextensible comparison
(:func:`tetherdyn.analysis.chain_vs_extensible.compare_with_extensible`).

matplotlib is imported inside the function, object API only (a ``Figure`` on an
Agg canvas), as in :mod:`tetherdyn.plotting.run`.
"""
from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np


def plot_extensible_comparison(comparisons: Sequence, path) -> Path:
    """One row per comparison: the tip's x displacement [m] against time [s] for the
    chain and every EA (left), the distance [m] between the extensible and the chain
    tip displacements against time (middle), and the relative difference against the
    static strain T_max / EA with the wall times [s] of the runs (right). Returns the
    PNG path."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: PLC0415 (lazy import)
    from matplotlib.figure import Figure  # noqa: PLC0415 (matplotlib: the optional plot extra)

    fig = Figure(figsize=(14.0, 3.2 * len(comparisons)), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(len(comparisons), 3, squeeze=False)
    for (left, middle, right), c in zip(axes, comparisons):
        chain = c.tip_chain - c.tip_chain[0]
        for strain, tip in zip(c.strain, c.tip_extensible):
            moved = tip - tip[0]
            label = f"extensible, strain {strain:.0e}"
            left.plot(c.time, moved[:, 0], lw=1.0, label=label)
            middle.semilogy(c.time, np.linalg.norm(moved - chain, axis=1), lw=1.0, label=label)
        left.plot(c.time, chain[:, 0], "k--", lw=1.2, label="inextensible chain")
        left.set(xlabel="time [s]", ylabel=f"node {c.tip_node} x displacement [m]",
                 title=f"{c.scenario_name}: tip motion")
        left.legend(fontsize=7)
        middle.set(xlabel="time [s]", ylabel="|extensible - chain| [m]",
                   title="tip displacement difference")
        middle.legend(fontsize=7)
        right.loglog(c.strain, c.difference, "o-", label="tip motion difference")
        right.loglog(c.strain, c.difference[-1] * c.strain / c.strain[-1], ":", color="grey",
                     label="proportional to 1/EA")
        for strain, diff, wall, solver in zip(c.strain, c.difference, c.wall_time_extensible,
                                              c.solver_extensible):
            right.annotate(f"{wall:.2g} s ({solver})", (strain, diff), fontsize=7,
                           textcoords="offset points", xytext=(4, -10))
        right.set(xlabel="static strain T_max / EA [-]", ylabel="max |difference| / max |motion| [-]",
                  title=f"chain run: {c.wall_time_chain:.2g} s ({c.solver_chain})")
        right.invert_xaxis()
        right.legend(fontsize=7)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    return path
