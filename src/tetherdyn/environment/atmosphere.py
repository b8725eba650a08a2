"""US Standard Atmosphere 1976 (geometric altitude) and a constant-density option.

The standard is defined in geopotential altitude ``H``; every function here takes the
geometric altitude ``z`` [m] and converts it with ``H = r0 z / (r0 + z)``. The seven
layers of the standard reach ``H = 84.852 km'`` (``z = 86 km``). Below sea level the
troposphere law is continued (meaningful down to about -5 km) and above 86 km the last
layer's law is continued; neither extension is part of the standard.

Temperature offset ``dT`` [K]: the temperature is ``T_std(z) + dT`` while the pressure
stays the standard one, ``p_std(z)`` (the hydrostatic law integrated with the standard
temperature). The density follows from the gas law with the shifted temperature,
``rho = p_std / (R (T_std + dT))``. This is the convention of ``fluids.ATMOSPHERE_1976``
and of "hot/cold day" tables: a warm day is less dense at every altitude.

Above 80 km the temperature returned is the molecular-scale temperature of the standard;
the kinetic temperature is lower by at most 0.04 % at 86 km. Pressure and density are
exact there.

Numba kernels (``ussa1976``, ``air_density``) work on scalars for the right-hand side and
are inlined into their callers (``inline="always"``: the tether calls them per element);
the :class:`Atmosphere` class gives vectorised numpy access for everything else.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

G0 = 9.80665  # m/s^2, standard gravity
R_STAR = 8314.32  # J/(kmol K), universal gas constant of the standard
M_AIR = 28.9644  # kg/kmol, sea-level mean molar mass of air
R_AIR = R_STAR / M_AIR  # J/(kg K), = 287.053
R_EARTH = 6356766.0  # m, radius for the geopotential conversion
GAMMA = 1.4  # ratio of specific heats of air
SUTHERLAND_BETA = 1.458e-6  # kg/(m s K^0.5)
SUTHERLAND_S = 110.4  # K
GAS_MOLAR_MASS = {"helium": 4.002602, "hydrogen": 2.01588}  # kg/kmol

ATM_USSA1976 = 0  # ``atm[0]`` code: US Standard Atmosphere 1976
ATM_CONSTANT = 1  # ``atm[0]`` code: constant density ``atm[1]``
ATMOSPHERE_CODES = {"ussa1976": ATM_USSA1976, "constant": ATM_CONSTANT}  # environment.atmosphere

CONSTANT_TEMPERATURE = 288.15  # K, temperature of the constant atmosphere
CONSTANT_PRESSURE = 101325.0  # Pa, pressure of the constant atmosphere

# Layer bases in geopotential altitude [m'] and lapse rates [K/m'] (USSA-1976 table 4).
_H_BASE = np.array([0.0, 11000.0, 20000.0, 32000.0, 47000.0, 51000.0, 71000.0])
_LAPSE = np.array([-6.5e-3, 0.0, 1.0e-3, 2.8e-3, 0.0, -2.8e-3, -2.0e-3])


def _layer_bases() -> tuple[np.ndarray, np.ndarray]:
    """Base temperatures [K] and pressures [Pa] of the layers, from the sea-level values."""
    t_base = np.empty(_H_BASE.size)
    p_base = np.empty(_H_BASE.size)
    t_base[0], p_base[0] = 288.15, 101325.0
    for i in range(1, _H_BASE.size):
        dh = _H_BASE[i] - _H_BASE[i - 1]
        tb, lapse = t_base[i - 1], _LAPSE[i - 1]
        t_base[i] = tb + lapse * dh
        if lapse == 0.0:
            p_base[i] = p_base[i - 1] * math.exp(-G0 * dh / (R_AIR * tb))
        else:
            p_base[i] = p_base[i - 1] * (tb / t_base[i]) ** (G0 / (R_AIR * lapse))
    return t_base, p_base


_T_BASE, _P_BASE = _layer_bases()
# Exponent g0/(R L) of the gradient-layer pressure law (unused, 0, in isothermal layers).
_P_EXPONENT = np.array([G0 / (R_AIR * lap) if lap != 0.0 else 0.0 for lap in _LAPSE])
_N_LAYERS = _H_BASE.size


@njit(cache=True, inline="always")
def ussa1976(z, dT):
    """USSA-1976 at geometric altitude ``z`` [m] with temperature offset ``dT`` [K].

    Returns ``(T [K], p [Pa], rho [kg/m^3])``; see the module docstring for ``dT``.
    """
    h = R_EARTH * z / (R_EARTH + z)
    i = 0
    while i < _N_LAYERS - 1 and h >= _H_BASE[i + 1]:
        i += 1
    tb = _T_BASE[i]
    dh = h - _H_BASE[i]
    lapse = _LAPSE[i]
    if lapse == 0.0:
        t = tb
        p = _P_BASE[i] * math.exp(-G0 * dh / (R_AIR * tb))
    else:
        t = tb + lapse * dh
        p = _P_BASE[i] * (tb / t) ** _P_EXPONENT[i]
    t += dT
    return t, p, p / (R_AIR * t)


@njit(cache=True, inline="always")
def air_density(z, atm):
    """Air density [kg/m^3] at geometric altitude ``z`` [m].

    ``atm`` = float64[3] ``[kind, constant_density, dT]`` with kind ``ATM_USSA1976``
    or ``ATM_CONSTANT`` (see :attr:`Atmosphere.params`).
    """
    if atm[0] == ATM_CONSTANT:
        return atm[1]
    return ussa1976(z, atm[2])[2]


@njit(cache=True, inline="always")
def air_density_and_gradient(z, atm):
    """(rho [kg/m^3], d rho / dz [kg/m^4]) at geometric altitude ``z`` [m]: the density of
    :func:`air_density` (the same value) and its gradient, for the Jacobian of the
    right-hand side (its load blocks need both at every element).

    In every layer dp/dH = -g0 p / (R T_std) (hydrostatic) and dT/dH = lapse, so with
    rho = p / (R (T_std + dT)): d rho/dH = rho (-g0 / (R T_std) - lapse / (T_std + dT)),
    and dH/dz = (r0 / (r0 + z))^2. At a layer base the layer above is used (as
    :func:`ussa1976`). The constant atmosphere: (its density, 0).
    """
    if atm[0] == ATM_CONSTANT:
        return atm[1], 0.0
    h = R_EARTH * z / (R_EARTH + z)
    i = 0
    while i < _N_LAYERS - 1 and h >= _H_BASE[i + 1]:
        i += 1
    lapse = _LAPSE[i]
    t_std = _T_BASE[i] + lapse * (h - _H_BASE[i])
    rho = ussa1976(z, atm[2])[2]
    dh_dz = (R_EARTH / (R_EARTH + z)) ** 2
    return rho, rho * (-G0 / (R_AIR * t_std) - lapse / (t_std + atm[2])) * dh_dz


@njit(cache=True)
def _state_many(z, atm, t_out, p_out, rho_out):
    """Fill ``t_out, p_out, rho_out`` for every altitude of the 1-D array ``z``."""
    for k in range(z.size):
        if atm[0] == ATM_CONSTANT:
            t_out[k], p_out[k], rho_out[k] = CONSTANT_TEMPERATURE, CONSTANT_PRESSURE, atm[1]
        else:
            t_out[k], p_out[k], rho_out[k] = ussa1976(z[k], atm[2])


class Atmosphere:
    """Air properties against geometric altitude.

    ``kind`` is ``"ussa1976"`` (with ``temperature_offset`` dT [K]) or ``"constant"``.
    The constant atmosphere has density ``constant_density`` [kg/m^3] at every altitude
    and the sea-level temperature 288.15 K and pressure 101325 Pa, which set its
    viscosity, speed of sound and lift-gas density; dT does not apply to it.

    ``params`` is the float64[3] array ``[kind code, constant_density, dT]`` that the
    numba kernel :func:`air_density` takes.
    """

    def __init__(
        self,
        kind: str = "ussa1976",
        constant_density: float = 1.225,
        temperature_offset: float = 0.0,
    ) -> None:
        kind = str(getattr(kind, "value", kind))
        if kind not in ATMOSPHERE_CODES:
            raise ValueError(f"atmosphere kind {kind!r}: one of {sorted(ATMOSPHERE_CODES)}")
        self.kind = kind
        code = ATMOSPHERE_CODES[kind]
        self.params = np.array([code, constant_density, temperature_offset], dtype=np.float64)

    def __repr__(self) -> str:
        return (
            f"Atmosphere(kind={self.kind!r}, constant_density={self.params[1]!r}, "
            f"temperature_offset={self.params[2]!r})"
        )

    def _state(self, z) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        if isinstance(z, (float, int, np.floating, np.integer)):  # scalar fast path
            if self.params[0] == ATM_CONSTANT:
                return (np.float64(CONSTANT_TEMPERATURE), np.float64(CONSTANT_PRESSURE),
                        np.float64(self.params[1]))
            t, p, rho = ussa1976(float(z), float(self.params[2]))
            return np.float64(t), np.float64(p), np.float64(rho)
        z = np.asarray(z, dtype=np.float64)
        flat = np.ascontiguousarray(z).ravel()
        t, p, rho = (np.empty(flat.size) for _ in range(3))
        _state_many(flat, self.params, t, p, rho)
        return tuple(a.reshape(z.shape)[()] for a in (t, p, rho))

    def temperature(self, z):
        """Temperature [K] at geometric altitude ``z`` [m] (scalar or array)."""
        return self._state(z)[0]

    def pressure(self, z):
        """Pressure [Pa] at geometric altitude ``z`` [m]."""
        return self._state(z)[1]

    def density(self, z):
        """Air density [kg/m^3] at geometric altitude ``z`` [m]."""
        return self._state(z)[2]

    def dynamic_viscosity(self, z):
        """Dynamic viscosity [Pa s] at ``z`` [m], Sutherland's law."""
        t = self.temperature(z)
        return SUTHERLAND_BETA * t**1.5 / (t + SUTHERLAND_S)

    def speed_of_sound(self, z):
        """Speed of sound [m/s] at ``z`` [m], ``sqrt(gamma R T)``."""
        return np.sqrt(GAMMA * R_AIR * self.temperature(z))

    def gas_density(self, gas: str, z):
        """Density [kg/m^3] of lift gas ``"helium"`` or ``"hydrogen"`` at ``z`` [m].

        Ideal gas at the pressure and temperature of the surrounding air (no
        superpressure, no superheat).
        """
        name = getattr(gas, "value", gas)
        if name not in GAS_MOLAR_MASS:
            raise ValueError(f"gas = {name!r}: allowed are {sorted(GAS_MOLAR_MASS)}")
        t, p, _ = self._state(z)
        return p * GAS_MOLAR_MASS[name] / (R_STAR * t)
