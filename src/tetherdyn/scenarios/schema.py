"""Scenario schema: the pydantic models behind a scenario TOML file.

Every field is SI (m, kg, s, N, Pa); angles in TOML are degrees where the
field name says ``_deg``. Unknown keys are errors (``extra="forbid"``), so a
misspelt option never passes silently. Numbers are strict: ``true`` or ``"2.0"`` is not a
number, ``2.5`` is not an integer; every float is finite and inside a physically sensible
range (the range is in the error message). Cross-field checks of a table run even when
some of its fields are bad, on the fields that are good, so that one validation reports
every problem at once. The field types and the :class:`~tetherdyn.scenarios.fields.Strict`
base live in :mod:`tetherdyn.scenarios.fields`; this module holds the tables.
"""
from __future__ import annotations

import math
from collections.abc import Mapping
from enum import Enum
from pathlib import Path
from typing import Annotated, Any, ClassVar, Literal, Optional, Union

from pydantic import AfterValidator, Field, PrivateAttr, model_validator

from tetherdyn.scenarios.fields import NAME_PATTERN as NAME_PATTERN  # re-exported (cli)
from tetherdyn.scenarios.fields import NAME_RULE as NAME_RULE
from tetherdyn.scenarios.fields import (
    Angle,
    Check,
    Coefficient,
    Coordinate,
    Direction,
    FileName,
    Flag,
    Interval,
    Mass,
    Number,
    SafeName,
    Strict,
    Time,
    Vector3,
    WindSpeed,
    check_file_name,
)


# --------------------------------------------------------------------------- environment
class AtmosphereKind(str, Enum):
    ussa1976 = "ussa1976"
    constant = "constant"


class UniformWind(Strict):
    """Wind of one speed and direction at every altitude."""

    profile: Literal["uniform"]
    speed: WindSpeed = 0.0  # m/s
    direction_deg: Angle = 0.0  # deg, from +x towards +y (direction the air moves to)


class PowerLawWind(Strict):
    """u(z) = reference_speed * (z / reference_altitude)**exponent (z >= 0)."""

    profile: Literal["power"]
    reference_speed: WindSpeed  # m/s
    reference_altitude: Number(1.0e-3, 1.0e5) = 10.0  # m
    exponent: Number(0.0, 1.0) = 1.0 / 7.0
    direction_deg: Angle = 0.0


class TableWind(Strict):
    """Piecewise-linear speed and direction against altitude.

    ``file`` is a CSV with columns ``altitude_m, speed_m_s[, direction_deg]``, relative
    to the scenario file, or a built-in table name (``vhatb-design``).
    """

    profile: Literal["table"]
    file: FileName


WindProfile = Annotated[Union[UniformWind, PowerLawWind, TableWind], Field(discriminator="profile")]


class GustShape(str, Enum):
    one_minus_cosine = "one-minus-cosine"
    step = "step"
    ramp = "ramp"


class Axis(str, Enum):
    x = "x"
    y = "y"
    z = "z"


class Gust(Strict):
    """A discrete gust added to the steady wind.

    ``one-minus-cosine``: (A/2)(1 - cos(2 pi (t - start)/duration)) during
    [start, start + duration], zero outside. ``ramp``: rises linearly from 0 to A over
    ``duration`` then holds. ``step``: a smooth step that rises over ``duration``
    as (A/2)(1 - cos(pi (t - start)/duration)) then holds (``duration`` is the rise time).
    Applied only between the ``altitude`` limits, with cosine tapers of ``taper`` metres
    outside them so that the wind stays continuous in altitude.
    """

    shape: GustShape = GustShape.one_minus_cosine
    axis: Axis = Axis.x
    amplitude: Number(-340.0, 340.0)  # m/s
    start: Time = 0.0  # s
    duration: Interval = 60.0  # s
    altitude: Optional[Annotated[list[Number(-1.0e4, 1.0e5)], Field(min_length=2, max_length=2)]] = None  # m
    taper: Number(0.0, 1.0e5) = 0.0  # m

    checks: ClassVar[tuple[Check, ...]] = (
        lambda v: f"altitude = {v('altitude')}: the lower limit must be below the upper limit"
        if v("altitude") is not None and not v("altitude")[0] < v("altitude")[1] else None,
    )


TURBULENCE_PROBABILITIES = (2e-1, 1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6)  # rows of MIL-F-8785C Fig. 7
TURBULENCE_W20_KT = {1e-2: 15.0, 1e-3: 30.0, 1e-5: 45.0}  # light, moderate, severe


class Turbulence(Strict):
    """Continuous turbulence added to the wind (:mod:`tetherdyn.environment.turbulence`).

    Sources: spectra, scales and intensities of MIL-F-8785C (1980) sec. 3.7.2 and Fig. 7
    (intensity against altitude by probability of exceedance; the table as in JSBSim's
    FGWinds.cpp) and MIL-HDBK-1797 (1997) app. B (same laws; its Dryden form uses L/2);
    low-altitude W_20 of 15, 30, 45 kt for light (1e-2), moderate (1e-3) and severe (1e-5);
    Davenport coherence (A. G. Davenport, QJRMS 87, 1961; decay C = 10 for vertical
    separations as in E. Simiu and R. H. Scanlan, Wind Effects on Structures, 1996) [R] or the
    IEC 61400-1 ed. 3 exponential coherence (L_c = 8.1 x 42 m); Taylor's frozen turbulence;
    synthesis after P. S. Veers, SAND88-0152 (1988). Over the sea surface ESDU 85020 would
    give the boundary-layer intensities; the MIL low-altitude law stands in for the lowest
    600 m here.
    """

    model: Literal["von_karman", "dryden"] = "von_karman"
    # -, a row of MIL-F-8785C Fig. 7: 1e-2 light, 1e-3 moderate, 1e-5 severe (the design level)
    probability_of_exceedance: Number(1e-6, 0.2) = 1e-5
    wind_speed_20ft: Optional[WindSpeed] = None  # m/s, W_20 of the low-altitude law (default by probability)
    intensity_scale: Number(0.0, 10.0) = 1.0  # -, multiplies every sigma
    components: Annotated[list[Literal["u", "v", "w"]], Field(min_length=1, max_length=3)] = Field(
        default_factory=lambda: ["u", "v", "w"])  # u along the mean wind, v across, w vertical
    coherence: Literal["davenport", "iec"] = "davenport"
    coherence_decay: Number(0.1, 100.0) = 10.0  # -, Davenport's C in exp(-C f dz / U)
    coherence_length: Number(1.0, 1.0e5) = 340.2  # m, IEC L_c in exp(-12 sqrt((f dz/U)^2 + (0.12 dz/L_c)^2))
    seed: Annotated[int, Field(strict=True, ge=0, le=2**63 - 1)] = 0  # random seed (a sweep varies it)
    cutoff_frequency: Number(0.01, 20.0) = 0.5  # Hz, no content above; the grid step is 1/(8 f_c)
    duration: Optional[Interval] = None  # s, length of the field (default: the run's)
    ramp: Time = 60.0  # s, cosine ramp-in from the steady state
    # the balloon's wind filtered by the aerodynamic admittance of its size (Vickery 1965,
    # in J. D. Holmes, Wind Loading of Structures, 2015) [R]: it does not feel smaller eddies
    balloon_admittance: Flag = True

    checks: ClassVar[tuple[Check, ...]] = (
        lambda v: f"probability_of_exceedance = {v('probability_of_exceedance'):g}: allowed are "
        f"{', '.join(f'{p:g}' for p in TURBULENCE_PROBABILITIES)} (the rows of MIL-F-8785C Fig. 7)"
        if v("probability_of_exceedance") is not None and not any(
            math.isclose(v("probability_of_exceedance"), p, rel_tol=1e-9)
            for p in TURBULENCE_PROBABILITIES) else None,
        lambda v: f"probability_of_exceedance = {v('probability_of_exceedance'):g}: MIL-F-8785C "
        "gives the low-altitude W_20 only for 1e-2, 1e-3, 1e-5: give wind_speed_20ft"
        if v("probability_of_exceedance") is not None and v("wind_speed_20ft") is None
        and not any(math.isclose(v("probability_of_exceedance"), p, rel_tol=1e-9)
                    for p in TURBULENCE_W20_KT) else None,
        lambda v: f"components = {v('components')}: each of u, v, w at most once"
        if v("components") is not None and len(set(v("components"))) != len(v("components"))
        else None,
    )

    @property
    def table_probability(self) -> float:
        """The Fig. 7 row this ``probability_of_exceedance`` names."""
        return min(TURBULENCE_PROBABILITIES,
                   key=lambda p: abs(math.log(p) - math.log(self.probability_of_exceedance)))

    def w20(self) -> float:
        """W_20 [m/s]: ``wind_speed_20ft`` or MIL-F-8785C's for the probability."""
        if self.wind_speed_20ft is not None:
            return self.wind_speed_20ft
        return TURBULENCE_W20_KT[self.table_probability] * 0.514444


class Environment(Strict):
    atmosphere: AtmosphereKind = AtmosphereKind.ussa1976
    air_density: Number(1.0e-6, 2.0e4) = 1.225  # kg/m^3, atmosphere = "constant" (1025: water)
    temperature_offset: Number(-60.0, 60.0) = 0.0  # K, added to USSA-1976
    gravity: Number(1.0e-3, 100.0) = 9.80665  # m/s^2
    wind: WindProfile = Field(default_factory=lambda: UniformWind(profile="uniform"))
    wind_scale: Number(0.0, 10.0) = 1.0  # multiplies the steady wind profile
    gusts: list[Gust] = Field(default_factory=list)
    turbulence: Optional[Turbulence] = None  # continuous turbulence (none by default)


# --------------------------------------------------------------------------- tether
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
    """

    axial_tension: Number(1.0e3, 1.0e11) = 840.0e6  # Pa, 0.6 x 1400 MPa
    axial_compression: Number(1.0e3, 1.0e11) = 141.0e6  # Pa, 0.6 x 235 MPa
    hoop_tension: Number(1.0e3, 1.0e11) = 560.0e6  # Pa, 0.4 x 1400 MPa
    hoop_compression: Number(1.0e3, 1.0e11) = 94.0e6  # Pa, 0.4 x 235 MPa
    required_strength_ratio: Number(1.0, 100.0) = 3.0  # -, creep rupture (aramid)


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


# --------------------------------------------------------------------------- ends
class BaseKind(str, Enum):
    fixed = "fixed"
    prescribed = "prescribed"
    ship = "ship"
    free = "free"


class HarmonicMotion(Strict):
    """r(t) = position + amplitude * sin(2 pi t / period + phase)."""

    kind: Literal["harmonic"]
    amplitude: Annotated[list[Number(-1.0e5, 1.0e5)], Field(min_length=3, max_length=3)]  # m
    period: Interval  # s
    phase_deg: Angle = 0.0
    start: Time = 0.0  # s, motion starts (with zero displacement) at this time


class TableMotion(Strict):
    """CSV with columns ``time_s, x_m, y_m[, z_m]``, linear interpolation."""

    kind: Literal["table"]
    file: FileName


Motion = Annotated[Union[HarmonicMotion, TableMotion], Field(discriminator="kind")]


class ShipInput(str, Enum):
    """What the controller commands (docs/control.md, "Ship input models")."""

    thrust = "thrust"  # the thrusters' force [N] on the ship's mass
    motion = "motion"  # the ship's acceleration [m/s^2], followed by its DP loop


class DynamicPositioning(Strict):
    """The ship's own position loop for ``input = "motion"``: thrust = steady thrust
    + M a_ref + M (omega^2 (r_ref - r) + 2 zeta omega (v_ref - v)), M the ship's mass plus
    added mass per body axis, limited per thruster group. DP position loops are tuned to
    natural periods of ~1-3 min, below the wave frequencies (Fossen 2011, Handbook of Marine
    Craft Hydrodynamics and Motion Control, ch. 12-13: omega_n ~ 0.03-0.1 rad/s) [R/A];
    omega -> infinity gives the ideal kinematic base."""

    natural_frequency: Number(1.0e-4, 1.0e3, above=True) = 0.05  # rad/s
    damping_ratio: Number(0.0, 10.0, above=True) = 0.8  # -


class Ship(Strict):
    """Surface vessel carrying the base: a horizontal point mass pushed by its thrusters.

    Defaults: a large dynamically positioned drillship of the Saipem 12000 class
    (displacement 96,000 t, 48 MW installed; shipsandoil.co.uk, "Saipem 12000"), length
    ~228 m, draught ~12 m. ``added_mass``, ``linear_damping``, ``quadratic_damping`` and
    ``max_thrust`` are the sway (beam-on) values and, unless the ``surge_`` keys are given,
    the surge values too (an isotropic ship: this overstates the surge inertia and
    resistance, docs/control.md). The surge axis points along ``heading_deg``.
    """

    # kg: displaced mass, 96,000 t rounded up (Saipem 12000) [V]
    mass: Number(1.0, 1.0e10) = 1.0e8
    # kg: low-frequency sway added mass ~0.5-1 of the displaced mass for a ship hull, surge
    # ~0.05 (Faltinsen 1990, Sea Loads on Ships and Offshore Structures, ch. 3-5) [R]; 0.5 taken
    added_mass: Mass = 5.0e7
    # N s/m: low-speed linear damping, time constant (mass + added mass)/c1 = 300 s, inside the
    # 100-1000 s of DP vessel models (Fossen 2011, Handbook of Marine Craft Hydrodynamics and
    # Motion Control, ch. 6-7) [R/A]
    linear_damping: Number(0.0, 1.0e12) = 5.0e5
    # N s^2/m^2: beam-on current drag 0.5 rho_w C_D L T = 0.5 x 1025 x 0.7 x 228 m x 12 m
    # ~ 1e6 (Faltinsen 1990, ch. 10, C_D ~ 0.6-0.8 for a ship broadside) [R]; head-on is
    # ~6e4 (2.4 MN at 6 m/s transit, from ~15 MW effective power)
    quadratic_damping: Number(0.0, 1.0e12) = 1.0e6
    # N per horizontal axis: six ~5.5 MW azimuth thrusters x ~0.15 N/W specific thrust of a
    # nozzle thruster in the DP speed range (0.14-0.21 N/W, Kongsberg "A thruster system that
    # improves positioning power", yumpu.com) ~ 5 MN, less ~30 % thruster-hull and
    # thruster-thruster interaction (Bulten & Stoltenkamp, DP Conference 2013) [R/A]
    max_thrust: Number(0.0, 1.0e10, above=True) = 3.0e6
    # m/s: ~4 kn, a dynamic-tracking speed for a vessel towing a 20 km tether; transit is ~6 m/s [A]
    max_speed: Number(0.0, 340.0, above=True) = 2.0
    # m/s^2: the thrust limit binds first (3 MN / 1.5e8 kg = 0.02 m/s^2); this bound applies
    # when more thrust per mass is given [A]
    max_acceleration: Number(0.0, 100.0, above=True) = 0.05
    # deg: direction of the bow (surge axis) from +x towards +y; the body axes rotate the
    # thrust, the added mass and the resistance
    heading_deg: Angle = 0.0
    # surge values (default: the sway values above). Head-on a ship hull has ~0.05 of its
    # displaced mass as added mass (Faltinsen 1990, ch. 3-5) [R] and ~6e4 N s^2/m^2 quadratic
    # drag (see quadratic_damping) [R]
    surge_added_mass: Optional[Mass] = None  # kg
    surge_linear_damping: Optional[Number(0.0, 1.0e12)] = None  # N s/m
    surge_quadratic_damping: Optional[Number(0.0, 1.0e12)] = None  # N s^2/m^2
    surge_max_thrust: Optional[Number(0.0, 1.0e10, above=True)] = None  # N, surge thruster group
    input: ShipInput = ShipInput.thrust  # what the controller commands
    dp: DynamicPositioning = Field(default_factory=DynamicPositioning)  # for input = "motion"

    def surge(self, key: str) -> float:
        """The surge value of ``key`` (added_mass, linear_damping, quadratic_damping,
        max_thrust): ``surge_<key>`` when given, else the sway value."""
        value = getattr(self, f"surge_{key}")
        return getattr(self, key) if value is None else value


class Base(Strict):
    kind: BaseKind = BaseKind.fixed
    position: Vector3 = Field(default_factory=lambda: [0.0, 0.0, 0.0])  # m
    clamped: Flag = False  # fix the first element's direction (bending)
    clamp_direction: Direction = Field(default_factory=lambda: [0.0, 0.0, 1.0])
    motion: Optional[Motion] = None  # for kind = "prescribed"
    ship: Optional[Ship] = None  # for kind = "ship"
    at_sea: Optional[bool] = None  # base on the sea surface z = 0 (steady-state checks); default: a ship

    checks: ClassVar[tuple[Check, ...]] = (
        lambda v: "kind = 'prescribed' needs a [base.motion] table"
        if v("kind") == "prescribed" and v("motion") is None else None,
        lambda v: f"[base.motion] is only used with kind = 'prescribed', not {v('kind')!r}"
        if v("kind") != "prescribed" and v("motion") is not None else None,
        lambda v: f"clamped = true needs kind = 'fixed' or 'prescribed', not {v('kind')!r}"
        if v("clamped") and v("kind") not in ("fixed", "prescribed") else None,
    )

    @model_validator(mode="after")
    def _default_ship(self) -> "Base":
        if self.kind is BaseKind.ship and self.ship is None:
            self.ship = Ship()
        return self


class TopKind(str, Enum):
    balloon = "balloon"
    pinned = "pinned"
    free = "free"


class Top(Strict):
    kind: TopKind = TopKind.balloon
    position: Optional[Vector3] = None  # m, for kind = "pinned"
    clamped: Flag = False
    clamp_direction: Direction = Field(default_factory=lambda: [0.0, 0.0, -1.0])

    checks: ClassVar[tuple[Check, ...]] = (
        lambda v: "kind = 'pinned' needs position = [x, y, z]"
        if v("kind") == "pinned" and v("position") is None else None,
        lambda v: "clamped = true needs kind = 'pinned'" if v("clamped") and v("kind") != "pinned" else None,
    )


# --------------------------------------------------------------------------- simulation
class Solver(str, Enum):
    auto = "auto"
    bdf = "bdf"
    radau = "radau"
    lsoda = "lsoda"
    rk45 = "rk45"
    dop853 = "dop853"


def _initial(value: str) -> str:
    """``"steady"``, ``"vertical"`` or ``"from FILE.nc"``."""
    if value in ("steady", "vertical"):
        return value
    if value.startswith("from "):
        check_file_name(value[len("from "):])
        return value
    raise ValueError("allowed are 'steady', 'vertical' or 'from FILE.nc'")


class Simulation(Strict):
    duration: Interval = 600.0  # s
    output_interval: Interval = 1.0  # s
    initial: Annotated[str, Field(strict=True), AfterValidator(_initial)] = "steady"
    solver: Solver = Solver.auto
    rtol: Number(1.0e-13, 0.5) = 1e-6
    atol_position: Number(1.0e-15, 1.0) = 1e-6  # m, scaled by the tether length
    # what atol_position resolves (tetherdyn.solvers.simulate.absolute_tolerances): "force" the
    # element forces as well as the coordinates (accurate stresses); "length" the
    # coordinates only (0.1.0's tolerances, cheaper, stresses less accurate)
    tolerance_basis: Literal["force", "length"] = "force"
    checkpoint_interval: Optional[Interval] = None  # s of simulated time


class ControlWeights(Strict):
    """LQR cost by Bryson's rule: each term weighted by 1 / (its allowed size)^2.

    J = integral of (dz/altitude)^2 + (dsigma/stress)^2 + (d(y_balloon - y_ship)/lean)^2
    + sum over x, y of (dx_ship/ship_displacement)^2 + (v_ship/ship_speed)^2
    + effort (du/thrust)^2 dt (docs/control.md). The lean term is there because the
    altitude and the stress are even in the out-of-plane deflection about the in-plane
    steady state, so their linearisation does not see it.
    """

    altitude: Number(1.0e-6, 1.0e6) = 3.0  # m, allowed balloon altitude deviation
    stress: Number(1.0e-3, 1.0e12) = 3.0e6  # Pa, allowed deviation of the maximum longitudinal stress
    ship_displacement: Number(1.0e-6, 1.0e7) = 500.0  # m, per horizontal axis
    ship_speed: Number(1.0e-6, 340.0) = 1.0  # m/s, per horizontal axis
    lean: Number(1.0e-6, 1.0e6) = 30.0  # m, allowed out-of-plane offset balloon_y - ship_y
    thrust: Optional[Number(1.0e-3, 1.0e12)] = None  # N per axis (default: ship.max_thrust)
    effort: Number(1.0e-9, 1.0e9) = 1.0  # multiplies the thrust terms: the trade-off knob


class IntegralAction(Strict):
    """Integrators in the LQR (station keeping; docs/control.md): xi' = z - z_set for the
    named outputs z, weighed by Bryson's rule with ``allowance`` [unit s] and fed back with
    the state. ``balloon_altitude`` is accepted by the schema but refused at design: in a
    steady wind the steady altitude does not depend on where the ship is held, so no
    integrator can zero it at rest (the rank condition of integral action fails)."""

    enabled: Flag = True
    outputs: Annotated[list[Literal["ship_x", "ship_y", "balloon_altitude"]],
                       Field(min_length=1, max_length=3)] = Field(
        default_factory=lambda: ["ship_x", "ship_y"])
    allowance: Number(1.0e-6, 1.0e12) = 1.0e5  # m s, allowed size of each integral (Bryson): 500 m for 200 s
    # m, commanded station (x, y) relative to the steady position
    station: Annotated[list[Coordinate], Field(min_length=2, max_length=2)] = Field(
        default_factory=lambda: [0.0, 0.0])
    # anti-windup under the thrust, speed and acceleration limits: back-calculation (the
    # integrators are driven back by the cut thrust over tracking_time), conditional (frozen
    # while a limit cuts the command) or none
    anti_windup: Literal["back-calculation", "conditional", "none"] = "back-calculation"
    tracking_time: Number(1.0e-3, 1.0e6) = 30.0  # s, back-calculation time constant

    checks: ClassVar[tuple[Check, ...]] = (
        lambda v: f"outputs = {v('outputs')}: each output at most once"
        if len(set(v("outputs"))) != len(v("outputs")) else None,
    )


class Sensor(Strict):
    """One measured signal: white noise of standard deviation ``noise`` per sample [signal
    unit], sampled at ``rate`` [Hz] (at least once per control interval), available ``delay``
    [s] after it was taken (rounded up to whole control intervals by the estimator)."""

    noise: Number(0.0, 1.0e12, above=True)
    rate: Number(0.0, 1.0e6, above=True)  # Hz
    delay: Number(0.0, 1.0e3)  # s


# data-sheet figures per sensor (sources in the Sensors docstring): noise per sample [unit],
# sample rate [Hz], delay [s]
SENSOR_DEFAULTS = {
    # m per horizontal axis (0.01 m + 1 ppm CEP ~ 0.02 m, rounded up to 0.05 m for a ship's
    # antenna lever arm and multipath at sea)
    "ship_position": {"noise": 0.05, "rate": 20.0, "delay": 0.05},
    # m/s per horizontal axis (ZED-F9P velocity accuracy 0.05 m/s)
    "ship_velocity": {"noise": 0.05, "rate": 20.0, "delay": 0.05},
    # m per axis, x y z (0.03 m CEP horizontal, 0.06 m vertical: 0.06 m for all three)
    "balloon_position": {"noise": 0.06, "rate": 10.0, "delay": 0.2},
    # N, tension of the base element (0.25 % of a 10 MN load pin)
    "base_tension": {"noise": 2.5e4, "rate": 100.0, "delay": 0.01},
    # rad, the base element's inclination in the x-z and y-z planes (0.0025 deg)
    "base_angle": {"noise": 4.4e-5, "rate": 10.0, "delay": 0.05},
    # N, tension of the top element at the balloon (as the base load pin, over the radio link)
    "top_tension": {"noise": 2.5e4, "rate": 100.0, "delay": 0.2},
}


class Sensors(Strict):
    """Data-sheet figures of the sensors the estimator can use (docs/control.md, section 5);
    a table given in a scenario replaces only the keys it names (SENSOR_DEFAULTS for the rest).

    Sources: u-blox ZED-F9P (data sheet UBX-17051259): RTK horizontal accuracy 0.01 m + 1 ppm
    CEP, velocity accuracy 0.05 m/s, RTK navigation rate up to 20 Hz; the balloon's receiver is
    a moving-base RTK rover 20 km from the ship's, 0.01 m + 20 km x 1 ppm = 0.03 m CEP
    (vertical ~2x). Strainsert sheave load pin (catalogue, "load pins for sheave
    applications"): non-repeatability +-0.25 % F.S., for a 10 MN pin 25 kN. Murata SCA121T
    dual-axis inclinometer (data sheet 82 1274 00 A): resolution 0.0025 deg in 10 Hz
    bandwidth, -3 dB at 18 Hz. Delays are assumptions [A]: receiver latency of one epoch,
    a 0.2 s radio link from the balloon, a 10 ms load-pin amplifier.
    """

    ship_position: Sensor = Field(default_factory=lambda: Sensor(**SENSOR_DEFAULTS["ship_position"]))
    ship_velocity: Sensor = Field(default_factory=lambda: Sensor(**SENSOR_DEFAULTS["ship_velocity"]))
    balloon_position: Sensor = Field(default_factory=lambda: Sensor(**SENSOR_DEFAULTS["balloon_position"]))
    base_tension: Sensor = Field(default_factory=lambda: Sensor(**SENSOR_DEFAULTS["base_tension"]))
    base_angle: Sensor = Field(default_factory=lambda: Sensor(**SENSOR_DEFAULTS["base_angle"]))
    top_tension: Sensor = Field(default_factory=lambda: Sensor(**SENSOR_DEFAULTS["top_tension"]))

    @model_validator(mode="before")
    @classmethod
    def _data_sheet_defaults(cls, data: Any) -> Any:
        if not isinstance(data, Mapping):
            return data
        return {k: ({**SENSOR_DEFAULTS[k], **v} if k in SENSOR_DEFAULTS and isinstance(v, Mapping) else v)
                for k, v in data.items()}


class EstimatorWeights(Strict):
    """Changes to [control.weights] (same keys and units) for the gain flown on the estimate;
    a key left out keeps the scenario's value."""

    altitude: Optional[Number(1.0e-6, 1.0e6)] = None  # m
    stress: Optional[Number(1.0e-3, 1.0e12)] = None  # Pa
    ship_displacement: Optional[Number(1.0e-6, 1.0e7)] = None  # m
    ship_speed: Optional[Number(1.0e-6, 340.0)] = None  # m/s
    lean: Optional[Number(1.0e-6, 1.0e6)] = None  # m
    effort: Optional[Number(1.0e-9, 1.0e9)] = None


class Estimator(Strict):
    """Output feedback (LQG): a steady-state Kalman filter on the sampled linear model fed
    by the ``use``d sensors replaces the full state (docs/control.md)."""

    enabled: Flag = False  # false: full-state feedback
    use: Annotated[list[Literal["ship_position", "ship_velocity", "balloon_position", "base_tension",
                                "base_angle", "top_tension"]], Field(min_length=1, max_length=6)] = Field(
        default_factory=lambda: ["ship_position", "ship_velocity", "balloon_position", "base_tension",
                                 "base_angle"])
    sensors: Sensors = Field(default_factory=Sensors)
    # m/s, standard deviation of the wind offsets the filter expects per control interval
    # (process noise on every wind band of the linear model)
    wind_noise: Number(0.0, 340.0, above=True) = 0.1
    # N, loop-transfer recovery (Doyle & Stein 1979): standard deviation of a fictitious thrust
    # noise per interval added to the filter's process noise, q^2 Gamma_u Gamma_u^T (a motion
    # input: q / ship mass on its acceleration); 0 = the plain Kalman filter
    recovery_thrust: Number(0.0, 1.0e12) = 1.5e6
    # the gain flown on the estimate: these keys replace control.weights' (robustness: a tighter
    # ship-speed allowance damps the ship and widens the margin at the loop's crossover, so that
    # the filter recovers it with little fictitious noise; docs/control.md, section 10)
    weights: EstimatorWeights = Field(default_factory=lambda: EstimatorWeights(ship_speed=0.5))
    seed: Annotated[int, Field(strict=True, ge=0)] = 0  # measurement-noise generator

    checks: ClassVar[tuple[Check, ...]] = (
        lambda v: f"use = {v('use')}: each sensor at most once"
        if len(set(v("use"))) != len(v("use")) else None,
    )


class Mpc(Strict):
    """Model-predictive control (condensed QP, OSQP) in place of the LQR law: the same cost,
    the ship's thrust, speed and acceleration limits as constraints (docs/control.md)."""

    enabled: Flag = False
    horizon: Annotated[int, Field(strict=True, ge=1, le=500)] = 60  # steps of the control interval
    # control moves: the input is held in blocks of this many steps (move blocking)
    block: Annotated[int, Field(strict=True, ge=1, le=100)] = 5


class Control(Strict):
    """Feedback of the ship's thrust on the deviations from the steady state: LQR (full state
    or, with [control.estimator], a Kalman filter), with integral action, or MPC."""

    enabled: Flag = True
    gain_file: Optional[FileName] = None  # K.nc of `tetherdyn control`; default: designed at start
    interval: Number(1.0e-3, 1.0e4) = 1.0  # s, zero-order hold between thrust updates
    weights: ControlWeights = Field(default_factory=ControlWeights)
    integral: IntegralAction = Field(default_factory=IntegralAction)
    estimator: Estimator = Field(default_factory=Estimator)
    mpc: Mpc = Field(default_factory=Mpc)


MAX_STORED_VALUES = 2.0e7  # output samples x nodes (positions and velocities ~ 1 GB)


def _sample_budget(duration: float, interval: float, elements: int) -> Optional[str]:
    """Refuse runs whose stored samples would not fit in memory."""
    values = (math.floor(duration / interval) + 1) * (elements + 1)
    if values <= MAX_STORED_VALUES:
        return None
    return (f"simulation.duration = {duration:g} s with output_interval = {interval:g} s and "
            f"{elements} elements stores {values:.3g} node samples: at most {MAX_STORED_VALUES:.0e} "
            "allowed (shorten the run or sample less often)")


class Scenario(Strict):
    """A whole scenario: environment, tether, balloon, base and top ends, simulation, control."""

    name: SafeName  # names the default output files: see NAME_RULE
    description: Annotated[str, Field(strict=True, max_length=10000)] = ""
    environment: Environment = Field(default_factory=Environment)
    tether: Tether
    balloon: Optional[Balloon] = None
    base: Base = Field(default_factory=Base)
    top: Top = Field(default_factory=Top)
    simulation: Simulation = Field(default_factory=Simulation)
    control: Optional[Control] = None

    # Where the scenario came from (set by the loader; not part of the TOML).
    _source_dir: Optional[Path] = PrivateAttr(default=None)
    _toml_text: str = PrivateAttr(default="")

    @property
    def source_dir(self) -> Optional[Path]:
        """Directory of the scenario's TOML file (the built-in folder for a built-in); relative
        file names in the scenario (wind tables, motion tables) are resolved against it."""
        return self._source_dir

    @property
    def toml_text(self) -> str:
        """TOML text that reproduces this scenario: the file as read when no overrides were
        applied, otherwise the normalised text with the overrides folded in."""
        return self._toml_text

    checks: ClassVar[tuple[Check, ...]] = (
        lambda v: "top.kind = 'balloon' needs a [balloon] table"
        if v("top", "kind") == "balloon" and v("balloon") is None else None,
        lambda v: f"[balloon] is given but top.kind = {v('top', 'kind')!r}"
        if v("top", "kind") != "balloon" and v("balloon") is not None else None,
        lambda v: "a free bottom end needs top.kind = 'pinned' (a hanging tether)"
        if v("base", "kind") == "free" and v("top", "kind") != "pinned" else None,
        lambda v: "clamped ends need the extensible model with bending"
        if v("tether", "model") == "inextensible" and (v("base", "clamped") or v("top", "clamped")) else None,
        lambda v: f"[control] needs base.kind = 'ship', not {v('base', 'kind')!r}"
        if v("control") is not None and v("base", "kind") != "ship" else None,
        lambda v: _sample_budget(v("simulation", "duration"), v("simulation", "output_interval"),
                                 v("tether", "elements")),
    )
