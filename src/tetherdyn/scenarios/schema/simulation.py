"""Scenario schema, ``[simulation]``: duration, output interval, initial state, time
integrator and its tolerances, checkpoints (s, m).
"""
from __future__ import annotations

from enum import Enum
from typing import Annotated, Literal, Optional

from pydantic import AfterValidator, Field

from tetherdyn.scenarios.fields import (
    Interval,
    Number,
    Strict,
    check_file_name,
)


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
