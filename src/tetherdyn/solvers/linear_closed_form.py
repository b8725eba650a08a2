"""The closed-form route of the linearisation: M, K, C, B from the hand-derived tangent
matrices (:mod:`tetherdyn.numerics.tangent`) and the output rows from the element geometry;
extensible tether only (:mod:`tetherdyn.solvers.linearize`).
"""
from __future__ import annotations

import numpy as np

from tetherdyn.model.extensible import TetherModel
from tetherdyn.numerics.tangent import tangent_matrices
from tetherdyn.physics.stresses import axial_stress, bending_stress
from tetherdyn.solvers.linear_outputs import Outputs
from tetherdyn.solvers.linear_state_space import SecondOrder


def _closed_form_outputs(model: TetherModel, outputs: Outputs) -> tuple[np.ndarray, np.ndarray]:
    """(C_q, C_v) output rows over dq and dq' from the element geometry (closed form)."""
    from tetherdyn.numerics.tangent import free_indices  # noqa: PLC0415

    w = model.work
    n = model.n_nodes
    tp = model.tether
    cq = np.zeros((len(outputs.names), 3 * n))
    cv = np.zeros_like(cq)

    def tension_row(row, j, scale=1.0):
        if tp.slack and w.length[j] <= model.l0[j]:
            return
        e = w.unit[j]
        cq[row, 3 * (j + 1):3 * (j + 2)] += scale * model.k[j] * e
        cq[row, 3 * j:3 * (j + 1)] -= scale * model.k[j] * e
        cv[row, 3 * (j + 1):3 * (j + 2)] += scale * model.c[j] * e
        cv[row, 3 * j:3 * (j + 1)] -= scale * model.c[j] * e

    for row, name in enumerate(outputs.names):
        if name == "balloon_altitude":
            cq[row, 3 * (n - 1) + 2] = 1.0
        elif name in ("balloon_x", "balloon_y"):
            cq[row, 3 * (n - 1) + "xy".index(name[-1])] = 1.0
        elif name in ("ship_x", "ship_y"):
            cq[row, "xy".index(name[-1])] = 1.0
        elif name == "top_tension":
            tension_row(row, n - 2)
        elif name == "base_tension":
            tension_row(row, 0)
        elif name == "max_stress":
            tension_row(row, outputs.stress_element, float(axial_stress(1.0, tp.wall_area)))
            i = outputs.stress_node
            if i >= 0 and outputs.bending_linear:
                a, b = w.unit[i - 1], w.unit[i]
                c = float(a @ b)
                s = float(np.linalg.norm(np.cross(a, b)))
                # d beta = -(d cos beta) / sin beta; d cos / d d_a = (b - a c) / l_a
                ga = -(b - a * c) / (w.length[i - 1] * s)
                gb = -(a - b * c) / (w.length[i] * s)
                # d sigma_b / d beta: the bending stress of the moment k_b per radian
                f = float(bending_stress(model.kb[i], tp.outer_diameter, tp.second_moment))
                cq[row, 3 * (i - 1):3 * i] -= f * ga
                cq[row, 3 * i:3 * (i + 1)] += f * (ga - gb)
                cq[row, 3 * (i + 1):3 * (i + 2)] += f * gb
    free = free_indices(model)
    return cq[:, free], cv[:, free]


def closed_form_second_order(model, y0, wind, bands, n_control, outputs) -> SecondOrder:
    """M, K, C, B_u, B_w, B_wdot from the tangent matrices and the output rows, at ``y0``."""
    nd = model.n_dof
    tg = tangent_matrices(model, y0[:nd], wind, bands, n_control)
    model.rhs_into(0.0, y0, np.empty_like(y0), wind)
    cq, cv = _closed_form_outputs(model, outputs)
    return SecondOrder(M=tg.M, K=tg.K, C=tg.C, B_u=tg.B_u, B_w=tg.B_w, B_wdot=tg.B_wdot,
                        Cq=cq, Cv=cv)
