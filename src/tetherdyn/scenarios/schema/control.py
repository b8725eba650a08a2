"""Scenario schema, ``[control]``: the feedback of the ship's thrust (docs/control.md): LQR
weights by Bryson's rule, integral action, the sensors and the Kalman filter of output
feedback, MPC. Units as each field says.
"""
from __future__ import annotations

from collections.abc import Mapping
from typing import Annotated, Any, ClassVar, Literal, Optional

from pydantic import Field, model_validator

from tetherdyn.scenarios.fields import (
    Check,
    Coordinate,
    FileName,
    Flag,
    Number,
    Strict,
)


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
    # rad/s, corner of a first-order low-pass on each thrust command designed into the gain
    # (the filter states in the LQR; docs/control.md, section 10); none: no roll-off
    rolloff: Optional[Number(0.0, 1.0e6, above=True)] = None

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
