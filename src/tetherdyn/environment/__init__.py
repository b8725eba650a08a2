"""Environment: the atmosphere (USSA-1976) and the wind (steady profiles and gusts).

Python classes for setting up and inspecting, numba kernels for the right-hand side.
"""
from tetherdyn.environment.atmosphere import (
    ATM_CONSTANT,
    ATM_USSA1976,
    Atmosphere,
    air_density,
    ussa1976,
)
from tetherdyn.environment.wind import (
    GUST_ONE_MINUS_COSINE,
    GUST_RAMP,
    GUST_STEP,
    WIND_POWER,
    WIND_TABLE,
    WindField,
    builtin_wind_tables,
    read_wind_csv,
    resolve_wind_table,
    steady_wind,
    wind_acceleration,
    wind_velocity,
)

__all__ = [
    "ATM_CONSTANT",
    "ATM_USSA1976",
    "Atmosphere",
    "air_density",
    "ussa1976",
    "GUST_ONE_MINUS_COSINE",
    "GUST_RAMP",
    "GUST_STEP",
    "WIND_POWER",
    "WIND_TABLE",
    "WindField",
    "builtin_wind_tables",
    "read_wind_csv",
    "resolve_wind_table",
    "steady_wind",
    "wind_acceleration",
    "wind_velocity",
]
