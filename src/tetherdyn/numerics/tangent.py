"""Closed-form tangent matrices of the extensible lumped model about a static state.

About a state at rest (q0, q' = 0) under a steady wind the linearised equations are

    M dq'' + C dq' + K dq = B_u du + B_w dw + B_wdot dw'

(derivation and term-by-term formulas: docs/linearisation.md). ``K = -dF/dq`` and
``C = -dF/dq'`` of the net nodal force F, ``M`` the nodal mass matrix the right-hand side
inverts (:mod:`tetherdyn.physics.mass`). The force derivatives are the ones the native
integrator's Jacobian uses: the derivative blocks beside each force kernel in
:mod:`tetherdyn.physics`, assembled by :func:`tetherdyn.numerics.jacobian.force_blocks`; this
module only maps those node blocks onto the free coordinates (sparse, O(N)) and adds
the input matrices. Nothing is differentiated numerically. Exact only for the
extensible model (:class:`~tetherdyn.model.extensible.TetherModel`).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from tetherdyn.environment.atmosphere import air_density
from tetherdyn.environment.wind import WIND_POWER, WindField
from tetherdyn.numerics.jacobian import analytic_jacobian_work, force_blocks
from tetherdyn.physics.balloon import balloon_added_mass, fluid_inertia_mass
from tetherdyn.physics.mass import mass_blocks
from tetherdyn.physics.ship import dp_gain_matrix, dp_thrust_xy


@dataclass
class WindBand:
    """A disturbance input: a uniform wind offset [m/s] along ``axis`` (0 x, 1 y) for
    altitudes in [z_lo, z_hi] [m] (sharp edges)."""

    name: str
    axis: int
    z_lo: float
    z_hi: float

    def factor(self, z) -> np.ndarray:
        z = np.asarray(z, float)
        return ((z >= self.z_lo) & (z <= self.z_hi)).astype(float)


@dataclass
class Tangent:
    """Second-order matrices over the free coordinates q (n_dof of the model).

    ``M, K, C`` sparse (n_dof, n_dof) [kg, N/m, N s/m]; ``B_u`` (n_dof, n_u) [-]
    (force per thrust); ``B_w`` (n_dof, n_w) [N s/m] (force per wind offset);
    ``B_wdot`` (n_dof, n_w) [kg] (force per wind acceleration, balloon fluid inertia).
    """

    M: sp.csr_matrix
    K: sp.csr_matrix
    C: sp.csr_matrix
    B_u: np.ndarray
    B_w: np.ndarray
    B_wdot: np.ndarray


# --------------------------------------------------------------------------- environment
def wind_knots(wind: WindField) -> np.ndarray:
    """Altitudes [m] where the steady wind's shear jumps: the table knots where the slope of
    speed or direction changes (none for a power law or a uniform wind)."""
    table = wind.table
    if wind.spec[0] == WIND_POWER or table.shape[0] < 2:
        return np.zeros(0)
    dz = np.diff(table[:, 0])
    slopes = np.column_stack([np.diff(table[:, 1]) / dz, np.diff(table[:, 2]) / dz])
    padded = np.vstack([np.zeros(2), slopes, np.zeros(2)])
    jumps = np.any(np.abs(np.diff(padded, axis=0)) > 1e-15, axis=1)
    return table[jumps, 0].copy()


# --------------------------------------------------------------------------- assembly
def ship_matrix(ship, excess: float, sway: float) -> np.ndarray:
    """The horizontal 2x2 matrix sway I + excess h h^T of a ship quantity (physics/ship.py)."""
    h = np.array([ship.hx, ship.hy])
    return sway * np.eye(2) + excess * np.outer(h, h)


def ship_input_matrix(model) -> np.ndarray:
    """(2, 6) force on the ship node's x, y per unit of each ship input at the model's
    last evaluated state: thrust_x, thrust_y [N] (identity) for the thrust input; for the
    motion input (the DP loop, physics/ship.py) d u / d(a_ref, r_ref, v_ref) =
    (P M_s, omega^2 P M_s, 2 zeta omega P M_s) [kg, N/m, N s/m]."""
    ship = model.ship_props
    if not ship.dp:
        return np.hstack([np.eye(2), np.zeros((2, 4))])
    w = model.work
    _, _, surge_free, sway_free = dp_thrust_xy(0.0, w.r[0, 0], w.r[0, 1], w.v[0, 0], w.v[0, 1],
                                               ship, model.reference, model.thrust)
    pm = np.zeros((3, 3))
    dp_gain_matrix(ship, surge_free, sway_free, pm)
    pm = pm[:2, :2]
    return np.hstack([pm, ship.omega**2 * pm, 2.0 * ship.zeta * ship.omega * pm])


def _band_to_sparse(blocks: np.ndarray, half: int) -> sp.csr_matrix:
    """(3n, 3n) sparse matrix of node blocks ``blocks[i, o]`` = block (i, i + o - half)."""
    n = blocks.shape[0]
    i, o = np.meshgrid(np.arange(n), np.arange(2 * half + 1), indexing="ij")
    j = i + o - half
    keep = (j >= 0) & (j < n)
    i, j, vals = i[keep], j[keep], blocks[keep]
    a = np.arange(3)
    rows = (3 * i[:, None, None] + a[None, :, None]).repeat(3, axis=2).ravel()
    cols = (3 * j[:, None, None] + a[None, None, :]).repeat(3, axis=1).ravel()
    return sp.csr_matrix((vals.ravel(), (rows, cols)), shape=(3 * n, 3 * n))


def free_indices(model) -> np.ndarray:
    """Flat indices (3 i + axis) of the free coordinates, in the order of q."""
    flat = model.dof.ravel()
    idx = np.flatnonzero(flat >= 0)
    return idx[np.argsort(flat[idx])]


def _balloon_added(model) -> float:
    if not model.has_balloon:
        return 0.0
    return float(balloon_added_mass(air_density(model.work.r[-1, 2], model.atmosphere.params),
                                    model.balloon_props))


def mass_matrix(model, inverse: bool = False) -> sp.csr_matrix:
    """M [kg] (or M^-1) over q at the state of the model's last evaluation.

    The matrix the right-hand side inverts node by node: driven axes are left out, so
    the inverse is taken block by block on the free axes of each node.
    """
    w = model.work
    n = model.n_nodes
    blocks = np.zeros((n, 3, 3))
    mass_blocks(model.node_mass, w.added, w.unit, _balloon_added(model), blocks)
    if model.is_ship:  # the surge excess of the ship's mass (physics/ship.py)
        blocks[0, :2, :2] += ship_matrix(model.ship_props, model.ship_props.mass_surge, 0.0)
    if inverse:
        driven = model.dof < 0
        for a in range(3):
            blocks[driven[:, a], a, :] = 0.0
            blocks[driven[:, a], :, a] = 0.0
            blocks[driven[:, a], a, a] = 1.0
        blocks = np.linalg.inv(blocks)
    free = free_indices(model)
    return _band_to_sparse(blocks[:, None], 0)[free][:, free].tocsr()


def tangent_matrices(model, q: np.ndarray, wind: WindField | None = None,
                     bands: list[WindBand] = (), n_control: int = 0,
                     stiffness_only: bool = False) -> Tangent:
    """M, K, C, B_u, B_w, B_wdot of ``model`` (extensible) at rest at ``q``.

    ``wind`` is the steady wind (default: the model's without gusts); ``bands`` the
    wind disturbance inputs; ``n_control`` = 2 gives the ship's thrust_x, thrust_y
    inputs. ``stiffness_only`` skips all but K (for Newton).
    """
    wind = wind if wind is not None else model.wind_field.without_gusts()
    y = np.concatenate([q, np.zeros_like(q)])
    reach = model.coupling_reach()
    work = analytic_jacobian_work(model.n_nodes, model.n_dof, reach, 0)
    force_blocks(0.0, y, model.kernel_args(wind), reach, work)
    blk_q, blk_v, load_du, balloon_du = work.blk_q, work.blk_v, work.load_du, work.balloon_du
    free = free_indices(model)
    K_free = -_band_to_sparse(blk_q, reach)[free][:, free].tocsr()
    if stiffness_only:
        empty = sp.csr_matrix(K_free.shape)
        return Tangent(empty, K_free, empty, np.zeros((free.size, 0)), np.zeros((free.size, 0)),
                       np.zeros((free.size, 0)))
    r = model.work.r
    n = model.n_nodes
    top = n - 1
    zm = 0.5 * (r[:-1, 2] + r[1:, 2])
    full_bw = np.zeros((3 * n, len(bands)))
    full_bwd = np.zeros((3 * n, len(bands)))
    for col, band in enumerate(bands):
        f = load_du[:, :, band.axis] * band.factor(zm)[:, None]  # (n_el, 3)
        contrib = np.zeros((n, 3))
        contrib[:-1] += 0.5 * f
        contrib[1:] += 0.5 * f
        if model.has_balloon:
            factor = float(band.factor(r[top, 2]))
            contrib[top] += factor * balloon_du[:, band.axis]
            if model.balloon_props.fluid_inertia:
                rho = air_density(r[top, 2], model.atmosphere.params)
                full_bwd[3 * top + band.axis, col] = factor * fluid_inertia_mass(
                    rho, model.balloon_props)
        full_bw[:, col] = contrib.ravel()
    full_bu = np.zeros((3 * n, n_control))
    full_bu[:2, :n_control] = ship_input_matrix(model)[:, :n_control]  # node 0, axes x and y
    return Tangent(M=mass_matrix(model), K=K_free,
                   C=-_band_to_sparse(blk_v, 1)[free][:, free].tocsr(),
                   B_u=full_bu[free], B_w=full_bw[free], B_wdot=full_bwd[free])
