"""The continuous cable under a balloon, integrated from the balloon down (shooting).

An independent check of the discrete steady state (docs/steady-state.md §3). With s
the unstretched arc length from the base (0) to the balloon (L), T the tension
vector (pointing up the cable) and loads per unstretched length, as in the lumped
model (thesis eqs. 3.39-3.40):

    dT/ds = -f(r, t),   dr/ds = (1 + |T| / EA) t,   t = T / |T|,
    f = (rho A g [buoyancy] - mu g) e_z + 1/2 rho Cd_n d |w_n| w_n
        + 1/2 rho Cd_t pi d |w_t| w_t t,

with w the steady wind at r and w_n, w_t its parts normal and along t. At the top the
cable carries the balloon's net force, T(L) = F_b(z_top) = (rho V - m) g e_z
+ 1/2 rho Cd A |w| w. Bending is left out (cable), so compare with a discrete model
without bending (its effect is confined to lengths sqrt(EI/T)).

The wind and the air depend only on altitude, so the shape below a balloon at
altitude z_top does not depend on where the balloon is horizontally: the base
condition r(0) = r_base is one equation for z_top (solved by bracketing), and the
horizontal offset follows. The bracketing shots need only where the cable arrives, and
run compiled (:func:`_arrival`, Dormand-Prince 5(4)); the final shot, whose shape is
sampled, is SciPy's DOP853 with dense output.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit
from scipy import integrate, optimize

from tetherdyn.environment.atmosphere import air_density
from tetherdyn.environment.wind import steady_wind_xy
from tetherdyn.errors import ScenarioError
from tetherdyn.model.environment import atmosphere_of, wind_field_of
from tetherdyn.model.parameters import balloon_properties, tether_properties
from tetherdyn.scenarios.schema.ends import BaseKind, TopKind
from tetherdyn.scenarios.schema.scenario import Scenario

SLACK = 1e-9  # tension, relative to the balloon's pull, at which a hanging cable counts as slack

ARRIVAL_TIGHTER = 1e-2  # the bracketing shots' tolerances, relative to the final DOP853 shot's
# Dormand & Prince (1980) RK5(4)7FM, as in Hairer, Norsett & Wanner I, Table II.5.2: nodes,
# stage coefficients, 5th-order weights (the last stage's row: first same as last) and the
# error weights b - b_hat.
_DP_C = np.array([0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0, 1.0])
_DP_A = np.array([
    [0, 0, 0, 0, 0, 0],
    [1 / 5, 0, 0, 0, 0, 0],
    [3 / 40, 9 / 40, 0, 0, 0, 0],
    [44 / 45, -56 / 15, 32 / 9, 0, 0, 0],
    [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0, 0],
    [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656, 0],
    [35 / 384, 0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84]], dtype=np.float64)
_DP_E = np.array([71 / 57600, 0, -71 / 16695, 71 / 1920, -17253 / 339200, 22 / 525, -1 / 40])


@njit(cache=True)
def _cable_derivative(y, atm, wind_spec, wind_table, line):
    """d[r, T]/ds of the module docstring's equations at the state ``y`` = [r, T] [m, N].

    ``atm`` the atmosphere's ``params``, ``wind_spec``/``wind_table`` the steady wind's
    arrays, ``line`` = [Cd_n, Cd_t, d [m], A_out [m^2], buoyancy (0/1), mu g [N/m],
    g [m/s^2], EA [N] (inf: inextensible)]."""
    cdn, cdt, d, area, buoyancy, w_net, g, ea = (line[0], line[1], line[2], line[3], line[4],
                                                 line[5], line[6], line[7])
    tension = math.sqrt(y[3] * y[3] + y[4] * y[4] + y[5] * y[5])
    t0, t1, t2 = y[3] / tension, y[4] / tension, y[5] / tension
    rho = air_density(y[2], atm)
    ux, uy = steady_wind_xy(y[2], wind_spec, wind_table)
    ut = ux * t0 + uy * t1
    n0, n1, n2 = ux - ut * t0, uy - ut * t1, -ut * t2
    qn = 0.5 * rho * cdn * d * math.sqrt(n0 * n0 + n1 * n1 + n2 * n2)
    qt = 0.5 * rho * cdt * math.pi * d * abs(ut) * ut
    stretch = 1.0 + (tension / ea if math.isfinite(ea) else 0.0)
    out = np.empty(6)
    out[0], out[1], out[2] = stretch * t0, stretch * t1, stretch * t2
    out[3] = -(qn * n0 + qt * t0)
    out[4] = -(qn * n1 + qt * t1)
    out[5] = -(qn * n2 + qt * t2 + (rho * area * g if buoyancy else 0.0) - w_net)
    return out


@njit(cache=True)
def _arrival(y0, length, atm, wind_spec, wind_table, line, rtol, atol, direction, slack_level):
    """Where a shot from the balloon (``y0`` = [r, T] at s = ``length``) arrives at s = 0:
    (False, y(0), evaluations), or (True, y, evaluations) where the cable first counts as
    slack — tension along ``direction`` (the top's) not positive, or below ``slack_level``
    [N] when that is positive. Adaptive Dormand-Prince 5(4), local error per component within
    ``atol + rtol |y|`` (RMS), step factor 0.9 err^(-1/5) within [0.2, 10]."""
    k = np.empty((7, 6))
    y = y0.copy()
    s = length
    h = -0.01 * length
    k[0] = _cable_derivative(y, atm, wind_spec, wind_table, line)
    evaluations = 1
    while s > 0.0:
        if s + h < 0.0:
            h = -s
        for i in range(1, 7):
            yi = y.copy()
            for j in range(i):
                yi += h * _DP_A[i, j] * k[j]
            k[i] = _cable_derivative(yi, atm, wind_spec, wind_table, line)
        evaluations += 6
        y_new = y.copy()
        for j in range(6):
            y_new += h * _DP_A[6, j] * k[j]
        err = 0.0
        for m in range(6):
            e = 0.0
            for j in range(7):
                e += _DP_E[j] * k[j, m]
            scale = atol[m] + rtol * max(abs(y[m]), abs(y_new[m]))
            err += (h * e / scale) ** 2
        err = math.sqrt(err / 6.0)
        factor = 10.0 if err == 0.0 else min(10.0, max(0.2, 0.9 * err ** -0.2))
        if err <= 1.0:
            s += h
            y = y_new
            k[0] = k[6]
            pull = (math.sqrt(y[3] * y[3] + y[4] * y[4] + y[5] * y[5]) - slack_level
                    if slack_level > 0.0 else
                    y[3] * direction[0] + y[4] * direction[1] + y[5] * direction[2])
            if pull <= 0.0:
                return True, y, evaluations
            if s <= 0.0:
                break
        h *= factor
    return False, y, evaluations


@dataclass
class ContinuousCable:
    """Solution of the continuous cable equations (see the module docstring)."""

    converged: bool
    message: str
    balloon_position: np.ndarray  # (3,) m
    base_position: np.ndarray  # (3,) m, where the cable arrives (= the base when converged)
    length: float  # m, unstretched
    top_tension: float  # N
    base_tension: float  # N
    evaluations: int
    min_tension: float = math.nan  # N, lowest along the cable
    min_altitude: float = math.nan  # m, lowest point of the cable
    _solution: object = field(default=None, repr=False)
    _shift: np.ndarray = field(default_factory=lambda: np.zeros(3), repr=False)

    def position(self, s) -> np.ndarray:
        """Positions (n, 3) [m] at unstretched arc lengths s [m] from the base."""
        y = self._solution.sol(np.atleast_1d(np.asarray(s, float)))
        return (y[:3] + self._shift[:, None]).T

    def tension(self, s) -> np.ndarray:
        """Tension magnitude [N] at arc lengths s [m] from the base."""
        y = self._solution.sol(np.atleast_1d(np.asarray(s, float)))
        return np.linalg.norm(y[3:], axis=0)


def _cable_terms(scenario: Scenario, wind=None):
    """(tether properties, atmosphere, steady wind, balloon properties, g) of a scenario;
    ``wind`` (a WindField) replaces the scenario's."""
    env = scenario.environment
    atm = atmosphere_of(env)
    wind = (wind or wind_field_of(env, scenario.source_dir)).without_gusts()
    return tether_properties(scenario), atm, wind, balloon_properties(scenario, atm), env.gravity


def solve_cable(scenario: Scenario, *, wind=None, rtol: float = 1e-10,
                hanging: bool = False) -> ContinuousCable:
    """The steady continuous cable from the balloon down to the base (see module docstring).

    ``wind`` (a :class:`~tetherdyn.environment.wind.WindField`) replaces the scenario's
    steady wind; ``rtol`` is the integrator's relative tolerance.

    Needs ``top.kind = "balloon"`` and a base held at ``base.position`` (fixed,
    prescribed at rest, or a ship held by its thrust). Raises ValueError otherwise.
    A cable that would go slack on the way down is reported with ``converged = False``,
    and one that dips below the sea surface in the message. Slack means, by default, that
    the tension turns by more than 90 degrees from the top's (folding back through a slack
    point, or hanging in a U below the base: the shots that do so stop early, which keeps
    the bracketing cheap); with ``hanging = True`` only that the tension falls to
    ``SLACK`` of the balloon's pull, so a taut cable may hang in a U below the balloon
    (a long tether in wind whose lower part skims the sea, a line heavier than the lift).
    """
    if scenario.top.kind is not TopKind.balloon:
        raise ScenarioError(f"top.kind = {scenario.top.kind.value!r}: the shooting check needs a "
                            "balloon")
    if scenario.base.kind is BaseKind.free:
        raise ScenarioError("base.kind = 'free': the shooting check needs a base held in place")
    tp, atm, wind, bp, g = _cable_terms(scenario, wind)
    ea = tp.axial_rigidity
    d = tp.outer_diameter
    w_net = tp.mass_per_length * g
    length = tp.length
    base = np.asarray(scenario.base.position, float)
    count = [0]

    def balloon_force(z):
        rho = float(atm.density(z))
        u = wind.steady(z)[0]
        return (0.5 * rho * bp.drag_coefficient * bp.frontal_area * np.linalg.norm(u) * u
                + np.array([0.0, 0.0, (rho * bp.volume - bp.mass) * g]))

    line = np.array([tp.drag_coefficient, tp.tangential_drag_coefficient, d, tp.outer_area,
                     1.0 if tp.buoyancy else 0.0, w_net, g, ea])

    def rhs(s, y):
        count[0] += 1
        return _cable_derivative(y, atm.params, wind.spec, wind.table, line)

    top_direction = np.zeros(3)
    top_tension = [1.0]

    def slack(s, y):
        """Zero where the cable counts as slack (see the docstring)."""
        if hanging:
            return math.sqrt(y[3:] @ y[3:]) - SLACK * top_tension[0]
        return y[3:] @ top_direction

    slack.terminal = True

    def tolerances(y0):
        return rtol * np.r_[np.full(3, length), np.full(3, 1.0 + abs(y0[5]))]

    def shoot(z_top):
        y0 = start(z_top)
        if y0 is None:
            return None
        return integrate.solve_ivp(rhs, (length, 0.0), y0, method="DOP853", rtol=rtol,
                                   atol=tolerances(y0), events=slack, dense_output=True)

    def start(z_top):
        """[r, T] at the balloon, or None where the balloon does not lift the line."""
        y0 = np.concatenate([[0.0, 0.0, z_top], balloon_force(z_top)])
        if y0[5] <= 0.0:
            return None
        top_tension[0] = float(np.linalg.norm(y0[3:]))
        top_direction[:] = y0[3:] / top_tension[0]
        return y0

    def mismatch(z_top):
        y0 = start(z_top)
        if y0 is None:
            return length
        slack_at, y_end, evaluations = _arrival(y0, length, atm.params, wind.spec, wind.table,
                                                line, ARRIVAL_TIGHTER * rtol,
                                                ARRIVAL_TIGHTER * tolerances(y0), top_direction,
                                                SLACK * top_tension[0] if hanging else 0.0)
        count[0] += evaluations
        if slack_at:  # the balloon cannot hold the cable from there
            return length
        return y_end[2] - base[2]

    stretch_max = 1.0 + ((np.linalg.norm(balloon_force(base[2])) + w_net * length) / ea
                         if math.isfinite(ea) else 0.0)
    hi = base[2] + length * stretch_max  # above any reachable top: mismatch > 0 or slack
    lo = base[2] + 1e-3 * length  # mismatch < 0: the cable would rise above the base
    g_hi = mismatch(hi)
    if g_hi == length:  # slack from there: come down until the balloon holds the cable
        for z in np.linspace(hi, lo, 41)[1:]:
            g_z = mismatch(z)
            if g_z != length:
                hi, g_hi = z, g_z
                break
    # the mismatch has a slope near 1 (the shape below the top depends weakly on its
    # altitude), so fixed-point steps z - g(z) bracket the root tightly
    for _ in range(6):
        if not 0.0 < g_hi < length:
            break
        z = hi - g_hi
        g_z = mismatch(z)
        if g_z <= 0.0:
            lo = max(lo, z)
            break
        hi, g_hi = z, g_z
    try:
        z_top = optimize.brentq(lambda z: mismatch(z), lo, hi, xtol=1e-12 * length, rtol=1e-14)
    except ValueError:
        return ContinuousCable(False, "no balloon altitude brings the cable to the base "
                               "(the tether may be slack: too long for the lift)",
                               np.full(3, np.nan), np.full(3, np.nan), length, math.nan,
                               math.nan, count[0])
    sol = shoot(z_top)
    if sol is None or sol.status == 1:
        return ContinuousCable(False, "the cable goes slack below the balloon", np.full(3, np.nan),
                               np.full(3, np.nan), length, math.nan, math.nan, count[0])
    shift = base - sol.y[:3, -1]
    shift[2] = 0.0
    arrive = sol.y[:3, -1] + shift
    miss = abs(arrive[2] - base[2])
    dense = sol.sol(np.linspace(0.0, length, 4001))
    lowest = float(np.min(dense[2]))
    ok = miss < 100.0 * rtol * length
    message = (f"base reached within {miss:.2e} m" if ok else f"cable misses the base by {miss:.3g} m")
    if lowest < -1e-6 * length:
        message += f"; the cable reaches z = {lowest:.4g} m, below the sea surface"
    return ContinuousCable(
        converged=ok, message=message,
        balloon_position=np.array([shift[0], shift[1], z_top]), base_position=arrive,
        length=length, top_tension=float(np.linalg.norm(sol.y[3:, 0])),
        base_tension=float(np.linalg.norm(sol.y[3:, -1])), evaluations=count[0],
        min_tension=float(np.min(np.linalg.norm(dense[3:], axis=0))), min_altitude=lowest,
        _solution=sol, _shift=shift)
