"""Forces on a spherical balloon lumped at the top node (DESIGN §3, thesis eq. 2.1).

``balloon`` is a :class:`~tetherdyn.physics.records.BalloonParams`, ``air`` an
:class:`~tetherdyn.physics.records.Air`.
"""
from __future__ import annotations

import math

from numba import njit

from tetherdyn.environment.atmosphere import air_density, air_density_and_gradient
from tetherdyn.environment.wind import air_rate_xyz, air_shear_xyz, air_wind_xyz


@njit(cache=True, inline="always")
def balloon_forces(t, r, v, balloon, air, wind_out, dwdt, force):
    """Add buoyancy, weight, drag and fluid-inertia force at the balloon; return its added mass.

    Buoyancy rho(z) V g e_z; weight -m g e_z; drag 1/2 rho Cd A |w - v| (w - v);
    in an accelerating wind rho V (1 + Ca) dw/dt (Froude-Krylov plus added-mass
    part). Added mass Ca rho(z) V [kg] is returned for the mass matrix.
    """
    rho = air_density(r[2], air.atm)
    g = balloon.gravity
    vol = balloon.volume
    wx, wy, wz = air_wind_xyz(r[2], t, air)
    wind_out[0] = wx
    wind_out[1] = wy
    wind_out[2] = wz
    ux = wind_out[0] - v[0]
    uy = wind_out[1] - v[1]
    uz = wind_out[2] - v[2]
    q = 0.5 * rho * balloon.cd * balloon.area * math.sqrt(ux * ux + uy * uy + uz * uz)
    force[0] += q * ux
    force[1] += q * uy
    force[2] += q * uz + (rho * vol - balloon.mass) * g
    if balloon.fluid_inertia:
        ax, ay, az = air_rate_xyz(r[2], t, air)
        dwdt[0] = ax
        dwdt[1] = ay
        dwdt[2] = az
        f = fluid_inertia_mass(rho, balloon)
        force[0] += f * dwdt[0]
        force[1] += f * dwdt[1]
        force[2] += f * dwdt[2]
    return balloon_added_mass(rho, balloon)


@njit(cache=True, inline="always")
def balloon_added_mass(rho, balloon):
    """Added mass Ca rho V [kg] of the balloon in air of density ``rho`` [kg/m^3]."""
    return balloon.ca * rho * balloon.volume


@njit(cache=True, inline="always")
def fluid_inertia_mass(rho, balloon):
    """rho V (1 + Ca) [kg]: the force on the balloon per unit wind acceleration
    (Froude-Krylov plus added-mass part)."""
    return rho * balloon.volume * (1.0 + balloon.ca)


@njit(cache=True, inline="always")
def balloon_blocks(t, r, v, balloon, air, wind, dwdt, du, dz):
    """Derivative blocks of :func:`balloon_forces` at the state of the last evaluation
    (``wind``, ``dwdt`` the balloon's wind and wind acceleration written there).

    ``du`` = dF/du of the drag with u = w - v: kd (|u| I + u u^T / |u|), kd = 1/2 rho Cd A
    (d F / d v = -du); ``dz`` = dF/dz: density gradient of drag and buoyancy, wind shear,
    and with fluid inertia d/dz of rho V (1 + Ca) dw/dt.
    """
    z = r[2]
    rho, drho = air_density_and_gradient(z, air.atm)
    s0, s1, s2 = air_shear_xyz(z, t, air, False)
    vol = balloon.volume
    kd = 0.5 * rho * balloon.cd * balloon.area
    u0 = wind[0] - v[0]
    u1 = wind[1] - v[1]
    u2 = wind[2] - v[2]
    um = math.sqrt(u0 * u0 + u1 * u1 + u2 * u2)
    inv_um = 1.0 / um if um > 0.0 else 0.0
    for a in range(3):
        ua = u0 if a == 0 else (u1 if a == 1 else u2)
        for b in range(3):
            ub = u0 if b == 0 else (u1 if b == 1 else u2)
            du[a, b] = kd * ((um if a == b else 0.0) + ua * ub * inv_um)
    ratio = drho / rho if rho > 0.0 else 0.0
    dz[0] = kd * um * u0 * ratio + du[0, 0] * s0 + du[0, 1] * s1 + du[0, 2] * s2
    dz[1] = kd * um * u1 * ratio + du[1, 0] * s0 + du[1, 1] * s1 + du[1, 2] * s2
    dz[2] = kd * um * u2 * ratio + du[2, 0] * s0 + du[2, 1] * s1 + du[2, 2] * s2
    dz[2] += drho * vol * balloon.gravity
    if balloon.fluid_inertia:
        q0, q1, q2 = air_shear_xyz(z, t, air, True)
        fi = vol * (1.0 + balloon.ca)
        dz[0] += fi * (drho * dwdt[0] + rho * q0)
        dz[1] += fi * (drho * dwdt[1] + rho * q1)
        dz[2] += fi * (drho * dwdt[2] + rho * q2)
