"""Case 1: the hanging chain (thesis ch. 4), both tether models.

Reference (docs/validation.md, case 1): a uniform chain of length L hanging from a pin,
free at the bottom, with s the (unstretched) distance from the free end, has tension
T = w s and lateral modes y = J0(j_0n sqrt(s/L)), omega_n = (j_0n / 2) sqrt(g / L). The
extensible tether is longer under its own weight; to first order in the top strain
eps = w L / EA the frequencies drop by the factor 1 - eps I_n / 2, with
I_n = int_0^1 u^3 J1(j_0n u)^2 du / int_0^1 u J1(j_0n u)^2 du (Rayleigh quotient).

The lumped chain converges at second order in 1/N for the frequencies; the mode shapes
converge as ln(N) / N^2, the logarithm coming from the free end, where the chain equation
(T y')' = -mu omega^2 y with T = w s has a regular singular point.
"""
from __future__ import annotations

import math

import numpy as np
from scipy import integrate, special

from tetherdyn.validation import CaseResult, CaseUnavailable, Check, register
from tetherdyn.validation.common import GRAVITY, equilibrium, observed_order, richardson_checks, scenario
from tetherdyn.validation.modal import axis_modes

LENGTH = 1.0  # m
DIAMETER = 0.003  # m
DENSITY = 7074.0  # kg/m^3: mu = 0.05 kg/m (a 3 mm ball chain)
TOP_STRAIN = 1e-5  # -, static strain at the pin of the extensible chain
MODES = 3
FAST_ELEMENTS = 40
CONVERGENCE_ELEMENTS = (10, 20, 50, 100, 200)
ORDER_FIT_FROM = 20  # N below this are shown but left out of the order fit
ORDER_TOLERANCE = 0.15  # |p - 2|: a decade of N leaves the O(1/N^4) term below this
KINDS = ("extensible", "inextensible")


def chain_scenario(kind: str, elements: int):
    """The 1 m chain on a pin, free bottom end, for ``kind`` 'extensible' or 'inextensible'."""
    tether = {"model": kind, "length": LENGTH, "elements": elements,
              "outer_diameter": DIAMETER, "wall_density": DENSITY}
    if kind == "extensible":
        tether["youngs_modulus"] = DENSITY * GRAVITY * LENGTH / TOP_STRAIN  # eps = rho g L / E
    return scenario(f"hanging-chain-{kind}", tether, base={"kind": "free"},
                    top={"kind": "pinned", "position": [0.0, 0.0, LENGTH]},
                    simulation={"initial": "vertical"})


def stretch_factor(zero: float) -> float:
    """I_n of the module docstring for the Bessel zero ``zero`` = j_0n."""
    num = integrate.quad(lambda u: u**3 * special.j1(zero * u) ** 2, 0.0, 1.0)[0]
    den = integrate.quad(lambda u: u * special.j1(zero * u) ** 2, 0.0, 1.0)[0]
    return num / den


def theory_frequencies(count: int, top_strain: float = 0.0) -> np.ndarray:
    """omega_n [rad/s] of the hanging chain, first order in the top strain."""
    zeros = special.jn_zeros(0, count)
    factors = np.array([1.0 - 0.5 * top_strain * stretch_factor(z) for z in zeros])
    return zeros / 2.0 * math.sqrt(GRAVITY / LENGTH) * factors


def theory_shapes(count: int, s: np.ndarray) -> np.ndarray:
    """J0(j_0n sqrt(s / L)) at distances s [m] from the free end, (count, len(s))."""
    zeros = special.jn_zeros(0, count)
    return special.j0(zeros[:, None] * np.sqrt(np.asarray(s) / LENGTH)[None, :])


def chain_modes(kind: str, elements: int):
    """(omega [rad/s], shapes (MODES, N+1), s [m] of the nodes from the free end)."""
    model, st = equilibrium(chain_scenario(kind, elements))
    modes = axis_modes(model, st.q, "x", MODES)
    return modes.omega, modes.shapes, np.arange(elements + 1) * LENGTH / elements


def _top_strain(kind: str) -> float:
    return TOP_STRAIN if kind == "extensible" else 0.0


def _fast_case(kind: str) -> CaseResult:
    n = FAST_ELEMENTS
    omega, shapes, s = chain_modes(kind, n)
    omega2, shapes2, _ = chain_modes(kind, 2 * n)
    theory = theory_frequencies(MODES, _top_strain(kind))
    checks = richardson_checks([f"f{k + 1}" for k in range(MODES)], theory / (2 * math.pi),
                               omega / (2 * math.pi), omega2 / (2 * math.pi), 2, n, "Hz")
    exact = theory_shapes(MODES, s)
    for k in range(MODES):
        deviation = float(np.max(np.abs(shapes[k] - exact[k])))
        estimate = float(np.max(np.abs(shapes[k] - shapes2[k, ::2]))) / 0.75
        checks.append(Check(f"mode {k + 1} shape: max |y - J0|", 0.0, deviation,
                            1.5 * estimate + 1e-6, "", False,
                            f"1.5 x Richardson estimate of the O(1/N^2) error (N = {n} vs {2 * n})"))
    fine_s = np.linspace(0.0, LENGTH, 400)
    return CaseResult("", "", checks, data={"s": s, "shapes": shapes, "fine_s": fine_s,
                                            "theory_shapes": theory_shapes(MODES, fine_s),
                                            "omega": omega, "theory_omega": theory,
                                            "model_label": f"{kind} model, N = {n}"})


@register("chain-extensible", "hanging chain, extensible tether: first three modes vs Bessel J0",
          plot="mode_shapes")
def extensible() -> CaseResult:
    return _fast_case("extensible")


@register("chain-inextensible", "hanging chain, inextensible chain model: first three modes vs Bessel J0",
          plot="mode_shapes")
def inextensible() -> CaseResult:
    return _fast_case("inextensible")


@register("chain-convergence", "hanging chain: convergence of frequencies and shapes in N = 10..200",
          fast=False, plot="convergence")
def convergence() -> CaseResult:
    elements = np.array(CONVERGENCE_ELEMENTS)
    fit = elements >= ORDER_FIT_FROM
    checks, errors, notes = [], {}, []
    for kind in KINDS:
        try:
            runs = [chain_modes(kind, int(n)) for n in elements]
        except CaseUnavailable as exc:
            notes.append(f"{kind}: {exc}")
            continue
        theory = theory_frequencies(MODES, _top_strain(kind))
        freq_err = np.array([omega / theory - 1.0 for omega, _, _ in runs])  # (len(N), MODES)
        shape_err = np.array([np.max(np.abs(shapes - theory_shapes(MODES, s)), axis=1)
                              for _, shapes, s in runs])
        for k in range(MODES):
            errors[f"{kind}: f{k + 1}"] = freq_err[:, k]
            checks.append(Check(f"{kind}: order of f{k + 1} error", 2.0,
                                observed_order(elements[fit], freq_err[fit, k]), ORDER_TOLERANCE,
                                "", False, "lumped masses with element-midpoint tensions: second order"))
        errors[f"{kind}: mode 1 shape"] = shape_err[:, 0]
        checks.append(Check(f"{kind}: order of mode 1 shape error / ln N", 2.0,
                            observed_order(elements[fit], shape_err[fit, 0] / np.log(elements[fit])),
                            ORDER_TOLERANCE, "", False,
                            "second order with a log from the free end (a regular singular point)"))
    if not checks:
        raise CaseUnavailable("; ".join(notes))
    return CaseResult("", "", checks, message="; ".join(notes),
                      data={"elements": elements, "errors": errors, "order": 2.0})
