"""The node mass matrix of the lumped tether (DESIGN §3): one kernel for the right-hand
side, the integrator's Jacobian, the chain model and the tangent matrices.

Node i carries its lumped mass m_i (tether share, balloon or ship), an isotropic extra
mass (the balloon's added mass at the top node) and half of the normal-only added mass
m_a,j = Ca rho A_out l_j of each adjacent element j, with unit vector e_j::

    M_i = (m_i + extra) I + sum_j 1/2 m_a,j (I - e_j e_j^T)

Driven axes of a node get a unit row and column (they have no acceleration to solve for).
"""
from __future__ import annotations

from numba import njit


@njit(cache=True, inline="always")
def node_mass_entries(m, extra, lo, e0, e1, e2, hi, h0, h1, h2, act0, act1, act2):
    """The six entries (m00, m01, m02, m11, m12, m22) [kg] of a node's mass matrix
    (m + extra) I + lo/2 (I - e e^T) + hi/2 (I - h h^T), driven axes as unit rows.

    ``lo, hi`` are the normal added masses of the elements below and above the node, with
    unit vectors e and h; ``act*`` tell which axes are free.
    """
    d = m + extra + 0.5 * lo + 0.5 * hi
    m00 = d - 0.5 * (lo * e0 * e0 + hi * h0 * h0)
    m11 = d - 0.5 * (lo * e1 * e1 + hi * h1 * h1)
    m22 = d - 0.5 * (lo * e2 * e2 + hi * h2 * h2)
    m01 = -0.5 * (lo * e0 * e1 + hi * h0 * h1)
    m02 = -0.5 * (lo * e0 * e2 + hi * h0 * h2)
    m12 = -0.5 * (lo * e1 * e2 + hi * h1 * h2)
    if not act0:
        m00, m01, m02 = 1.0, 0.0, 0.0
    if not act1:
        m11, m01, m12 = 1.0, 0.0, 0.0
    if not act2:
        m22, m02, m12 = 1.0, 0.0, 0.0
    return m00, m01, m02, m11, m12, m22


@njit(cache=True, inline="always")
def mass_cofactors(m00, m01, m02, m11, m12, m22):
    """Cofactors and determinant of the symmetric 3x3 matrix with these entries [kg]:
    (c00, c01, c02, c11, c12, c22, det); its inverse is the cofactor matrix over det."""
    c00 = m11 * m22 - m12 * m12
    c01 = m12 * m02 - m01 * m22
    c02 = m01 * m12 - m11 * m02
    det = m00 * c00 + m01 * c01 + m02 * c02
    return c00, c01, c02, m00 * m22 - m02 * m02, m01 * m02 - m00 * m12, m00 * m11 - m01 * m01, det


@njit(cache=True, inline="always")
def node_mass_cofactors(m, extra, lo, e0, e1, e2, hi, h0, h1, h2, act0, act1, act2):
    """Cofactors and determinant of :func:`node_mass_entries` (:func:`mass_cofactors`)."""
    m00, m01, m02, m11, m12, m22 = node_mass_entries(m, extra, lo, e0, e1, e2, hi, h0, h1, h2,
                                                     act0, act1, act2)
    return mass_cofactors(m00, m01, m02, m11, m12, m22)


@njit(cache=True, inline="always")
def node_terms(i, node_mass, added, unit, top_extra):
    """The arguments of :func:`node_mass_entries` for node i of a tether with nodes
    0..top: (m, extra, lo, e0, e1, e2, hi, h0, h1, h2), from the per-node masses
    ``node_mass`` [kg], the per-element normal added masses ``added`` [kg], the element
    unit vectors ``unit`` and the top node's isotropic extra mass ``top_extra`` [kg]."""
    top = node_mass.shape[0] - 1
    extra = top_extra if i == top else 0.0
    lo = added[i - 1] if i > 0 else 0.0
    hi = added[i] if i < top else 0.0
    jl = i - 1 if i > 0 else 0
    jh = i if i < top else top - 1
    return (node_mass[i], extra, lo, unit[jl, 0], unit[jl, 1], unit[jl, 2], hi, unit[jh, 0],
            unit[jh, 1], unit[jh, 2])


@njit(cache=True, inline="always")
def solve_entries(m00, m01, m02, m11, m12, m22, f0, f1, f2):
    """The accelerations (a0, a1, a2) [m/s^2] of the symmetric mass matrix with these
    entries [kg] under the force f [N] (Cramer's rule)."""
    c00, c01, c02, c11, c12, c22, det = mass_cofactors(m00, m01, m02, m11, m12, m22)
    inv = 1.0 / det
    return ((c00 * f0 + c01 * f1 + c02 * f2) * inv,
            (c01 * f0 + c11 * f1 + c12 * f2) * inv,
            (c02 * f0 + c12 * f1 + c22 * f2) * inv)


@njit(cache=True, inline="always")
def free_force(f0, f1, f2, act0, act1, act2):
    """The force [N] with its driven axes (``act*`` false) set to zero."""
    return (f0 if act0 else 0.0), (f1 if act1 else 0.0), (f2 if act2 else 0.0)


@njit(cache=True, inline="always")
def node_acceleration(m, extra, lo, e0, e1, e2, hi, h0, h1, h2, f0, f1, f2, act0, act1, act2):
    """Solve the node's mass matrix (:func:`node_mass_entries`) for the accelerations
    (a0, a1, a2) [m/s^2] under the force f [N] (zero on driven axes); f/m directly when
    there is no added mass."""
    f0, f1, f2 = free_force(f0, f1, f2, act0, act1, act2)
    if lo == 0.0 and hi == 0.0:
        mm = m + extra
        return f0 / mm, f1 / mm, f2 / mm
    m00, m01, m02, m11, m12, m22 = node_mass_entries(m, extra, lo, e0, e1, e2, hi, h0, h1, h2,
                                                     act0, act1, act2)
    return solve_entries(m00, m01, m02, m11, m12, m22, f0, f1, f2)


@njit(cache=True, inline="always")
def inverse_entries(m00, m01, m02, m11, m12, m22, act0, act1, act2, out):
    """The inverse [1/kg] of the symmetric mass matrix with these entries into ``out``
    (3x3); the rows and columns of driven axes are zero (no force acts through them)."""
    c00, c01, c02, c11, c12, c22, det = mass_cofactors(m00, m01, m02, m11, m12, m22)
    inv = 1.0 / det
    out[0, 0], out[0, 1], out[0, 2] = c00 * inv, c01 * inv, c02 * inv
    out[1, 0], out[1, 1], out[1, 2] = c01 * inv, c11 * inv, c12 * inv
    out[2, 0], out[2, 1], out[2, 2] = c02 * inv, c12 * inv, c22 * inv
    act = (act0, act1, act2)
    for a in range(3):
        if not act[a]:
            for q in range(3):
                out[q, a] = 0.0
                out[a, q] = 0.0


@njit(cache=True, inline="always")
def node_mass_inverse(m, extra, lo, e0, e1, e2, hi, h0, h1, h2, act0, act1, act2, out):
    """M^-1 [1/kg] of :func:`node_mass_entries` into ``out`` (:func:`inverse_entries`)."""
    m00, m01, m02, m11, m12, m22 = node_mass_entries(m, extra, lo, e0, e1, e2, hi, h0, h1, h2,
                                                     act0, act1, act2)
    inverse_entries(m00, m01, m02, m11, m12, m22, act0, act1, act2, out)


@njit(cache=True)
def mass_blocks(node_mass, added, unit, top_extra, out):
    """Every node's full 3x3 mass matrix [kg] (all axes free) into ``out`` (n_nodes, 3, 3)."""
    for i in range(node_mass.shape[0]):
        m, extra, lo, e0, e1, e2, hi, h0, h1, h2 = node_terms(i, node_mass, added, unit, top_extra)
        m00, m01, m02, m11, m12, m22 = node_mass_entries(m, extra, lo, e0, e1, e2, hi, h0, h1,
                                                         h2, True, True, True)
        out[i, 0, 0], out[i, 0, 1], out[i, 0, 2] = m00, m01, m02
        out[i, 1, 0], out[i, 1, 1], out[i, 1, 2] = m01, m11, m12
        out[i, 2, 0], out[i, 2, 1], out[i, 2, 2] = m02, m12, m22
