"""The linear model's state-space form A, B, C, D from its second-order matrices M, C, K, B_u,
B_w, B_wdot (the state x = [dq, dq' - M^-1 B_wdot dw] of :mod:`tetherdyn.solvers.linearize`),
with the DP reference's four states for a ship on the motion input.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from tetherdyn.numerics.tangent import mass_matrix


@dataclass
class SecondOrder:
    """One route's second-order matrices and its output rows C_q, C_v over dq and dq'."""

    M: sp.spmatrix
    K: np.ndarray
    C: np.ndarray
    B_u: np.ndarray
    B_w: np.ndarray
    B_wdot: np.ndarray
    Cq: np.ndarray
    Cv: np.ndarray


def dense(x) -> np.ndarray:
    """``x`` as a dense array (sparse or not)."""
    return x.toarray() if sp.issparse(x) else np.asarray(x)


def state_space(model, so: SecondOrder, n_control: int):
    """A, B, C, D from the second-order matrices (module docstring); the model must
    have been evaluated at the equilibrium (for M^-1). A ship with the motion input gets
    its DP reference as four more states (:func:`_with_reference`)."""
    if model.is_ship and model.ship_props.dp:
        return _with_reference(_state_space_q(model, so, so.B_u.shape[1]), model.n_dof)
    return _state_space_q(model, so, n_control)


REFERENCE_STATES = ["ship_ref.x", "ship_ref.y", "ship_ref.vx", "ship_ref.vy"]


def _with_reference(abcd, nd: int):
    """The motion input's state space: x = [dq, dq', dr_ref, dv_ref], input the reference
    acceleration a (r_ref' = v_ref, v_ref' = a), from the model over (dq, dq') whose six
    ship inputs are (a, r_ref, v_ref) (:func:`tetherdyn.numerics.tangent.ship_input_matrix`)."""
    A, B, C, D = abcd
    n = 2 * nd
    n_w = B.shape[1] - 6
    Aa = np.zeros((n + 4, n + 4))
    Aa[:n, :n] = A
    Aa[:n, n:] = B[:, 2:6]
    Aa[n:n + 2, n + 2:] = np.eye(2)
    Ba = np.zeros((n + 4, 2 + n_w))
    Ba[:n, :2] = B[:, :2]
    Ba[n + 2:, :2] = np.eye(2)
    Ba[:n, 2:] = B[:, 6:]
    Ca = np.hstack([C, np.zeros((C.shape[0], 4))])
    Da = np.hstack([D[:, :2], D[:, 6:]])
    return Aa, Ba, Ca, Da


def _state_space_q(model, so: SecondOrder, n_control: int):
    """A, B, C, D over (dq, dq') with ``n_control`` columns of B_u."""
    nd = model.n_dof
    minv = mass_matrix(model, inverse=True)
    e = dense(minv @ so.B_wdot)  # (nd, n_w)
    A = np.zeros((2 * nd, 2 * nd))
    A[:nd, nd:] = np.eye(nd)
    A[nd:, :nd] = -dense(minv @ so.K)
    A[nd:, nd:] = -dense(minv @ so.C)
    n_w = so.B_w.shape[1]
    B = np.zeros((2 * nd, n_control + n_w))
    B[nd:, :n_control] = dense(minv @ so.B_u)
    B[:nd, n_control:] = e
    B[nd:, n_control:] = dense(minv @ (so.B_w - so.C @ e))
    C = np.hstack([so.Cq, so.Cv])
    D = np.zeros((C.shape[0], n_control + n_w))
    D[:, n_control:] = so.Cv @ e
    return A, B, C, D
