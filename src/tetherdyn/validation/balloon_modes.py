"""Case 3: natural frequencies of a tethered balloon in still air (thesis ch. 4).

References (docs/validation.md, case 3), with M the balloon's mass plus gas plus its added
mass Ca rho V, F its net lift (the top tension), w = mu g the tether's weight per length:

- light tether, simple theory: pendulum (lateral) omega_p = sqrt(F / (M L')) on the stretched
  length L', bounce (vertical) omega_b = sqrt(EA / (L M)). The neglected tether mass lowers
  both by mu L / (6 M) (Rayleigh, linear mode shape) and its weight lowers the pendulum's
  mean tension by w L / 2, i.e. its frequency by w L / (4 F): the tolerance is 1.5 x those;
- heavy tether, exact: with T(z) = T_b + w z, the hanging-string equation
  mu y_tt = (T y_z)_z has y = A J0(xi) + B Y0(xi), xi = 2 omega sqrt(mu T) / w; y = 0 at the
  base and M omega^2 y = T y_z = (w xi / 2) dy/dxi at the balloon give the frequencies as the
  roots of a 2x2 determinant. The exact bounce: beta L tan(beta L) = mu L / M, beta = omega / c_a.
"""
from __future__ import annotations

import math

import numpy as np
from scipy import optimize, special

from tetherdyn.validation import CaseResult, Check, register
from tetherdyn.validation.common import AIR_DENSITY, GRAVITY, SAFETY, equilibrium, richardson_checks, scenario
from tetherdyn.validation.modal import axis_modes

LENGTH = 100.0  # m
BALLOON = {"diameter": 6.0, "envelope_mass": 20.0, "gas_mass": 10.0, "drag_coefficient": 0.0,
           "added_mass_coefficient": 0.5, "fluid_inertia": False}
# a light synthetic-fibre line (1 % of the balloon's mass) and a heavy one (80 %)
LIGHT = {"elements": 20, "outer_diameter": 0.004, "wall_density": 970.0, "youngs_modulus": 1.0e11}
HEAVY = {"elements": 40, "outer_diameter": 0.01, "wall_density": 10000.0, "youngs_modulus": 1.0e11}
LATERAL_MODES = 3


def balloon_scenario(tether: dict, elements: int | None = None, **simulation):
    """The 6 m balloon on a 100 m ``tether`` (dict of Tether fields) in still air."""
    t = {"length": LENGTH, **tether}
    if elements is not None:
        t["elements"] = elements
    return scenario("tethered-balloon", t, balloon=BALLOON,
                    simulation={"initial": "steady", **simulation})


def balloon_constants(tether: dict) -> dict:
    """mu [kg/m], w [N/m], EA [N], M [kg] (with added mass), F = net lift [N] from the inputs."""
    area = math.pi * tether["outer_diameter"] ** 2 / 4.0
    mu = tether["wall_density"] * area
    volume = math.pi * BALLOON["diameter"] ** 3 / 6.0
    mass = BALLOON["envelope_mass"] + BALLOON["gas_mass"]
    return {"mu": mu, "w": mu * GRAVITY, "EA": tether["youngs_modulus"] * area,
            "M": mass + BALLOON["added_mass_coefficient"] * AIR_DENSITY * volume,
            "F": (AIR_DENSITY * volume - mass) * GRAVITY}


def stretched(c: dict) -> dict:
    """Constants on the stretched line: L' = L (1 + mean strain), mu and w per stretched metre.
    The mean strain of a line whose tension falls linearly from F to F - w L is (F - wL/2)/EA."""
    factor = 1.0 + (c["F"] - 0.5 * c["w"] * LENGTH) / c["EA"]
    return {**c, "L": LENGTH * factor, "mu": c["mu"] / factor, "w": c["w"] / factor}


def tip_mass_frequencies(c: dict, count: int) -> np.ndarray:
    """Lowest ``count`` lateral omega [rad/s] of a heavy string with a tip mass (see module doc).

    ``c`` holds mu, w (per length), L, M and F (top tension); the base tension is F - w L > 0.
    """
    mu, w, length, mass, top = c["mu"], c["w"], c["L"], c["M"], c["F"]
    base = top - w * length
    if base <= 0.0:
        raise ValueError(f"base tension {base:.3g} N: the balloon cannot hold the tether up")

    def determinant(omega):
        xb = 2.0 * omega * math.sqrt(mu * base) / w
        xt = 2.0 * omega * math.sqrt(mu * top) / w
        top_j = mass * omega**2 * special.j0(xt) + 0.5 * w * xt * special.j1(xt)
        top_y = mass * omega**2 * special.y0(xt) + 0.5 * w * xt * special.y1(xt)
        return special.j0(xb) * top_y - special.y0(xb) * top_j

    c_min, c_max = math.sqrt(base / mu), math.sqrt(top / mu)
    grid = np.arange(1e-3, (count + 1) * math.pi * c_max / length,
                     math.pi * c_min / length / 200.0)
    values = np.array([determinant(om) for om in grid])
    roots = [optimize.brentq(determinant, a, b, xtol=1e-14, rtol=1e-14)
             for a, b, fa, fb in zip(grid[:-1], grid[1:], values[:-1], values[1:]) if fa * fb < 0.0]
    if len(roots) < count:
        raise ValueError(f"found {len(roots)} of {count} tip-mass string frequencies")
    return np.array(roots[:count])


def exact_bounce(c: dict) -> float:
    """Lowest vertical omega [rad/s]: root of beta L tan(beta L) = mu L / M, omega = beta c_a."""
    ratio = c["mu"] * LENGTH / c["M"]
    x = optimize.brentq(lambda b: b * math.tan(b) - ratio, 1e-12, 0.5 * math.pi - 1e-12, xtol=1e-15)
    return x / LENGTH * math.sqrt(c["EA"] / c["mu"])


def _model_modes(tether: dict, elements: int | None = None):
    model, st = equilibrium(balloon_scenario(tether, elements))
    return (axis_modes(model, st.q, "x", LATERAL_MODES).omega,
            axis_modes(model, st.q, "z", 1).omega[0])


@register("balloon-light", "balloon on a light tether: pendulum and bounce frequencies, simple theory",
          plot="checks")
def light() -> CaseResult:
    c = balloon_constants(LIGHT)
    s = stretched(c)
    lateral, vertical = _model_modes(LIGHT)
    mass_ratio = c["mu"] * LENGTH / c["M"]
    weight_ratio = c["w"] * LENGTH / c["F"]
    pendulum = math.sqrt(c["F"] / (c["M"] * s["L"]))
    bounce = math.sqrt(c["EA"] / (LENGTH * c["M"]))
    checks = [
        Check("pendulum frequency", pendulum / (2 * math.pi), lateral[0] / (2 * math.pi),
              SAFETY * (mass_ratio / 6.0 + weight_ratio / 4.0), "Hz", True,
              f"{SAFETY:g} x (tether mass/(6 M) + tether weight/(4 F)), neglected by the simple theory"),
        Check("bounce frequency", bounce / (2 * math.pi), vertical / (2 * math.pi),
              SAFETY * mass_ratio / 6.0, "Hz", True,
              f"{SAFETY:g} x tether mass/(6 M), neglected by the simple theory"),
    ]
    return CaseResult("", "", checks)


@register("balloon-heavy",
          "balloon on a heavy tether: exact Bessel tip-mass lateral frequencies and exact bounce",
          plot="checks")
def heavy() -> CaseResult:
    c = balloon_constants(HEAVY)
    s = stretched(c)
    n = HEAVY["elements"]
    lateral, vertical = _model_modes(HEAVY)
    lateral2, vertical2 = _model_modes(HEAVY, 2 * n)
    exact = tip_mass_frequencies(s, LATERAL_MODES)
    bounce = exact_bounce(c)
    # the mean-strain correction leaves at most half the strain's spread along the tether
    spread = 0.5 * c["w"] * LENGTH / c["EA"]
    two_pi = 2 * math.pi
    checks = richardson_checks([f"lateral f{k + 1}" for k in range(LATERAL_MODES)], exact / two_pi,
                               lateral / two_pi, lateral2 / two_pi, 2, n, "Hz", extra=spread,
                               what="strain spread/2")
    checks += richardson_checks(["bounce frequency"], [bounce / two_pi], [vertical / two_pi],
                                [vertical2 / two_pi], 2, n, "Hz")
    simple = math.sqrt(c["F"] / (c["M"] * s["L"]))
    return CaseResult("", "", checks, data={
        "note": f"simple pendulum theory: {simple / two_pi:.4g} Hz\n"
                f"({simple / exact[0] - 1:+.1%} off the exact first mode)"})
