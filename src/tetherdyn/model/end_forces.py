"""Forces the line exerts on its two ends, in the MoorPy/MoorDyn convention.

End A is the base (node 0), end B the top (node N: the balloon or the pinned point).
``F_A`` and ``F_B`` [N, (x, y, z)] are the forces the tether -- its element tensions,
bending moments and the distributed loads lumped at its end nodes -- exerts on the body
or support at each end. They are MoorPy's end forces (``fA``, ``fB`` of a line;
``catenary()`` returns their horizontal component along A -> B and their z component):
a hanging line pulls both supports towards each other and down, and for a line at rest
with no wind ``F_A + F_B = -W`` with ``W`` its net weight vector (weight less buoyancy,
``-w L e_z``). They include each end node's share of the line's weight, which the last
element's tension alone leaves out (a relative error of about 1/N of the weight).

For a clamped end the clamp node's force is included (the support carries both nodes).
At the balloon, ``F_B`` is the force of the tether on the balloon (the balloon's own
lift, weight and drag are not part of it); a ship's thrust and water resistance are not
part of ``F_A``.
"""
from __future__ import annotations

import dataclasses

import numpy as np
from numba import njit

from tetherdyn.model.extensible import TetherModel, evaluate
from tetherdyn.scenarios.schema.ends import TopKind


def top_nodes(model) -> np.ndarray:
    """Nodes whose forces make up ``F_B``: N, and N - 1 for a clamped pinned top."""
    n = model.n_nodes - 1
    top = model.scenario.top
    return np.array([n - 1, n]) if top.kind is TopKind.pinned and top.clamped else np.array([n])


def tether_only(model):
    """A copy of ``model`` without its balloon, whose node forces are the tether's alone
    (the same arrays, its own work space: evaluating it leaves ``model.work`` as it was)."""
    return dataclasses.replace(model, balloon=None, work=None)


def end_forces(model, t: float, y: np.ndarray, wind_field=None) -> tuple[np.ndarray, np.ndarray]:
    """(F_A, F_B) [N] at time t [s] and state y (see the module docstring); ``wind_field``
    replaces the model's wind (e.g. its steady part)."""
    line = tether_only(model)
    line.rhs_into(t, np.asarray(y, float), np.empty(len(y)), wind_field or model.wind_field)
    force = line.work.force
    return force[model.base_nodes()].sum(axis=0), force[top_nodes(model)].sum(axis=0)


@njit(cache=True, inline="always")
def _node_sum(force, nodes, a):
    """force[nodes, a] summed in order (as numpy's sum of so few rows) [N]."""
    acc = force[nodes[0], a]
    for m in range(1, nodes.shape[0]):
        acc += force[nodes[m], a]
    return acc


@njit(cache=True)
def _end_force_loop(time, states, args, a_nodes, b_nodes, scratch, f_a, f_b):
    """F_A, F_B at every sample k: the right-hand side at (time[k], states[k]) with the
    kernel record ``args`` of the tether alone, its node forces summed over the end nodes."""
    force = args.work.force
    for k in range(time.shape[0]):
        evaluate(time[k], states[k], args, scratch)
        for a in range(3):
            f_a[k, a] = _node_sum(force, a_nodes, a)
            f_b[k, a] = _node_sum(force, b_nodes, a)


def end_force_series(model, time, position, velocity) -> tuple[np.ndarray, np.ndarray]:
    """(F_A, F_B), each (nt, 3) [N], at the recorded samples of a run: ``time`` (nt,) [s],
    ``position`` [m] and ``velocity`` [m/s] (nt, N + 1, 3). The extensible model's in one
    compiled loop over the samples (a Python call of the kernel per sample cost more than
    the kernel); other models' (the chain's link solve) sample by sample."""
    line = tether_only(model)
    n, nd = len(time), model.n_dof
    f_a, f_b = np.zeros((n, 3)), np.zeros((n, 3))
    scratch = np.empty(2 * nd)
    a_nodes, b_nodes = model.base_nodes().astype(np.int64), top_nodes(model).astype(np.int64)
    free = model.dof >= 0  # the states of every sample at once (model.pack, vectorised)
    states = np.zeros((n, 2 * nd))
    states[:, model.dof[free]] = np.asarray(position)[:, free]
    states[:, nd + model.dof[free]] = np.asarray(velocity)[:, free]
    if type(line) is TetherModel:
        _end_force_loop(np.ascontiguousarray(time, dtype=np.float64), states, line.kernel_args(),
                        a_nodes, b_nodes, scratch, f_a, f_b)
        return f_a, f_b
    for k in range(n):
        line.rhs_into(float(time[k]), states[k], scratch)
        f_a[k] = line.work.force[a_nodes].sum(axis=0)
        f_b[k] = line.work.force[b_nodes].sum(axis=0)
    return f_a, f_b
