"""Steady wind profiles and discrete gusts, encoded as arrays for numba kernels.

The wind is the velocity of the air [m/s] in the inertial frame (z up). A steady
profile of speed ``U(z)`` and direction ``psi(z)`` gives ``(U cos psi, U sin psi, 0)``;
``psi`` [rad] turns from +x towards +y and names the direction the air moves to.
Gusts add to one component each.

Encoding (all float64):

``wind_spec[6] = [kind, scale, u_ref, z_ref, exponent, direction]``
    ``kind`` is ``WIND_TABLE`` (profile from ``wind_table``; a uniform wind is a
    one-row table) or ``WIND_POWER`` (``U = u_ref (z/z_ref)**exponent`` for z > 0,
    0 for z <= 0, direction ``direction`` [rad]; the other entries are unused by a
    table). ``scale`` multiplies the steady profile, not the gusts.
``wind_table[m, 3]`` rows ``(altitude [m], speed [m/s], direction [rad])``
    Strictly increasing altitudes; speed and direction are interpolated linearly
    and held constant beyond the first and last rows. Directions are interpolated
    as given, so a veer through north must be written unwrapped (350, 370 deg).
``gusts[g, 8]`` rows ``(shape, axis, amplitude, start, duration, z_lo, z_hi, taper)``
    ``shape`` a ``GUST_*`` code, ``axis`` 0/1/2 for x/y/z, amplitude [m/s], start and
    duration [s], altitude band ``[z_lo, z_hi]`` [m] (``-inf, +inf`` for none) with
    cosine tapers of ``taper`` [m] outside it. Time shapes, with ``s = (t - start)/duration``:
    one-minus-cosine ``(1 - cos 2 pi s)/2`` for 0 <= s <= 1, else 0; step
    ``(1 - cos pi s)/2`` rising over 0 <= s <= 1, then 1; ramp ``s`` over 0 <= s <= 1,
    then 1. Band factor: 1 inside the band, ``(1 + cos(pi d/taper))/2`` at a distance
    ``d < taper`` outside it, 0 further away (``taper = 0`` is a sharp edge).
``turbulence_grid[6]``, ``turbulence[n_t + 2, n_z, 3]``
    A generated turbulence field's grid and its spline coefficients
    (:mod:`tetherdyn.environment.turbulence`); an empty ``turbulence`` means none. The
    ``air_*`` kernels add it to the steady wind and the gusts.

The module stays whole (about 500 lines) because the encoding above is defined in one place:
every kernel that reads it and the :class:`WindField` and CSV reader that write it sit beside it.
"""
from __future__ import annotations

import csv
import math
from importlib import resources
from pathlib import Path

import numpy as np
from numba import njit

from tetherdyn.environment.turbulence import (
    NO_COEFFICIENTS,
    NO_GRID,
    TurbulenceField,
    generate,
    grid_altitudes,
    turbulence_rate_xyz,
    turbulence_shear_xyz,
    turbulence_xyz,
)
from tetherdyn.interpolation import segment, segment_slope, segment_value

WIND_TABLE = 0  # wind_spec[0]: tabulated profile (also the uniform wind)
WIND_POWER = 1  # wind_spec[0]: power law

GUST_ONE_MINUS_COSINE = 0  # gusts[:, 0] codes
GUST_STEP = 1
GUST_RAMP = 2

GUST_CODES = {"one-minus-cosine": GUST_ONE_MINUS_COSINE, "step": GUST_STEP, "ramp": GUST_RAMP}
AXIS_CODES = {"x": 0, "y": 1, "z": 2}
_CSV_COLUMNS = ("altitude_m", "speed_m_s", "direction_deg")


# --------------------------------------------------------------------------- kernels
# The ``*_xyz`` helpers return scalars and are inlined into their callers (numba
# ``inline="always"``): the right-hand side calls them once per element, where passing
# arrays to a separate function (reference counting, an output view per element) cost
# more than the arithmetic. The array-writing kernels below keep the public interface.
@njit(cache=True, inline="always")
def _power_speed(z, wind_spec):
    """Unscaled power-law speed u_ref (z / z_ref)**exponent [m/s] (0 at or below z = 0)."""
    if z > 0.0:
        return wind_spec[2] * (z / wind_spec[3]) ** wind_spec[4]
    return 0.0


@njit(cache=True, inline="always")
def steady_wind_xy(z, wind_spec, wind_table):
    """Steady wind ``(u_x, u_y)`` [m/s] at altitude ``z`` [m] (the vertical part is zero)."""
    if wind_spec[0] == WIND_POWER:
        speed = _power_speed(z, wind_spec)
        direction = wind_spec[5]
    else:
        row, frac, inside = segment(wind_table, z)
        speed = segment_value(wind_table, row, frac, inside, 1)
        direction = segment_value(wind_table, row, frac, inside, 2)
    speed *= wind_spec[1]
    if direction == 0.0:
        return speed, 0.0
    return speed * math.cos(direction), speed * math.sin(direction)


@njit(cache=True)
def steady_wind(z, wind_spec, wind_table, out):
    """Write the steady wind [m/s] at altitude ``z`` [m] into ``out`` (float64[3])."""
    ux, uy = steady_wind_xy(z, wind_spec, wind_table)
    out[0] = ux
    out[1] = uy
    out[2] = 0.0


@njit(cache=True, inline="always")
def _band(z, z_lo, z_hi, taper):
    """Altitude factor of a gust band, 0..1."""
    if z < z_lo:
        d = z_lo - z
    elif z > z_hi:
        d = z - z_hi
    else:
        return 1.0
    if d >= taper:
        return 0.0
    return 0.5 * (1.0 + math.cos(math.pi * d / taper))


@njit(cache=True, inline="always")
def _time_shape(shape, t, start, duration):
    """Time factor of a gust and its time derivative [1/s], ``(f, df/dt)``."""
    s = (t - start) / duration
    if shape == GUST_ONE_MINUS_COSINE:
        if s < 0.0 or s > 1.0:
            return 0.0, 0.0
        return (0.5 * (1.0 - math.cos(2.0 * math.pi * s)),
                math.pi / duration * math.sin(2.0 * math.pi * s))
    if s < 0.0:
        return 0.0, 0.0
    if s >= 1.0:
        return 1.0, 0.0
    if shape == GUST_STEP:
        return 0.5 * (1.0 - math.cos(math.pi * s)), 0.5 * math.pi / duration * math.sin(math.pi * s)
    return s, 1.0 / duration  # GUST_RAMP


@njit(cache=True, inline="always")
def gusts_xyz(z, t, gusts, derivative, slope=False):
    """Sum of the gusts (``derivative`` False) or of their time derivatives at ``(z, t)``,
    as ``(x, y, z)`` components [m/s or m/s^2]; with ``slope`` the d/dz of that sum (the
    band tapers' slope) [1/s or 1/s^2]."""
    gx = 0.0
    gy = 0.0
    gz = 0.0
    for k in range(gusts.shape[0]):
        # the time factor first: outside its time window a gust costs one comparison
        f, df = _time_shape(gusts[k, 0], t, gusts[k, 3], gusts[k, 4])
        value = df if derivative else f
        if value == 0.0:
            continue
        if slope:
            b = _band_slope(z, gusts[k, 5], gusts[k, 6], gusts[k, 7])
        else:
            b = _band(z, gusts[k, 5], gusts[k, 6], gusts[k, 7])
        if b == 0.0:
            continue
        add = gusts[k, 2] * b * value
        axis = int(gusts[k, 1])
        if axis == 0:
            gx += add
        elif axis == 1:
            gy += add
        else:
            gz += add
    return gx, gy, gz


@njit(cache=True)
def _add_gusts(z, t, gusts, out, derivative):
    """Add the gusts (``derivative`` False) or their time derivatives to ``out``."""
    gx, gy, gz = gusts_xyz(z, t, gusts, derivative)
    out[0] += gx
    out[1] += gy
    out[2] += gz


@njit(cache=True, inline="always")
def wind_xyz(z, t, wind_spec, wind_table, gusts):
    """Wind ``(u_x, u_y, u_z)`` [m/s] at altitude ``z`` [m] and time ``t`` [s]."""
    ux, uy = steady_wind_xy(z, wind_spec, wind_table)
    if gusts.shape[0] == 0:
        return ux, uy, 0.0
    gx, gy, gz = gusts_xyz(z, t, gusts, False)
    return ux + gx, uy + gy, gz


@njit(cache=True)
def wind_velocity(z, t, wind_spec, wind_table, gusts, out):
    """Write the wind [m/s] at altitude ``z`` [m] and time ``t`` [s] into ``out``."""
    ux, uy, uz = wind_xyz(z, t, wind_spec, wind_table, gusts)
    out[0] = ux
    out[1] = uy
    out[2] = uz


@njit(cache=True)
def wind_acceleration(z, t, gusts, out):
    """Write the partial time derivative of the wind [m/s^2] at fixed ``z`` into ``out``.

    Only the gusts vary in time, so the steady profile does not enter.
    """
    ax, ay, az = gusts_xyz(z, t, gusts, True)
    out[0] = ax
    out[1] = ay
    out[2] = az


@njit(cache=True, inline="always")
def _band_slope(z, z_lo, z_hi, taper):
    """d/dz of :func:`_band` [1/m] (0 inside the band, beyond the taper and at sharp edges)."""
    if z < z_lo:
        d = z_lo - z
        sign = 1.0
    elif z > z_hi:
        d = z - z_hi
        sign = -1.0
    else:
        return 0.0
    if d >= taper:
        return 0.0
    return sign * 0.5 * math.pi / taper * math.sin(math.pi * d / taper)


@njit(cache=True, inline="always")
def wind_shear_xyz(z, t, wind_spec, wind_table, gusts, derivative):
    """d/dz [1/s] of the wind (``derivative`` False) or of its time derivative (True) at
    fixed t, as ``(x, y, z)`` components: the slope of the steady profile (the segment's
    slope in a table, 0 beyond its ends) plus the gusts' band tapers. For the Jacobian."""
    sx = 0.0
    sy = 0.0
    sz = 0.0
    if not derivative:
        if wind_spec[0] == WIND_POWER:
            if z > 0.0:
                ds = wind_spec[4] * _power_speed(z, wind_spec) / z * wind_spec[1]
                sx = ds * math.cos(wind_spec[5])
                sy = ds * math.sin(wind_spec[5])
        else:
            row, frac, inside = segment(wind_table, z)
            if inside:
                speed = segment_value(wind_table, row, frac, inside, 1) * wind_spec[1]
                direction = segment_value(wind_table, row, frac, inside, 2)
                dspeed = segment_slope(wind_table, row, inside, 1) * wind_spec[1]
                ddir = segment_slope(wind_table, row, inside, 2)
                c = math.cos(direction)
                s = math.sin(direction)
                sx = dspeed * c - speed * s * ddir
                sy = dspeed * s + speed * c * ddir
    gx, gy, gz = gusts_xyz(z, t, gusts, derivative, True)
    return sx + gx, sy + gy, sz + gz


@njit(cache=True, inline="always")
def total_wind_xyz(z, t, wind_spec, wind_table, gusts, turbulence_grid, turbulence):
    """:func:`wind_xyz` plus the turbulence (if any) [m/s]."""
    wx, wy, wz = wind_xyz(z, t, wind_spec, wind_table, gusts)
    if turbulence.shape[0] == 0:
        return wx, wy, wz
    tx, ty, tz = turbulence_xyz(z, t, turbulence_grid, turbulence)
    return wx + tx, wy + ty, wz + tz


@njit(cache=True, inline="always")
def total_rate_xyz(z, t, gusts, turbulence_grid, turbulence):
    """Partial time derivative at fixed z [m/s^2] of the gusts plus the turbulence."""
    ax, ay, az = gusts_xyz(z, t, gusts, True)
    if turbulence.shape[0] == 0:
        return ax, ay, az
    tx, ty, tz = turbulence_rate_xyz(z, t, turbulence_grid, turbulence)
    return ax + tx, ay + ty, az + tz


@njit(cache=True, inline="always")
def air_wind_xyz(z, t, air):
    """Wind [m/s] of an :class:`~tetherdyn.physics.records.Air` record at (z, t): steady
    profile, gusts and turbulence."""
    return total_wind_xyz(z, t, air.wind_spec, air.wind_table, air.gusts, air.turbulence_grid,
                          air.turbulence)


@njit(cache=True, inline="always")
def winds_along(r, t, air, midpoints, out):
    """Wind [m/s] of an :class:`~tetherdyn.physics.records.Air` record at time t [s] at every
    node of ``r`` (N+1, 3) [m], or with ``midpoints`` at every element's midpoint altitude,
    into the rows of ``out``: the values of :func:`air_wind_xyz`. The element loops use this
    one: the turbulence test taken out of the loop, it is 40 % faster than
    :func:`air_wind_xyz` called in it (loads of the peer gust case at N = 50: 3.1 against
    4.4 us), turbulence or not."""
    turbulent = air.turbulence.shape[0] > 0
    n = r.shape[0] - 1 if midpoints else r.shape[0]
    for j in range(n):
        z = 0.5 * (r[j, 2] + r[j + 1, 2]) if midpoints else r[j, 2]
        wx, wy, wz = wind_xyz(z, t, air.wind_spec, air.wind_table, air.gusts)
        if turbulent:
            tx, ty, tz = turbulence_xyz(z, t, air.turbulence_grid, air.turbulence)
            wx, wy, wz = wx + tx, wy + ty, wz + tz
        out[j, 0] = wx
        out[j, 1] = wy
        out[j, 2] = wz


@njit(cache=True, inline="always")
def air_rate_xyz(z, t, air):
    """Partial time derivative of :func:`air_wind_xyz` at fixed z [m/s^2]."""
    return total_rate_xyz(z, t, air.gusts, air.turbulence_grid, air.turbulence)


@njit(cache=True, inline="always")
def total_shear_xyz(z, t, wind_spec, wind_table, gusts, turbulence_grid, turbulence, derivative):
    """:func:`wind_shear_xyz` plus the turbulence's (if any) [1/s or 1/s^2]."""
    sx, sy, sz = wind_shear_xyz(z, t, wind_spec, wind_table, gusts, derivative)
    if turbulence.shape[0] == 0:
        return sx, sy, sz
    tx, ty, tz = turbulence_shear_xyz(z, t, turbulence_grid, turbulence, derivative)
    return sx + tx, sy + ty, sz + tz


@njit(cache=True, inline="always")
def air_shear_xyz(z, t, air, derivative):
    """d/dz of :func:`air_wind_xyz` (``derivative`` False) or of :func:`air_rate_xyz`
    (True) at fixed t [1/s or 1/s^2]: :func:`total_shear_xyz` of the record's arrays."""
    return total_shear_xyz(z, t, air.wind_spec, air.wind_table, air.gusts, air.turbulence_grid,
                           air.turbulence, derivative)


@njit(cache=True)
def _velocity_many(z, t, wind_spec, wind_table, gusts, turbulence_grid, turbulence, out):
    for k in range(z.size):
        wx, wy, wz = total_wind_xyz(z[k], t[k], wind_spec, wind_table, gusts, turbulence_grid,
                                    turbulence)
        out[k, 0] = wx
        out[k, 1] = wy
        out[k, 2] = wz


@njit(cache=True)
def _acceleration_many(z, t, gusts, turbulence_grid, turbulence, out):
    for k in range(z.size):
        ax, ay, az = total_rate_xyz(z[k], t[k], gusts, turbulence_grid, turbulence)
        out[k, 0] = ax
        out[k, 1] = ay
        out[k, 2] = az


@njit(cache=True)
def _steady_many(z, wind_spec, wind_table, out):
    for k in range(z.size):
        steady_wind(z[k], wind_spec, wind_table, out[k])


# --------------------------------------------------------------------------- tables
def builtin_wind_tables() -> list[str]:
    """Names of the wind tables shipped with the package (``vhatb-design``, ...)."""
    folder = _builtin_folder()
    return sorted(p.name[:-4] for p in folder.iterdir() if p.name.endswith(".csv"))


def _builtin_folder():
    return resources.files("tetherdyn").joinpath("scenarios", "builtin", "wind")


def resolve_wind_table(file: str, base_dir: Path | None = None):
    """Locate a wind CSV: a path (relative to ``base_dir``, default the current
    directory) or a built-in name (``vhatb-design``, ``wind/vhatb-design.csv``).

    A file that exists at the path wins over a built-in of the same name.
    """
    path = Path(file)
    if not path.is_absolute() and base_dir is not None:
        path = Path(base_dir) / path
    if path.is_file():
        return path
    name = file[len("wind/"):] if file.startswith("wind/") else file
    name = name if name.endswith(".csv") else name + ".csv"
    builtin = _builtin_folder().joinpath(name)
    if "/" not in name and builtin.is_file():
        return builtin
    raise FileNotFoundError(
        f"wind table {file!r}: no file {path} and no built-in table of that name "
        f"(built-in: {', '.join(builtin_wind_tables())})"
    )


def read_wind_csv(source) -> np.ndarray:
    """Read a wind CSV into a ``wind_table`` array (altitude m, speed m/s, direction rad).

    Header ``altitude_m,speed_m_s[,direction_deg]`` (direction defaults to 0); lines
    starting with ``#`` and blank lines are skipped. Raises ``ValueError`` naming the
    file and the problem.
    """
    name = str(source)
    lines = [
        (number, line)
        for number, line in enumerate(source.read_text(encoding="utf-8-sig").splitlines(), start=1)
        if line.strip() and not line.lstrip().startswith("#")
    ]
    if not lines:
        raise ValueError(f"wind table {name}: empty, expected a header {','.join(_CSV_COLUMNS)}")
    rows = list(csv.reader(line for _, line in lines))
    header = [h.strip() for h in rows[0]]
    unknown = [h for h in header if h not in _CSV_COLUMNS]
    missing = [h for h in _CSV_COLUMNS[:2] if h not in header]
    if unknown or missing or len(set(header)) != len(header):
        raise ValueError(
            f"wind table {name}, line {lines[0][0]}: header {header} must name the columns "
            f"altitude_m and speed_m_s, optionally direction_deg"
            + (f" (missing {missing})" if missing else "")
            + (f" (unknown {unknown})" if unknown else "")
        )
    if len(rows) < 2:
        raise ValueError(f"wind table {name}: no data rows after the header")
    data = np.zeros((len(rows) - 1, 3))
    for k, ((number, _), row) in enumerate(zip(lines[1:], rows[1:])):
        if len(row) != len(header):
            raise ValueError(
                f"wind table {name}, line {number}: {len(row)} values for {len(header)} columns"
            )
        try:
            values = [float(v) for v in row]
        except ValueError:
            raise ValueError(f"wind table {name}, line {number}: not a number in {row}") from None
        if not all(math.isfinite(v) for v in values):
            raise ValueError(f"wind table {name}, line {number}: non-finite value in {row}")
        for column, value in zip(header, values):
            data[k, _CSV_COLUMNS.index(column)] = value
    bad = np.flatnonzero(np.diff(data[:, 0]) <= 0.0)
    if bad.size:
        k = bad[0] + 1
        raise ValueError(
            f"wind table {name}, line {lines[k + 1][0]}: altitude {data[k, 0]} m is not above "
            f"the previous {data[k - 1, 0]} m (altitudes must be strictly increasing)"
        )
    negative = np.flatnonzero(data[:, 1] < 0.0)
    if negative.size:
        k = negative[0]
        raise ValueError(
            f"wind table {name}, line {lines[k + 1][0]}: negative speed {data[k, 1]} m/s "
            f"(give a direction instead)"
        )
    data[:, 2] = np.radians(data[:, 2])
    return data


# --------------------------------------------------------------------------- field
class WindField:
    """The wind of a scenario: steady profile plus gusts (and turbulence once generated),
    as kernel-ready arrays.

    ``spec`` (float64[6]), ``table`` (float64[m, 3]), ``gusts`` (float64[g, 8]),
    ``turbulence_grid`` (float64[6]) and ``turbulence_coefficients`` (float64[n_t + 2, n_z, 3]) are the
    arrays described in the module docstring; pass them to the kernels. ``turbulence`` is
    the :class:`~tetherdyn.environment.turbulence.TurbulenceField` or None.
    """

    def __init__(self, spec: np.ndarray, table: np.ndarray, gusts: np.ndarray,
                 turbulence: TurbulenceField | None = None) -> None:
        self.spec = np.ascontiguousarray(spec, dtype=np.float64).reshape(6)
        self.table = np.ascontiguousarray(table, dtype=np.float64).reshape(-1, 3)
        self.gusts = np.ascontiguousarray(gusts, dtype=np.float64).reshape(-1, 8)
        self.turbulence = turbulence
        self.turbulence_grid = NO_GRID if turbulence is None else turbulence.grid
        self.turbulence_coefficients = (NO_COEFFICIENTS if turbulence is None
                                         else turbulence.coefficients)
        if self.spec[0] == WIND_TABLE and self.table.shape[0] == 0:
            raise ValueError("a tabulated wind needs at least one table row")

    def __repr__(self) -> str:
        kind = "power" if self.spec[0] == WIND_POWER else f"table[{self.table.shape[0]}]"
        turb = "" if self.turbulence is None else ", turbulence"
        return f"WindField({kind}, scale={self.spec[1]:g}, gusts={self.gusts.shape[0]}{turb})"

    def without_gusts(self) -> "WindField":
        """A copy with the steady profile only (for steady states): no gusts, no turbulence."""
        return WindField(self.spec.copy(), self.table.copy(), np.zeros((0, 8)))

    def scaled(self, factor: float) -> "WindField":
        """A copy whose steady profile is multiplied by ``factor`` (gusts and turbulence
        unchanged)."""
        spec = self.spec.copy()
        spec[1] *= factor
        return WindField(spec, self.table.copy(), self.gusts.copy(), self.turbulence)

    def with_turbulence(self, spec, node_altitudes, duration: float,
                        balloon_diameter: float = 0.0) -> "WindField":
        """A copy with the turbulence of ``spec`` (``[environment.turbulence]``) generated over
        ``duration`` [s] on a uniform grid spanning ``node_altitudes`` [m], convected by this
        field's steady wind, its top row filtered by the admittance of a balloon of
        ``balloon_diameter`` [m] if ``spec.balloon_admittance``
        (:func:`tetherdyn.environment.turbulence.generate`)."""
        z = grid_altitudes(node_altitudes)
        top = balloon_diameter if spec.balloon_admittance else 0.0
        field = generate(spec, z, self.steady(z)[:, :2], duration, top)
        return WindField(self.spec.copy(), self.table.copy(), self.gusts.copy(), field)

    def velocity(self, z, t=0.0) -> np.ndarray:
        """Wind [m/s], shape (n, 3), at altitudes ``z`` [m] and times ``t`` [s] (broadcast)."""
        z, t = _flat(z, t)
        out = np.empty((z.size, 3))
        _velocity_many(z, t, self.spec, self.table, self.gusts, self.turbulence_grid,
                       self.turbulence_coefficients, out)
        return out

    def acceleration(self, z, t=0.0) -> np.ndarray:
        """Partial time derivative of the wind [m/s^2], shape (n, 3), at fixed ``z``."""
        z, t = _flat(z, t)
        out = np.empty((z.size, 3))
        _acceleration_many(z, t, self.gusts, self.turbulence_grid, self.turbulence_coefficients,
                           out)
        return out

    def steady(self, z) -> np.ndarray:
        """Steady wind [m/s], shape (n, 3), at altitudes ``z`` [m]."""
        if isinstance(z, (float, int, np.floating, np.integer)):  # scalar fast path
            out = np.empty((1, 3))
            steady_wind(float(z), self.spec, self.table, out[0])
            return out
        z, _ = _flat(z, 0.0)
        out = np.empty((z.size, 3))
        _steady_many(z, self.spec, self.table, out)
        return out


def _flat(z, t) -> tuple[np.ndarray, np.ndarray]:
    """Altitudes and times broadcast against each other, as new 1-D float arrays."""
    z, t = np.broadcast_arrays(np.asarray(z, dtype=np.float64), np.asarray(t, dtype=np.float64))
    return np.array(z).ravel(), np.array(t).ravel()
