"""Scenario schema, ``[tether]`` and ``[balloon]``: the tether's geometry, material, damping,
bending and loads, the composite wall's allowables and S-N curve, and the lumped balloon at
the top node. SI units (m, kg, Pa, N s).
"""
from __future__ import annotations

from enum import Enum
from typing import Annotated, ClassVar, Optional

from pydantic import Field

from tetherdyn.scenarios.fields import (
    Check,
    Coefficient,
    Flag,
    Mass,
    Number,
    Strict,
)


class TetherModel(str, Enum):
    extensible = "extensible"
    inextensible = "inextensible"


class BendingRule(str, Enum):
    cantilever = "cantilever"  # k_b = EI (N-1)(2N-1) / (2 N^2 l), eq. 3.20
    simple = "simple"  # k_b = EI / l


class WallAllowables(Strict):
    """Short-term laminate allowables of a filament-wound composite pipe wall [Pa], along the
    pipe axis and around it, in tension and compression (used with the Tsai-Hill criterion of
    :mod:`tetherdyn.study.strength`), and the creep-rupture allowance.

    Defaults: an aramid/epoxy wall wound of axial (near 0 deg) and hoop (90 deg) layers in the
    ratio 60 : 40 (about that of the VHATB pipe's steady axial and hoop stresses, 492 : 323 MPa)
    [A], with the allowables of a layer group taken by netting analysis (the fibres carry the
    load) as its share of the unidirectional ply strength of Kevlar 49/epoxy at 60 % fibre
    volume, X = 1400 MPa in tension and X' = 235 MPa in compression (S. W. Tsai and H. T. Hahn,
    Introduction to Composite Materials, Technomic 1980, ply data table) [R]:
    axial 0.6 X, 0.6 X'; hoop 0.4 X, 0.4 X'.

    ``required_strength_ratio``: the Tsai-Hill strength ratio the wall must keep under the
    sustained load. 3.0 is the stress ratio for aramid fibre that the composite gas-cylinder
    standards use to cover stress rupture (creep rupture) over the service life (glass 3.5,
    carbon about 2.4; ISO/TR 13086-1:2011, Gas cylinders - Stress rupture of fibres and burst
    ratios) [R]: i.e. the sustained stress is knocked down to a third of the short-term
    strength.

    ``material`` and ``source`` name the wall and where its numbers come from in the report's
    strength section: give them with allowables of another wall.
    """

    axial_tension: Number(1.0e3, 1.0e11) = 840.0e6  # Pa, 0.6 x 1400 MPa
    axial_compression: Number(1.0e3, 1.0e11) = 141.0e6  # Pa, 0.6 x 235 MPa
    hoop_tension: Number(1.0e3, 1.0e11) = 560.0e6  # Pa, 0.4 x 1400 MPa
    hoop_compression: Number(1.0e3, 1.0e11) = 94.0e6  # Pa, 0.4 x 235 MPa
    required_strength_ratio: Number(1.0, 100.0) = 3.0  # -, creep rupture (aramid)
    material: Annotated[str, Field(strict=True, min_length=1, max_length=200)] = "aramid/epoxy"
    source: Annotated[str, Field(strict=True, max_length=1000)] = (
        "60 : 40 axial and hoop layers [A] by netting analysis of the Kevlar 49/epoxy ply strengths "
        "of Tsai and Hahn 1980 [R]; required ratio: the stress ratio for aramid of the composite "
        "gas-cylinder standards, ISO/TR 13086-1 [R]")


class FatigueCurve(Strict):
    """S-N curve of the pipe wall along its axis, for rainflow/Miner fatigue damage
    (:mod:`tetherdyn.analysis.statistics`): a cycle of stress range ds about the mean s_m lasts
    N = cycles_at_reference (reference_range / ds_eq)^exponent cycles, with the Goodman mean
    stress correction ds_eq = ds / (1 - s_m / ultimate) (S. Suresh, Fatigue of Materials,
    2nd ed., Cambridge 1998, sec. 7.2) [R].

    Defaults [A], for the aramid/epoxy wall of :class:`WallAllowables`: ultimate = its axial
    tension allowable (840 MPa); the flat S-N curves of aramid/epoxy laminates lose about 5-8 %
    of their strength per decade of cycles (R. Talreja, Fatigue of Composite Materials,
    Technomic 1987, ch. 2; J. F. Mandell, in K. L. Reifsnider (ed.), Fatigue of Composite
    Materials, Elsevier 1991) [R], i.e. a Basquin exponent of about 12 near 1e7 cycles, and a
    fully reversed amplitude at 1e7 cycles of about 30 % of the ultimate (range 504 MPa).
    Replace them with the wall's test data.
    """

    exponent: Number(1.0, 100.0) = 12.0  # -, Basquin slope m
    reference_range: Number(1.0e3, 1.0e11) = 504.0e6  # Pa, fully reversed range at cycles_at_reference
    cycles_at_reference: Number(1.0, 1.0e15) = 1.0e7  # -
    ultimate: Number(1.0e3, 1.0e11) = 840.0e6  # Pa, for the Goodman correction
    source: Annotated[str, Field(strict=True, max_length=1000)] = (
        "aramid/epoxy wall, Basquin m = 12 and 504 MPa at 1e7 cycles [A] "
        "(Talreja 1987; Mandell 1991) with Goodman correction to 840 MPa")


class Tether(Strict):
    model: TetherModel = TetherModel.extensible
    length: Number(1.0e-3, 1.0e5)  # m, unstretched
    elements: Annotated[int, Field(strict=True, ge=1, le=4000)] = 20
    outer_diameter: Number(1.0e-6, 10.0)  # m
    inner_diameter: Number(0.0, 10.0) = 0.0  # m (bore; 0 for a solid line)
    wall_density: Number(1.0e-9, 1.0e5)  # kg/m^3
    fluid_density: Number(0.0, 1.0e5) = 0.0  # kg/m^3, fluid filling the bore
    youngs_modulus: Optional[Number(1.0, 1.0e18)] = None  # Pa (extensible model)
    axial_damping: Optional[Number(0.0, 1.0e15)] = None  # BA [N s], eq. 3.7
    # damping ratio measured on a sample (eq. 3.5): of a mass on the sample (eq. 3.6) when
    # damping_sample_mass is given, else of the sample's own first axial mode (fixed-free)
    axial_damping_ratio: Optional[Number(0.0, 10.0)] = None
    damping_sample_length: Optional[Number(1.0e-3, 1.0e5, above=True)] = None  # m (default: the whole tether)
    damping_sample_mass: Optional[Number(0.0, 1.0e10, above=True)] = None  # kg, mass carried by the sample
    bending: Flag = False
    bending_rule: BendingRule = BendingRule.cantilever
    flexural_rigidity: Optional[Number(0.0, 1.0e15, above=True)] = None  # EI [N m^2]; default E*I of the annulus  # noqa: E501
    drag_coefficient: Coefficient = 1.2  # normal
    tangential_drag_coefficient: Coefficient = 0.0
    added_mass_coefficient: Coefficient = 0.0  # normal-only, Morison
    lift_coefficient: Number(-10.0, 10.0) = 0.0  # cross-flow lift C_L, along e x u_n (sign: side)
    buoyancy: Flag = True  # buoyancy of the outer volume in air
    slack: Flag = True  # no compressive axial force
    strength: Optional[Number(0.0, 1.0e12, above=True)] = None  # Pa, wall strength for safety factors
    allowables: Optional[WallAllowables] = None  # composite wall (study strength check)
    fatigue: Optional[FatigueCurve] = None  # S-N curve of the wall (study fatigue damage)

    checks: ClassVar[tuple[Check, ...]] = (
        lambda v: f"inner_diameter = {v('inner_diameter')} must be smaller than "
        f"outer_diameter = {v('outer_diameter')}" if v("inner_diameter") >= v("outer_diameter") else None,
        lambda v: "youngs_modulus is required for model = 'extensible'"
        if v("model") == "extensible" and v("youngs_modulus") is None else None,
        lambda v: "axial_damping: give either axial_damping (BA, N s) or axial_damping_ratio, not both"
        if v("axial_damping") is not None and v("axial_damping_ratio") is not None else None,
        lambda v: "bending = true is not available for model = 'inextensible'"
        if v("model") == "inextensible" and v("bending") else None,
    )


# --------------------------------------------------------------------------- balloon
class LiftGas(str, Enum):
    helium = "helium"
    hydrogen = "hydrogen"


class Balloon(Strict):
    """Spherical superpressure balloon lumped at the top node."""

    diameter: Number(1.0e-3, 1.0e3)  # m
    envelope_mass: Mass  # kg
    payload_mass: Mass = 0.0  # kg
    gas: LiftGas = LiftGas.helium
    gas_mass: Optional[Mass] = None  # kg; default: fill at fill_altitude
    fill_altitude: Number(-500.0, 50000.0) = 0.0  # m
    drag_coefficient: Coefficient = 0.2
    added_mass_coefficient: Coefficient = 0.5  # eq. 2.1
    fluid_inertia: Flag = True  # rho V (1 + Ca) dw/dt in an accelerating wind
