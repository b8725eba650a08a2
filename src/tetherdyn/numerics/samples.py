"""What a run records at each output time, preallocated: the :class:`Recording` both
steppers fill, in compiled code (:func:`record_sample`, the extensible model's kernel) or
through the model's Python interface (:func:`record_model`, any model)."""
from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from tetherdyn.environment.wind import winds_along
from tetherdyn.model.extensible import evaluate


class Recording(NamedTuple):
    """One row per output time ``sample_t`` [s]; rows past the stepper's sample count unset."""

    sample_t: np.ndarray  # (k,) output times [s]
    base_nodes: np.ndarray  # int64 nodes whose force sums to ``base_force``
    time: np.ndarray  # (k,) [s]
    position: np.ndarray  # (k, N+1, 3) [m]
    velocity: np.ndarray  # (k, N+1, 3) [m/s]
    tension: np.ndarray  # (k, N) element tensions [N]
    moment: np.ndarray  # (k, N+1) bending moments [N m]
    base_force: np.ndarray  # (k, 3) force the tether exerts on the base (F_A) [N]
    wind: np.ndarray  # (k, N+1, 3) wind at the nodes [m/s]
    thrust: np.ndarray  # (k, 3) control force on the ship [N]


def allocate_recording(model, sample_times: np.ndarray) -> Recording:
    """Zeroed arrays for ``model`` (a :class:`~tetherdyn.model.extensible.TetherModel`)."""
    k, nn = sample_times.size, model.n_nodes
    return Recording(sample_t=np.ascontiguousarray(sample_times, dtype=float),
                     base_nodes=np.ascontiguousarray(model.base_nodes(), dtype=np.int64),
                     time=np.zeros(k), position=np.zeros((k, nn, 3)),
                     velocity=np.zeros((k, nn, 3)), tension=np.zeros((k, nn - 1)),
                     moment=np.zeros((k, nn)), base_force=np.zeros((k, 3)),
                     wind=np.zeros((k, nn, 3)), thrust=np.zeros((k, 3)))


def record_model(model, rec: Recording, t: float, y: np.ndarray, k: int) -> None:
    """Row k from the model's own right-hand side at (t, y) (any model, Python)."""
    r, v = model.nodes(t, y)
    w = model.work
    rec.time[k] = t
    rec.position[k] = r
    rec.velocity[k] = v
    rec.tension[k] = w.tension
    rec.moment[k] = w.moment
    rec.base_force[k] = w.force[model.base_nodes()].sum(axis=0)
    rec.wind[k] = model.wind_field.velocity(r[:, 2], t)
    rec.thrust[k] = model.thrust


@njit(cache=True)
def record_sample(ts, ys, args, ftmp, rec, k):
    """Row k at the sample (ts, ys) from the extensible model's kernel (``args`` its kernel
    record, ``ftmp`` scratch of the state's size); the compiled twin of :func:`record_model`."""
    evaluate(ts, ys, args, ftmp)
    r = args.work.r
    v = args.work.v
    force = args.work.force
    tension = args.work.tension
    moment = args.work.moment
    thrust = args.thrust
    base_nodes = rec.base_nodes
    rec.time[k] = ts
    winds_along(r, ts, args.air, False, rec.wind[k])
    for i in range(r.shape[0]):
        for a in range(3):
            rec.position[k, i, a] = r[i, a]
            rec.velocity[k, i, a] = v[i, a]
    for j in range(tension.shape[0]):
        rec.tension[k, j] = tension[j]
    for i in range(moment.shape[0]):
        rec.moment[k, i] = moment[i]
    for a in range(3):
        acc = 0.0
        for m in range(base_nodes.shape[0]):
            acc += force[base_nodes[m], a]
        rec.base_force[k, a] = acc
        rec.thrust[k, a] = thrust[a]
