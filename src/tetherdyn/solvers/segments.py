"""Where a run is cut into segments (control updates, gust edges, base motion start/stop)
and the largest step allowed in each."""
from __future__ import annotations

import math

import numpy as np

from tetherdyn.model.extensible import TetherModel


def segment_boundaries(model: TetherModel, t_end: float, controller=None) -> np.ndarray:
    """Times [s] where the integrator restarts: control updates and the start and end of
    every gust (so that an adaptive step grown on a quiet state cannot jump over a gust)."""
    times = [0.0, t_end]
    if controller is not None:
        times.extend(np.arange(0.0, t_end, controller.interval))
    for gust in model.scenario.environment.gusts:
        times.extend([gust.start, gust.start + gust.duration])
    motion = model.scenario.base.motion  # and where a prescribed base starts and stops moving
    if motion is not None:
        if motion.kind == "harmonic":
            times.append(motion.start)
        elif getattr(model, "motion_table", None) is not None and model.motion_table.size:
            times.extend([float(model.motion_table[0, 0]), float(model.motion_table[-1, 0])])
    times = np.unique(np.asarray(times))
    return times[(times >= 0.0) & (times <= t_end)]


def segment_max_step(model: TetherModel, t0: float, t1: float) -> float:
    """Largest step [s] inside the segment [t0, t1] between two :func:`segment_boundaries`:
    a tenth of the shortest gust blowing there, 1/20 of the base motion's period once it has
    started, the model's ``step_limit()``; no bound between gusts (no step crosses a segment
    boundary, so none can jump over a gust). The native integrator's per-segment form of
    :func:`max_step`."""
    limits = [np.inf]
    mid = 0.5 * (t0 + t1)
    limits.extend(0.1 * g.duration for g in model.scenario.environment.gusts
                  if g.start <= mid <= g.start + g.duration)
    motion = model.scenario.base.motion
    if motion is not None and motion.kind == "harmonic" and mid >= motion.start:
        limits.append(motion.period / 20.0)
    table = getattr(model, "motion_table", None)
    if motion is not None and motion.kind == "table" and table[0, 0] <= mid <= table[-1, 0]:
        limits.append(_table_knot_spacing(model))
    if hasattr(model, "step_limit"):
        limits.append(model.step_limit())
    return float(min(limits))


def _table_knot_spacing(model: TetherModel) -> float:
    """Shortest interval [s] of a tabulated base motion (its velocity is piecewise constant:
    a step across several knots would average the motion away), inf without one."""
    motion = model.scenario.base.motion
    table = getattr(model, "motion_table", None)
    if motion is None or motion.kind != "table" or table is None or table.shape[0] < 2:
        return math.inf
    return float(np.min(np.diff(table[:, 0])))


def max_step(model: TetherModel) -> float:
    """Largest step [s]: a tenth of the shortest gust, 1/20 of a base motion period, the
    shortest interval of a tabulated base motion and the model's own ``step_limit()`` if it
    has one (the chain's explicit stability bound)."""
    limits = [np.inf]
    limits.extend(0.1 * g.duration for g in model.scenario.environment.gusts)
    motion = model.scenario.base.motion
    if motion is not None and motion.kind == "harmonic":
        limits.append(motion.period / 20.0)
    limits.append(_table_knot_spacing(model))
    if hasattr(model, "step_limit"):
        limits.append(model.step_limit())
    return float(min(limits))
