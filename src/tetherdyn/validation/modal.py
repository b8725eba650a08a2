"""Small-oscillation analysis of a model about an equilibrium: natural frequencies and
mode shapes from the numerically linearised right-hand side.

At rest, ``d(qddot)/dq`` of the nonlinear model is minus the mass-normalised stiffness
``M^-1 K`` (damping does not enter a derivative taken at zero velocity). Its
eigenvalues are ``omega^2``. The derivative is taken by coloured central differences
(:class:`tetherdyn.numerics.differences.SparseDifferentiator`) with steps scaled by the element
length, so lateral coordinates that are zero at equilibrium get a sensible step.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tetherdyn.numerics.differences import SparseDifferentiator

AXES = {"x": 0, "y": 1, "z": 2}


@dataclass(frozen=True)
class Modes:
    """Natural modes along one axis: ``omega`` [rad/s] ascending, ``shapes`` (count, n_nodes)
    displacements of every node along the axis (0 at driven nodes), each scaled so that its
    largest |value| is +1."""

    omega: np.ndarray
    shapes: np.ndarray
    nodes: np.ndarray  # node indices that move along the axis

    @property
    def frequency(self) -> np.ndarray:
        """Natural frequencies [Hz]."""
        return self.omega / (2.0 * np.pi)


def mass_normalised_stiffness(model, q_eq: np.ndarray, dofs: np.ndarray | None = None,
                              rel_step: float = 1e-6) -> np.ndarray:
    """Dense ``M^-1 K = -d(qddot)/dq`` [1/s^2] at the rest state ``[q_eq, 0]``, restricted to
    the coordinates ``dofs`` (indices into q; default all): rows and columns in that order."""
    nd = model.n_dof
    rest = np.zeros(2 * nd)
    out = np.empty(2 * nd)

    def acceleration(q):
        rest[:nd] = q
        return model.rhs_into(0.0, rest, out)[nd:]

    return _restricted_derivative(model, acceleration, q_eq, dofs, rel_step)


def static_stiffness(model, q_eq: np.ndarray, dofs: np.ndarray | None = None,
                     rel_step: float = 1e-6) -> np.ndarray:
    """Dense stiffness ``K = -d(static force)/dq`` [N/m] at ``q_eq``, restricted to ``dofs``."""
    return _restricted_derivative(model, model.static_forces, q_eq, dofs, rel_step)


def _restricted_derivative(model, fun, q_eq, dofs, rel_step) -> np.ndarray:
    """-d fun[dofs] / d q[dofs] by coloured central differences, steps ~ rel_step x element length."""
    nd = model.n_dof
    dofs = np.arange(nd) if dofs is None else np.asarray(dofs)
    pattern = model.jacobian_sparsity()[nd:, :nd][dofs][:, dofs]
    scale = np.full(dofs.size, float(model.tether.element_length))
    q = np.array(q_eq, float)
    base = q.copy()

    def restricted(x):
        q[:] = base
        q[dofs] = x
        return fun(q)[dofs]

    jac = SparseDifferentiator(pattern, scale, rel_step=rel_step)(restricted, base[dofs])
    return -jac.toarray()


def axis_modes(model, q_eq: np.ndarray, axis: str, count: int, rel_step: float = 1e-6) -> Modes:
    """The ``count`` lowest modes of the coordinates along ``axis`` ('x', 'y' or 'z').

    Valid where that axis decouples from the others at first order (a straight vertical
    equilibrium for 'x' and 'y'; for 'z' a vertical line as well).
    """
    a = AXES[axis]
    moving = np.nonzero(model.dof[:, a] >= 0)[0]
    stiffness = mass_normalised_stiffness(model, q_eq, model.dof[moving, a], rel_step)
    values, vectors = np.linalg.eig(stiffness)
    order = np.argsort(values.real)[:count]
    omega = np.sqrt(np.maximum(values.real[order], 0.0))
    shapes = np.zeros((len(order), model.n_nodes))
    for k, col in enumerate(order):
        vec = vectors[:, col].real
        shapes[k, moving] = vec / vec[np.argmax(np.abs(vec))]
    return Modes(omega=omega, shapes=shapes, nodes=moving)
