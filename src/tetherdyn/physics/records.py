"""Named records the compiled kernels take (numba-friendly ``NamedTuple``s of arrays and
floats): parameters apart from the state and the workspace.

Built by :meth:`tetherdyn.model.extensible.TetherModel.kernel_args`; fields are read by name inside
the kernels (``tether.outer_diameter``, ``balloon.cd``), never by position. SI units throughout.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np


class TetherParams(NamedTuple):
    """The tether's per-element constants and its distributed-load coefficients.

    Filled by field name (:func:`tetherdyn.model.extensible.tether_params`): a field named
    like a key of the scenario's ``tether`` table (or a field of
    :class:`~tetherdyn.model.parameters.TetherProperties`) gets its value with no other code.
    """

    l0: np.ndarray  # (N,) unstretched element lengths l_j [m]
    k: np.ndarray  # (N,) element stiffness k_j = EA / l_j [N/m] (eq. 3.3)
    c: np.ndarray  # (N,) element damping c_j = BA / l_j [N s/m] (eq. 3.7)
    kb: np.ndarray  # (N+1,) rotational stiffness k_b per node [N m/rad] (0 at the ends)
    slack: bool  # elements shorter than l_j carry no force
    mass_per_length: float  # mu [kg/m]
    outer_diameter: float  # d [m]
    drag_coefficient: float  # normal drag coefficient Cd [-]
    tangential_drag_coefficient: float  # skin friction Cd_t [-]
    added_mass_coefficient: float  # normal added mass Ca [-]
    lift_coefficient: float  # cross-flow lift C_L [-] (0: none), physics.tether.distributed_loads
    buoyancy: bool  # the line displaces air
    gravity: float  # g [m/s^2]


class BalloonParams(NamedTuple):
    """A spherical balloon lumped at the top node (all zero when there is none)."""

    volume: float  # V [m^3]
    area: float  # frontal area A [m^2]
    mass: float  # structure + gas [kg]
    cd: float  # drag coefficient [-]
    ca: float  # added-mass coefficient [-]
    fluid_inertia: bool  # the force rho V (1 + Ca) dw/dt of an accelerating wind
    gravity: float  # g [m/s^2]


class ShipParams(NamedTuple):
    """A surface vessel at the base (:mod:`tetherdyn.physics.ship`): water resistance, the
    anisotropic part of its mass and, for the motion input, its DP position loop.

    Each horizontal 2x2 quantity X is stored as its sway value X_w and the surge excess
    dX = X_u - X_w along the surge axis h = (hx, hy): X = X_w I + dX h h^T. An isotropic
    ship (every dX = 0) gives today's isotropic point mass exactly.
    """

    linear: float  # c1 (sway) [N s/m]
    quadratic: float  # c2 (sway) [N s^2/m^2]
    hx: float = 1.0  # surge axis, unit vector (hx, hy) [-]
    hy: float = 0.0
    linear_surge: float = 0.0  # dc1 = c1_surge - c1_sway [N s/m]
    quadratic_surge: float = 0.0  # dc2 [N s^2/m^2]
    mass_surge: float = 0.0  # dM = added_mass_surge - added_mass_sway [kg]
    dp: bool = False  # the DP loop acts (input = "motion")
    mass: float = 0.0  # M_w: ship mass + sway added mass, for the DP loop [kg]
    omega: float = 0.0  # DP natural frequency [rad/s]
    zeta: float = 0.0  # DP damping ratio [-]
    max_surge: float = 0.0  # DP thrust limit of the surge thruster group [N] (inf: none)
    max_sway: float = 0.0  # and of the sway group [N]


class Nodes(NamedTuple):
    """Node masses and the state layout: free coordinates and driven (kinematic) nodes."""

    dof: np.ndarray  # (N+1, 3) int64: index into q, or -1 for a driven coordinate
    mass: np.ndarray  # (N+1,) lumped mass per node [kg] (tether share + balloon / ship)
    kin_node: np.ndarray  # (k,) int64 driven nodes
    kin_source: np.ndarray  # (k,) int64: 0 moves with the base, 1 fixed in space
    kin_offset: np.ndarray  # (k, 3) offset from the base, or the fixed position [m]
    motion: np.ndarray  # the base motion encoding (:mod:`tetherdyn.physics.base`)
    motion_table: np.ndarray  # (m, 4) rows (t, x, y, z) of a tabulated base motion


class Air(NamedTuple):
    """Atmosphere and wind as the environment kernels encode them."""

    atm: np.ndarray  # float64[3] (:attr:`tetherdyn.environment.atmosphere.Atmosphere.params`)
    wind_spec: np.ndarray  # float64[6] (:mod:`tetherdyn.environment.wind`)
    wind_table: np.ndarray  # float64[m, 3]
    gusts: np.ndarray  # float64[g, 8]
    turbulence_grid: np.ndarray  # float64[6] (:mod:`tetherdyn.environment.turbulence`)
    turbulence: np.ndarray  # float64[n_t + 2, n_z, 3] spline coefficients, empty without turbulence


class Work(NamedTuple):
    """Arrays the right-hand side overwrites; on return they describe the evaluated state."""

    r: np.ndarray  # (N+1, 3) node positions [m]
    v: np.ndarray  # (N+1, 3) node velocities [m/s]
    force: np.ndarray  # (N+1, 3) net node force without the ship's water and thrust [N]
    length: np.ndarray  # (N,) element lengths [m]
    unit: np.ndarray  # (N, 3) element unit vectors
    tension: np.ndarray  # (N,) element tensions [N]
    moment: np.ndarray  # (N+1,) bending moments [N m]
    wind: np.ndarray  # (N, 3) wind at the element midpoints [m/s]
    added: np.ndarray  # (N,) normal added mass of each element [kg]
    balloon_wind: np.ndarray  # (3,) wind at the balloon [m/s]
    dwdt: np.ndarray  # (3,) wind acceleration at the balloon [m/s^2]


class KernelArgs(NamedTuple):
    """Everything :func:`tetherdyn.model.extensible.evaluate` needs besides (t, y)."""

    nodes: Nodes
    tether: TetherParams
    has_balloon: bool
    balloon: BalloonParams
    is_ship: bool
    ship: ShipParams
    air: Air
    thrust: np.ndarray  # (3,) the ship's thrust [N] (an input, updated in place); DP: its bias
    reference: np.ndarray  # (7,) DP reference (t_k, x, y, vx, vy, ax, ay) (physics/ship.py)
    work: Work
