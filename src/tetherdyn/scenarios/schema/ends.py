"""Scenario schema, ``[base]`` and ``[top]``: the ends of the tether, the base's prescribed
motion and the ship that carries it (mass, water resistance, thrust limits, DP loop). SI units.
"""
from __future__ import annotations

from enum import Enum
from typing import Annotated, ClassVar, Literal, Optional, Union

from pydantic import Field, model_validator

from tetherdyn.scenarios.fields import (
    Angle,
    Check,
    Direction,
    FileName,
    Flag,
    Interval,
    Mass,
    Number,
    Strict,
    Time,
    Vector3,
)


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
