"""The one driver loop of a run, for every :class:`~tetherdyn.solvers.steppers.Stepper`:
segments (a control update or a gust edge restarts the stepper), the controller's
zero-order hold, progress, checkpoints, failure capture with the partial result.

A checkpoint is written at the first return to the driver at or after each multiple of
``checkpoint_interval``, between steps, so writing one does not change the steps taken.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from tetherdyn.io.checkpoint import PREFIX, Checkpoint
from tetherdyn.io.results import write_dataset
from tetherdyn.jit_cache import Stopwatch
from tetherdyn.model.extensible import TetherModel
from tetherdyn.solvers.run_output import SimulationResult, dataset, finish, plain_vars, samples_of
from tetherdyn.solvers.steppers import DONE, Stepper, start_failure


def drive(model: TetherModel, stepper: Stepper, boundaries: np.ndarray, y0: np.ndarray,
          run_info: dict, *, controller=None, progress=None, checkpoint: Path | None = None,
          checkpoint_interval: float | None = None,
          resume: Checkpoint | None = None) -> SimulationResult:
    """Integrate from t = 0 (or from ``resume``) to ``boundaries[-1]`` with ``stepper``.

    ``boundaries``: the segment ends (:func:`~tetherdyn.solvers.segments.segment_boundaries`);
    ``run_info``: the statistics' head (method, reason, ...) and how the start was made;
    ``controller`` sets ``model.thrust`` at each segment start. Returns the result, or
    raises :class:`~tetherdyn.errors.IntegrationError` with the partial one."""
    t_end = float(boundaries[-1])
    interval = checkpoint_interval if checkpoint is not None else None
    failure = y_fail = None
    if resume is not None:
        segment = resume.segment
        stepper.resume(resume.dataset, resume.state)
    else:
        segment = 0
        if controller is not None:
            model.thrust[:] = controller.thrust(0.0, y0)
        stepper.record_start(y0)
    started = Stopwatch.start()
    if resume is None:
        failure = start_failure(model, 0.0, y0, "the initial state")
        if failure is None:
            stepper.start(0.0, y0, float(boundaries[1]))
        else:
            y_fail = y0
    next_checkpoint = _next_multiple(stepper.t, interval)
    while failure is None:
        seg_end = float(boundaries[segment + 1])
        status = stepper.advance(float(boundaries[segment]), seg_end)
        if status < 0:
            failure, y_fail = stepper.failure(status)
            break
        if progress is not None:
            progress(stepper.t, t_end)
        if status == DONE and seg_end >= t_end:  # the end, every sample recorded
            break
        if status == DONE:
            segment += 1
            if controller is not None:
                model.thrust[:] = controller.thrust(stepper.t, stepper.y)
            failure = start_failure(model, stepper.t, stepper.y, "the state at this segment start")
            if failure is not None:
                break
            stepper.restart(float(boundaries[segment + 1]))
        if stepper.t >= next_checkpoint and stepper.t < t_end:
            _write_checkpoint(model, stepper, segment, _stats(run_info, stepper, started),
                              controller, checkpoint)
            next_checkpoint = _next_multiple(stepper.t, interval)
    return finish(model, samples_of(stepper.rec, stepper.samples),
                  _stats(run_info, stepper, started), failure, controller,
                  stepper.y if y_fail is None else y_fail, t_end)


def _stats(run_info: dict, stepper: Stepper, started: Stopwatch) -> dict:
    """The run's statistics; ``wall_time_s`` (and so the real-time factor) leaves out the
    time numba spent compiling or loading kernels during the run, given as ``compile_s``."""
    wall, compile_s = started.split()
    counts = stepper.counts()
    head = {name: run_info[name] for name in ("method", "reason", "fastest_axial_frequency_rad_s",
                                              "explicit_step_limit_s")}
    info = {k: v for k, v in run_info.items() if k not in head}
    basic = {name: counts.pop(name) for name in ("steps", "nfev", "njev", "nlu")}
    return {**head, **basic, "wall_time_s": wall, "compile_s": compile_s,
            "real_time_factor": stepper.t / wall if wall > 0 else math.inf, **info, **counts}


def _write_checkpoint(model: TetherModel, stepper: Stepper, segment: int, stats: dict,
                      controller, path: Path) -> None:
    """The samples so far, and for a resumable stepper its state (``checkpoint_*`` variables
    and attributes, :mod:`tetherdyn.io.checkpoint`), written atomically at ``path``."""
    extra_vars = extra_attrs = None
    if stepper.resumable:
        extra_vars = plain_vars({f"{PREFIX}{name}": value
                                 for name, value in stepper.checkpoint_state().items()})
        extra_attrs = {f"{PREFIX}time": stepper.t, f"{PREFIX}segment": segment}
    write_dataset(dataset(model, samples_of(stepper.rec, stepper.samples), stats, "interrupted",
                          f"checkpoint at t = {stepper.t:.6g} s", controller is not None,
                          extra_vars=extra_vars, extra_attrs=extra_attrs), path)


def _next_multiple(t: float, interval: float | None) -> float:
    """The first multiple of ``interval`` after t (inf without an interval)."""
    return math.inf if interval is None else (math.floor(t / interval) + 1.0) * interval
