"""Case 4: Euler-Bernoulli beams (thesis ch. 8.3): the bending model against beam theory.

A 2 m steel rod (d = 20 mm) of near-zero density (0.1 kg/m^3, tether buoyancy off) stands
vertically: its weight, hence its axial load, is ~1e-7 of the buckling load, so the
zero-tension references hold; frequencies depend on mu only through sqrt(EI/mu), so the tiny
mass does not matter. References (docs/validation.md, case 4):

- cantilever (clamped base, free top): static tip deflection F L^3 / (3 EI); frequencies
  omega_n = (beta_n L)^2 sqrt(EI / (mu L^4)), beta_n L = 1.8751, 4.6941, 7.8548;
- tensioned beam, pinned-pinned (base fixed, top pinned, span stretched to give T):
  omega_n = (n pi / L)^2 sqrt(EI / mu) sqrt(1 + T L^2 / (n^2 pi^2 EI)) on the stretched line.

Leading discretisation errors, the basis of the tolerances (x 1.5):

- the rotational stiffness of eq. 3.20, k_b = (EI / l)(N-1)(2N-1)/(2N^2) ~ (EI / l)(1 - 3/(2N)),
  is exact for the static cantilever but lowers bending frequencies by 3/(4N) (first order);
  ``bending_rule = "simple"`` (k_b = EI / l) has no such term;
- the clamp (a driven first element) stiffens the cantilever as if clamped half an element
  up: +1/N on its frequencies;
- the lumped beam, like the lumped string, is second order: -(beta_n L / N)^2 / 12 on a
  bending frequency, -(n pi / N)^2 / 24 on a string one; a tensioned beam mixes them with
  the bending share b = omega_beam^2 / omega^2.
"""
from __future__ import annotations

import math

import numpy as np

from tetherdyn.validation import CaseResult, Check, register
from tetherdyn.validation.common import EIGEN_FLOOR, SAFETY, equilibrium, scenario
from tetherdyn.validation.modal import axis_modes, static_stiffness

LENGTH = 2.0  # m
ROD = {"length": LENGTH, "outer_diameter": 0.02, "wall_density": 0.1, "youngs_modulus": 2.0e11,
       "bending": True}
ELEMENTS = 40
BETA_L = np.array([1.87510407, 4.69409113, 7.85475744])  # roots of cos x cosh x = -1
TENSION_PARAMETERS = (0.0, 1.0, 10.0, 100.0, 1000.0)  # T L^2 / EI, beam-like to string-like
TENSIONED_MODES = 2
TIP_DEFLECTION = 1e-6  # of L: linear regime
STATIC_TOLERANCE = 1e-5  # difference Jacobian and linear solve (eq. 3.20 is exact here)


def _rod_constants() -> dict:
    d = ROD["outer_diameter"]
    area, second = math.pi * d**2 / 4.0, math.pi * d**4 / 64.0
    return {"mu": ROD["wall_density"] * area, "EI": ROD["youngs_modulus"] * second,
            "EA": ROD["youngs_modulus"] * area}


def cantilever_scenario(rule: str = "cantilever", elements: int = ELEMENTS):
    return scenario(f"cantilever-{rule}", {**ROD, "elements": elements, "bending_rule": rule},
                    base={"kind": "fixed", "clamped": True}, top={"kind": "free"},
                    simulation={"initial": "vertical"})


def tensioned_scenario(parameter: float, rule: str = "cantilever", elements: int = ELEMENTS):
    """Pinned-pinned rod stretched so that T L^2 / EI = ``parameter`` (base fixed, top pinned)."""
    c = _rod_constants()
    strain = parameter * c["EI"] / (LENGTH**2 * c["EA"])
    return scenario(f"tensioned-beam-{parameter:g}", {**ROD, "elements": elements, "bending_rule": rule},
                    base={"kind": "fixed"},
                    top={"kind": "pinned", "position": [0.0, 0.0, LENGTH * (1.0 + strain)]},
                    simulation={"initial": "steady"})


def rule_error(elements: int) -> float:
    """Relative frequency error (N-1)(2N-1)/(2N^2) - 1, halved: the eq. 3.20 k_b on a bending mode."""
    return 0.5 * ((elements - 1) * (2 * elements - 1) / (2.0 * elements**2) - 1.0)


def tensioned_beam_frequencies(parameter: float, count: int) -> np.ndarray:
    """omega_n [rad/s] of the stretched pinned-pinned rod (T L^2/EI = parameter) and the
    bending share omega_beam^2 / omega^2 of each."""
    c = _rod_constants()
    strain = parameter * c["EI"] / (LENGTH**2 * c["EA"])
    span, mu, tension = LENGTH * (1 + strain), c["mu"] / (1 + strain), c["EA"] * strain
    k = np.arange(1, count + 1) * math.pi / span
    beam, string = c["EI"] * k**4 / mu, tension * k**2 / mu
    return np.sqrt(beam + string), beam / (beam + string)


@register("beam-cantilever-static", "cantilever (clamped base): static tip deflection vs F L^3 / 3EI",
          plot="checks")
def cantilever_static() -> CaseResult:
    c = _rod_constants()
    force = TIP_DEFLECTION * 3.0 * c["EI"] / LENGTH**2  # N, lateral, at the free tip
    theory = force * LENGTH**3 / (3.0 * c["EI"])
    checks = []
    for elements in (4, ELEMENTS):
        model, st = equilibrium(cantilever_scenario("cantilever", elements))
        x_dofs = model.dof[model.dof[:, 0] >= 0, 0]
        load = np.zeros(x_dofs.size)
        load[np.nonzero(x_dofs == model.dof[-1, 0])[0][0]] = force
        deflection = np.linalg.solve(static_stiffness(model, st.q, x_dofs), load)
        tip = float(deflection[np.nonzero(x_dofs == model.dof[-1, 0])[0][0]])
        checks.append(Check(f"tip deflection, N = {elements}", theory, tip, STATIC_TOLERANCE, "m",
                            True, "eq. 3.20 is exact for any N; self-weight ~2e-7, difference Jacobian"))
    return CaseResult("", "", checks)


@register("beam-cantilever-modes", "cantilever (clamped base): first three frequencies vs beta_n L",
          plot="checks")
def cantilever_modes() -> CaseResult:
    c = _rod_constants()
    theory = BETA_L**2 * math.sqrt(c["EI"] / (c["mu"] * LENGTH**4)) / (2 * math.pi)
    checks = []
    for rule, modes in (("cantilever", 3), ("simple", 1)):
        model, st = equilibrium(cantilever_scenario(rule))
        f = axis_modes(model, st.q, "x", modes).frequency
        first = 1.0 / ELEMENTS + (rule_error(ELEMENTS) if rule == "cantilever" else 0.0)
        for k in range(modes):
            second = (BETA_L[k] / ELEMENTS) ** 2 / 12.0
            checks.append(Check(f"f{k + 1} ({rule} k_b)", float(theory[k]), float(f[k]),
                                SAFETY * (abs(first) + second) + EIGEN_FLOOR, "Hz", True,
                                f"{SAFETY:g} x (|clamp +1/N + k_b rule| + (beta L/N)^2/12), N = {ELEMENTS}"))
    return CaseResult("", "", checks)


@register("beam-tensioned", "pinned-pinned tensioned beam: f1, f2 over T L^2/EI = 0..1000",
          plot="tensioned_beam")
def tensioned() -> CaseResult:
    checks, model_f, theory_f = [], [], []
    for parameter in TENSION_PARAMETERS:
        theory, share = tensioned_beam_frequencies(parameter, TENSIONED_MODES)
        model, st = equilibrium(tensioned_scenario(parameter))
        omega = axis_modes(model, st.q, "x", TENSIONED_MODES).omega
        for k in range(TENSIONED_MODES):
            x = (k + 1) * math.pi / ELEMENTS
            estimate = abs(rule_error(ELEMENTS)) * share[k] + x**2 * (share[k] / 12 + (1 - share[k]) / 24)
            checks.append(Check(f"T L^2/EI = {parameter:g}: f{k + 1}", float(theory[k] / (2 * math.pi)),
                                float(omega[k] / (2 * math.pi)), SAFETY * estimate + EIGEN_FLOOR, "Hz",
                                True, f"{SAFETY:g} x (k_b rule x b + (n pi/N)^2 (b/12 + (1-b)/24)), "
                                f"N = {ELEMENTS}"))
        model_f.append(omega)
        theory_f.append(theory)
    c = _rod_constants()
    beam = (np.arange(1, TENSIONED_MODES + 1) * math.pi / LENGTH) ** 2 * math.sqrt(c["EI"] / c["mu"])
    curve = np.geomspace(0.1, 2.0 * max(TENSION_PARAMETERS), 200)
    return CaseResult("", "", checks, data={
        "parameter": np.array(TENSION_PARAMETERS), "model": np.array(model_f) / beam,
        "curve_parameter": curve,
        "curve": np.array([tensioned_beam_frequencies(p, TENSIONED_MODES)[0] for p in curve]) / beam})
