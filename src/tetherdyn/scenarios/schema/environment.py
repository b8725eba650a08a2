"""Scenario schema, ``[environment]``: the atmosphere, the steady wind profile (uniform, power
law, table), discrete gusts and continuous turbulence (MIL-F-8785C). SI units; speeds in m/s,
altitudes in m, ``_deg`` angles in degrees.
"""
from __future__ import annotations

import math
from enum import Enum
from typing import Annotated, ClassVar, Literal, Optional, Union

from pydantic import Field

from tetherdyn.scenarios.fields import (
    Angle,
    Check,
    FileName,
    Flag,
    Interval,
    Number,
    Strict,
    Time,
    WindSpeed,
)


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
