"""A run's output: the samples as an xarray dataset, its summary and warnings, the result
or the :class:`IntegrationError` that carries the partial one (written once for every
stepper of :mod:`tetherdyn.solvers.driver`)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tetherdyn import __version__
from tetherdyn.errors import IntegrationError
from tetherdyn.io.results import build_dataset
from tetherdyn.model.end_forces import end_force_series
from tetherdyn.model.extensible import TetherModel
from tetherdyn.numerics.samples import Recording
from tetherdyn.physics.stresses import axial_stress


@dataclass
class Samples:
    """What is recorded at each output time (arrays with one row per sample)."""

    time: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    tension: np.ndarray
    moment: np.ndarray
    base_force: np.ndarray
    wind: np.ndarray
    thrust: np.ndarray


def samples_of(rec: Recording, k: int) -> Samples:
    """The first k rows of a :class:`~tetherdyn.numerics.samples.Recording`."""
    return Samples(time=rec.time[:k], position=rec.position[:k], velocity=rec.velocity[:k],
                   tension=rec.tension[:k], moment=rec.moment[:k], base_force=rec.base_force[:k],
                   wind=rec.wind[:k], thrust=rec.thrust[:k])


@dataclass
class SimulationResult:
    dataset: object  # xarray.Dataset
    status: str
    message: str
    summary: dict
    final_state: np.ndarray
    model: TetherModel



def dataset(model: TetherModel, samples: Samples, stats: dict, status: str, message: str,
             record_thrust: bool = False, extra_vars: dict | None = None,
             extra_attrs: dict | None = None):
    tp = model.tether
    tension = np.array(samples.tension)
    moment = np.array(samples.moment)
    position = np.array(samples.position)
    bending_stress = moment * (0.5 * tp.outer_diameter) / tp.second_moment if (
        tp.rotational_stiffness > 0) else None
    variables = dict(extra_vars or {})
    _, top_force = end_force_series(model, samples.time, position, np.array(samples.velocity))
    variables["top_force"] = (("time", "xyz"), top_force, {
        "units": "N", "long_name": "force on the top",
        "description": "force the tether exerts on the balloon or top support (F_B; "
                       "base_force is F_A; tetherdyn.model.end_forces)"})
    if record_thrust:
        variables["thrust"] = (("time", "xyz"), np.array(samples.thrust),
                               {"units": "N", "long_name": "control force on the ship"})
    from tetherdyn.scenarios.loader import scenario_to_toml  # noqa: PLC0415 (avoid an import cycle)
    return build_dataset(
        time=np.array(samples.time), position=position, velocity=np.array(samples.velocity),
        tension=tension, axial_stress=axial_stress(tension, tp.wall_area), bending_stress=bending_stress,
        base_force=np.array(samples.base_force), wind=np.array(samples.wind),
        balloon_position=position[:, -1, :] if model.has_balloon else None,
        scenario_name=model.scenario.name, scenario_toml=scenario_to_toml(model.scenario),
        solver_stats=stats, status=status, message=message, package_version=__version__,
        extra_vars=variables or None, extra_attrs=extra_attrs)


def sample_times(interval: float, t_end: float) -> np.ndarray:
    """Output times [s]: 0, interval, 2 interval, ... up to t_end, and t_end itself even
    when the interval does not divide it (the final state is always recorded)."""
    times = np.arange(0.0, t_end + 0.5 * interval, interval)
    times = times[times <= t_end * (1 + 1e-12)]
    return times if times[-1] >= t_end * (1 - 1e-12) else np.append(times, t_end)


SURFACE_TOLERANCE = 1e-3  # of the tether length: a node this far below z = 0 has gone under


def run_warnings(model: TetherModel, samples: Samples, t_end: float) -> list[str]:
    """What makes a run's results misleading though it completed: an output interval
    longer than the run (only t = 0 and the end sampled), a node of the tether or the
    balloon below the ground / sea surface z = 0 (the model has no contact with it; a
    tolerance of :data:`SURFACE_TOLERANCE` x the tether length absorbs an end resting on
    the surface and its stretch)."""
    out = []
    interval = model.scenario.simulation.output_interval
    if interval > t_end:
        out.append(f"simulation.output_interval = {interval:g} s is longer than the run "
                   f"({t_end:g} s): only t = 0 and the final time are sampled, and the peaks "
                   "are over those two samples")
    position = np.asarray(samples.position)
    free = np.flatnonzero(np.any(model.dof >= 0, axis=1))
    if position.size and free.size:
        z = position[:, free, 2]
        k, j = np.unravel_index(np.argmin(z), z.shape)
        if z[k, j] < -SURFACE_TOLERANCE * model.tether.length:
            node = int(free[j])
            what = "the balloon" if model.has_balloon and node == model.n_nodes - 1 else "the tether"
            out.append(f"{what} went below the ground/sea surface: node {node} at z = "
                       f"{z[k, j]:.4g} m at t = {samples.time[k]:.6g} s (the model has no "
                       "contact with the surface, so the motion below z = 0 is not physical)")
    return out


def finish(model: TetherModel, samples: Samples, stats: dict, failure, controller,
            y_end: np.ndarray, t_end: float) -> SimulationResult:
    """The result of a run (with its :func:`run_warnings` in the summary and the file's
    ``warnings`` attribute); raises :class:`IntegrationError` with the partial result, whose
    file records when, where and what as ``failure_*`` attributes, if ``failure`` =
    (t, node, quantity, message) is set."""
    warnings = run_warnings(model, samples, t_end)
    attrs = {"warnings": "\n".join(warnings)}
    status, why = "completed", ""
    if failure is not None:
        t_fail, node, quantity, why = failure
        status = "failed"
        attrs.update(failure_time=float(t_fail), failure_node=-1 if node is None else int(node),
                     failure_quantity=quantity or "", failure_message=why)
    ds = dataset(model, samples, stats, status, why, controller is not None, extra_attrs=attrs)
    out = summary(ds, stats, controller)
    if warnings:
        out["warnings"] = warnings
    result = SimulationResult(ds, status, why, out, np.array(y_end, dtype=float), model)
    if failure is not None:
        raise IntegrationError(why, time=float(t_fail), node=node, quantity=quantity, partial=result)
    return result


def summary(ds, stats: dict, controller=None) -> dict:
    out = {"solver": stats["method"], "solver_reason": stats["reason"],
           "wall_time_s": stats["wall_time_s"], "compile_s": stats["compile_s"],
           "real_time_factor": stats["real_time_factor"], "steps": stats["steps"],
           "simulated_s": float(ds["time"].values[-1]) if ds.sizes["time"] else 0.0,
           "max_top_tension_N": float(ds["top_tension"].max()),
           "max_base_tension_N": float(ds["base_tension"].max()),
           "max_longitudinal_stress_Pa": float(ds["max_longitudinal_stress"].max())}
    if "balloon_altitude" in ds:
        z = ds["balloon_altitude"].values
        out.update(balloon_altitude_initial_m=float(z[0]), balloon_altitude_min_m=float(z.min()),
                   balloon_altitude_max_m=float(z.max()))
    if hasattr(controller, "summary"):  # the ship's effort against its limits
        out.update(controller.summary(ds))
    return out


def plain_vars(arrays: dict[str, np.ndarray]) -> dict:
    """``extra_vars`` entries for raw arrays (dimensions named after the variable)."""
    out = {}
    for name, value in arrays.items():
        value = np.asarray(value)
        dims = tuple(f"{name}_{d}" for d in range(value.ndim))
        out[name] = (dims, value, {"units": "1", "long_name": f"{name} (integrator state)"})
    return out
