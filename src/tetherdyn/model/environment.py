"""A scenario's ``[environment]`` as the environment layer's records: the atmosphere
(:class:`~tetherdyn.environment.atmosphere.Atmosphere`) and the wind field
(:class:`~tetherdyn.environment.wind.WindField`, arrays laid out in :mod:`tetherdyn.environment.wind`).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from tetherdyn.environment.atmosphere import Atmosphere
from tetherdyn.environment.wind import (
    AXIS_CODES,
    GUST_CODES,
    WIND_POWER,
    WindField,
    read_wind_csv,
    resolve_wind_table,
)
from tetherdyn.scenarios.schema.environment import Environment, Gust, PowerLawWind, UniformWind


def atmosphere_of(env: Environment) -> Atmosphere:
    """The atmosphere of ``[environment]``: its kind, constant density [kg/m^3] and dT [K]."""
    return Atmosphere(env.atmosphere.value, env.air_density, env.temperature_offset)


def gust_row(gust: Gust) -> list[float]:
    """One row of ``WindField.gusts``: shape and axis codes, amplitude [m/s], start and
    duration [s], altitude band [m] (unbounded when not given), taper [m]."""
    z_lo, z_hi = gust.altitude if gust.altitude is not None else (-math.inf, math.inf)
    return [GUST_CODES[gust.shape.value], AXIS_CODES[gust.axis.value], gust.amplitude,
            gust.start, gust.duration, z_lo, z_hi, gust.taper]


def wind_field_of(env: Environment, base_dir: Path | None = None) -> WindField:
    """The wind of ``[environment]``: steady profile (uniform, power law or a CSV table,
    ``base_dir`` resolving a relative file) times ``wind_scale``, plus the gusts."""
    wind = env.wind
    spec = np.zeros(6)
    spec[1] = env.wind_scale
    if isinstance(wind, UniformWind):
        table = np.array([[0.0, wind.speed, math.radians(wind.direction_deg)]])
    elif isinstance(wind, PowerLawWind):
        spec[0] = WIND_POWER
        spec[2:] = (wind.reference_speed, wind.reference_altitude, wind.exponent,
                    math.radians(wind.direction_deg))
        table = np.zeros((0, 3))
    else:
        table = read_wind_csv(resolve_wind_table(wind.file, base_dir))
    gusts = np.array([gust_row(g) for g in env.gusts]).reshape(-1, 8)
    return WindField(spec, table, gusts)
