"""Derived physical coefficients, computed in one place from a scenario.

Users give physical knobs (diameters, densities, E, a damping ratio, an element
count); this module turns them into the lumped-parameter coefficients of thesis
ch. 3 (``k_j``, ``c_j``, ``k_b``, node masses) and the balloon's constants. Every
number here can be printed with :func:`describe`.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields

from tetherdyn.environment.atmosphere import Atmosphere
from tetherdyn.scenarios.schema.scenario import Scenario
from tetherdyn.scenarios.schema.tether import BendingRule, TetherModel


@dataclass(frozen=True)
class TetherProperties:
    """Per-length and per-element constants of a uniform tether (SI units)."""

    length: float  # m, unstretched
    elements: int
    element_length: float  # m, unstretched l = L/N
    outer_diameter: float  # m
    outer_area: float  # m^2, pi d^2/4 (buoyancy, added mass)
    wall_area: float  # m^2, load-bearing section
    bore_area: float  # m^2
    mass_per_length: float  # kg/m, wall + fluid (mu)
    axial_rigidity: float  # EA [N]; inf for the inextensible model
    axial_damping: float  # BA [N s], eq. 3.7
    flexural_rigidity: float  # EI [N m^2]
    rotational_stiffness: float  # k_b [N m/rad], eq. 3.20 (0 without bending)
    second_moment: float  # I [m^4] of the wall
    drag_coefficient: float
    tangential_drag_coefficient: float
    added_mass_coefficient: float
    buoyancy: bool
    slack: bool

    @property
    def element_stiffness(self) -> float:
        """k_j = EA / l_j [N/m], eq. 3.3."""
        return self.axial_rigidity / self.element_length

    @property
    def element_damping(self) -> float:
        """c_j = BA / l_j [N s/m], eq. 3.7."""
        return self.axial_damping / self.element_length


@dataclass(frozen=True)
class BalloonProperties:
    """Spherical superpressure balloon (fixed volume and gas mass)."""

    diameter: float  # m
    volume: float  # m^3
    frontal_area: float  # m^2
    envelope_mass: float  # kg
    payload_mass: float  # kg
    gas_mass: float  # kg
    drag_coefficient: float
    added_mass_coefficient: float
    fluid_inertia: bool

    @property
    def mass(self) -> float:
        """Structural + gas mass [kg] (without added mass)."""
        return self.envelope_mass + self.payload_mass + self.gas_mass


def rotational_stiffness(flexural_rigidity: float, elements: int, element_length: float,
                         rule: BendingRule) -> float:
    """Rotational spring stiffness k_b [N m/rad] of the lumped bending model.

    ``cantilever`` (eq. 3.20): equating the discrete cantilever's tip deflection
    with F L^3 / 3EI gives k_b = 3 EI sum_j (j-1)(2N-j) / (2 N^3 l), and the sum is
    N(N-1)(2N-1)/3, so k_b = EI (N-1)(2N-1) / (2 N^2 l). ``simple``: k_b = EI / l.
    """
    if rule is BendingRule.simple or elements < 2:
        return flexural_rigidity / element_length
    n = elements
    return flexural_rigidity * (n - 1) * (2 * n - 1) / (2.0 * n * n * element_length)


def sample_damping_coefficient(zeta: float, axial_rigidity: float, sample_length: float,
                               sample_mass: float | None, mass_per_length: float) -> float:
    """BA [N s] from a damping ratio measured on a sample of length L_s (eqs. 3.5-3.7).

    With a mass m_s on a light sample (a one-degree-of-freedom test), eq. 3.6 gives
    A_s = 2 zeta sqrt(k_s m_s) with k_s = EA / L_s, and BA = A_s L_s (eq. 3.7). Without one,
    zeta is the ratio of the sample's own first axial mode, fixed at one end and free at
    the other: omega_1 = (pi / 2 L_s) sqrt(EA / mu) and, the dashpots being proportional to
    the springs, BA = 2 zeta EA / omega_1 = (4 / pi) zeta L_s sqrt(EA mu).
    """
    if sample_mass is not None:
        return 2.0 * zeta * math.sqrt(axial_rigidity / sample_length * sample_mass) * sample_length
    return 4.0 / math.pi * zeta * sample_length * math.sqrt(axial_rigidity * mass_per_length)


def axial_damping_coefficient(scenario_tether, mass_per_length: float, axial_rigidity: float) -> float:
    """BA [N s] of the scenario: given directly, or from a sample damping ratio
    (:func:`sample_damping_coefficient`; the sample defaults to the whole tether)."""
    t = scenario_tether
    if t.axial_damping is not None:
        return float(t.axial_damping)
    if t.axial_damping_ratio is None or not math.isfinite(axial_rigidity):
        return 0.0
    return sample_damping_coefficient(t.axial_damping_ratio, axial_rigidity,
                                      t.damping_sample_length or t.length,
                                      t.damping_sample_mass, mass_per_length)


def tether_properties(scenario: Scenario) -> TetherProperties:
    """The constants of ``scenario.tether``: the derived ones computed here, the others copied
    by name from the scenario (length, elements, outer_diameter, the coefficients, flags)."""
    t = scenario.tether
    outer_area = math.pi * t.outer_diameter**2 / 4.0
    bore_area = math.pi * t.inner_diameter**2 / 4.0
    wall_area = outer_area - bore_area
    mu = t.wall_density * wall_area + t.fluid_density * bore_area
    second_moment = math.pi * (t.outer_diameter**4 - t.inner_diameter**4) / 64.0
    extensible = t.model is TetherModel.extensible
    ea = t.youngs_modulus * wall_area if extensible else math.inf
    ei = t.flexural_rigidity if t.flexural_rigidity is not None else (
        (t.youngs_modulus or 0.0) * second_moment)
    el = t.length / t.elements
    kb = rotational_stiffness(ei, t.elements, el, t.bending_rule) if t.bending else 0.0
    derived = dict(element_length=el, outer_area=outer_area, wall_area=wall_area,
                   bore_area=bore_area, mass_per_length=mu, axial_rigidity=ea,
                   axial_damping=axial_damping_coefficient(t, mu, ea), flexural_rigidity=ei,
                   rotational_stiffness=kb, second_moment=second_moment)
    plain = {f.name: getattr(t, f.name) for f in fields(TetherProperties) if f.name not in derived}
    return TetherProperties(**plain, **derived)


def balloon_properties(scenario: Scenario, atmosphere: Atmosphere) -> BalloonProperties | None:
    b = scenario.balloon
    if b is None:
        return None
    volume = math.pi * b.diameter**3 / 6.0
    gas_mass = b.gas_mass if b.gas_mass is not None else float(
        atmosphere.gas_density(b.gas.value, b.fill_altitude)) * volume
    return BalloonProperties(
        diameter=b.diameter, volume=volume, frontal_area=math.pi * b.diameter**2 / 4.0,
        envelope_mass=b.envelope_mass, payload_mass=b.payload_mass, gas_mass=gas_mass,
        drag_coefficient=b.drag_coefficient, added_mass_coefficient=b.added_mass_coefficient,
        fluid_inertia=b.fluid_inertia)


def describe(tether: TetherProperties, balloon: BalloonProperties | None) -> dict:
    """All derived coefficients as a flat JSON-friendly dict (for `--json` and reports)."""
    out = {f"tether_{k}": v for k, v in asdict(tether).items()}
    out["tether_element_stiffness"] = tether.element_stiffness
    out["tether_element_damping"] = tether.element_damping
    if balloon is not None:
        out.update({f"balloon_{k}": v for k, v in asdict(balloon).items()})
        out["balloon_mass"] = balloon.mass
    return out
