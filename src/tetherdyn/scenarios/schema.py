"""Scenario schema: the pydantic models behind a scenario TOML file.

Every field is SI (m, kg, s, N, Pa); angles in TOML are degrees where the
field name says ``_deg``. Unknown keys are errors (``extra="forbid"``), so a
misspelt option never passes silently. Numbers are strict: ``true`` or ``"2.0"`` is not a
number, ``2.5`` is not an integer; every float is finite and inside a physically sensible
range (the range is in the error message). Cross-field checks of a table run even when
some of its fields are bad, on the fields that are good, so that one validation reports
every problem at once.
"""
from __future__ import annotations

import math
import re
from collections.abc import Callable, Iterator, Mapping
from enum import Enum
from pathlib import Path
from typing import Annotated, Any, ClassVar, Literal, Optional, Union

from pydantic import (
    AfterValidator,
    BaseModel,
    ConfigDict,
    Field,
    PrivateAttr,
    ValidationError,
    model_validator,
)
from pydantic_core import PydanticCustomError


def Number(lo: Optional[float] = None, hi: Optional[float] = None, *, above: bool = False):
    """A strict, finite float in [lo, hi] (``above=True``: lo excluded)."""
    bounds: dict[str, float] = {}
    if lo is not None:
        bounds["gt" if above else "ge"] = lo
    if hi is not None:
        bounds["le"] = hi
    return Annotated[float, Field(strict=True, allow_inf_nan=False, **bounds)]


Flag = Annotated[bool, Field(strict=True)]
Angle = Number(-360.0, 360.0)  # deg
WindSpeed = Number(0.0, 340.0)  # m/s; the drag model is incompressible (below Mach 1)
Coefficient = Number(0.0, 10.0)  # drag and added-mass coefficients
Coordinate = Number(-1.0e7, 1.0e7)  # m
Vector3 = Annotated[list[Coordinate], Field(min_length=3, max_length=3)]
Mass = Number(0.0, 1.0e10)  # kg
Time = Number(0.0, 1.0e7)  # s (about 116 days)
Interval = Number(1.0e-6, 1.0e7)  # s

NAME_PATTERN = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]{0,99}")
NAME_RULE = ("a file stem of 1 to 100 characters: letters A-Z a-z, digits, '.', '_' and '-', "
             "starting with a letter or digit")


def _safe_name(value: str) -> str:
    if not NAME_PATTERN.fullmatch(value):
        raise ValueError(f"must be {NAME_RULE}")
    return value


def _file_name(value: str) -> str:
    if not value.strip() or "\0" in value or len(value) > 4096:
        raise ValueError("must be a file name (not empty, no NUL byte, at most 4096 characters)")
    return value


def _direction(value: list[float]) -> list[float]:
    if math.hypot(*value) == 0.0:
        raise ValueError("must be a direction, not the zero vector")
    return value


SafeName = Annotated[str, Field(strict=True), AfterValidator(_safe_name)]
FileName = Annotated[str, Field(strict=True), AfterValidator(_file_name)]
Direction = Annotated[Vector3, AfterValidator(_direction)]


# --------------------------------------------------------------------------- cross-field checks
class _Unknown(Exception):
    """A value a cross-field check needs is itself invalid or missing: skip the check."""


class Values:
    """Read access to a model's values for cross-field checks: the validated model, or the
    raw input of one that failed (then only values that passed field validation)."""

    def __init__(self, model: type[BaseModel], data: Any, bad: tuple[tuple, ...] = ()):
        self.model, self.data, self.bad = model, data, bad

    def __call__(self, *path: str) -> Any:
        """The value at ``path`` (field names, nested tables allowed); raises _Unknown."""
        if any(loc[: len(path)] == path or path[: len(loc)] == loc for loc in self.bad):
            raise _Unknown
        model, node = self.model, self.data
        for name in path:
            field = model.model_fields.get(name) if model is not None else None
            if isinstance(node, Mapping):
                if name in node:
                    node = node[name]
                elif field is not None and not field.is_required():
                    node = field.get_default(call_default_factory=True)
                else:
                    raise _Unknown
            elif isinstance(node, BaseModel):
                node = getattr(node, name)
            else:
                raise _Unknown
            model = _model_of(field)
        return node.value if isinstance(node, Enum) else node


def _model_of(field: Any) -> Optional[type[BaseModel]]:
    import typing  # noqa: PLC0415

    stack = [field.annotation] if field is not None else []
    while stack:
        tp = stack.pop()
        if isinstance(tp, type) and issubclass(tp, BaseModel):
            return tp
        stack.extend(typing.get_args(tp))
    return None


Check = Callable[[Values], Optional[str]]


class Strict(BaseModel):
    """Base: unknown keys are rejected, values are validated on assignment, no float is
    infinite or NaN. A subclass lists its cross-field checks in ``checks``: each takes the
    :class:`Values` and returns a message (starting with the key at fault) or None."""

    model_config = ConfigDict(extra="forbid", validate_assignment=True, allow_inf_nan=False)
    checks: ClassVar[tuple[Check, ...]] = ()

    @model_validator(mode="wrap")
    @classmethod
    def _cross_checked(cls, data: Any, handler: Callable[[Any], Any]) -> Any:
        try:
            obj = handler(data)
        except ValidationError as exc:
            if not isinstance(data, Mapping):
                raise
            errors = exc.errors()
            bad = tuple(tuple(e["loc"]) for e in errors if e["type"] != CROSS_FIELD)
            extra = list(cls._problems(Values(cls, data, bad)))
            if not extra:
                raise
            raise _error(cls, data, errors, extra) from None
        extra = list(cls._problems(Values(cls, obj)))
        if extra:
            raise _error(cls, obj, [], extra)
        return obj

    @classmethod
    def _problems(cls, values: Values) -> Iterator[str]:
        for check in cls.checks:
            try:
                message = check(values)
            except _Unknown:
                continue
            if message:
                yield message


CROSS_FIELD = "cross_field"  # pydantic error type of a failed cross-field check


def _error(cls: type, data: Any, errors: list, messages: list[str]) -> ValidationError:
    """One ValidationError of pydantic's ``errors`` plus the cross-field ``messages``."""
    details = []
    for e in errors:
        detail = {k: e[k] for k in ("type", "loc", "input", "ctx") if k in e}
        if e["type"] == CROSS_FIELD:
            detail["type"] = PydanticCustomError(CROSS_FIELD, "{message}", e["ctx"])
        details.append(detail)
    details += [{"type": PydanticCustomError(CROSS_FIELD, "{message}", {"message": m}), "loc": (),
                 "input": data} for m in messages]
    return ValidationError.from_exception_data(cls.__name__, details)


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


class Environment(Strict):
    atmosphere: AtmosphereKind = AtmosphereKind.ussa1976
    air_density: Number(1.0e-6, 2.0e4) = 1.225  # kg/m^3, atmosphere = "constant" (1025: water)
    temperature_offset: Number(-60.0, 60.0) = 0.0  # K, added to USSA-1976
    gravity: Number(1.0e-3, 100.0) = 9.80665  # m/s^2
    wind: WindProfile = Field(default_factory=lambda: UniformWind(profile="uniform"))
    wind_scale: Number(0.0, 10.0) = 1.0  # multiplies the steady wind profile
    gusts: list[Gust] = Field(default_factory=list)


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
    buoyancy: Flag = True  # buoyancy of the outer volume in air
    slack: Flag = True  # no compressive axial force
    strength: Optional[Number(0.0, 1.0e12, above=True)] = None  # Pa, wall strength for safety factors
    allowables: Optional[WallAllowables] = None  # composite wall (study strength check)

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
        _file_name(value[len("from "):])
        return value
    raise ValueError("allowed are 'steady', 'vertical' or 'from FILE.nc'")


class Simulation(Strict):
    duration: Interval = 600.0  # s
    output_interval: Interval = 1.0  # s
    initial: Annotated[str, Field(strict=True), AfterValidator(_initial)] = "steady"
    solver: Solver = Solver.auto
    rtol: Number(1.0e-13, 0.5) = 1e-6
    atol_position: Number(1.0e-15, 1.0) = 1e-6  # m, scaled by the tether length
    # what atol_position resolves (tetherdyn.simulate.absolute_tolerances): "force" the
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


class Control(Strict):
    """LQR feedback of the ship's thrust on the deviations from the steady state."""

    enabled: Flag = True
    gain_file: Optional[FileName] = None  # K.nc of `tetherdyn control`; default: designed at start
    interval: Number(1.0e-3, 1.0e4) = 1.0  # s, zero-order hold between thrust updates
    weights: ControlWeights = Field(default_factory=ControlWeights)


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
