"""Can the balloon lift its tether at all? A check before any steady-state solve.

In a steady state the tether and balloon together are held only by the tension at the
base, which pulls down: vertical balance gives lift(z_balloon) - W_tether - (downward drag)
= T_base,z >= 0, where lift(z) = (rho(z) V - m) g is the balloon's net buoyancy and
W_tether = (mu - rho A_out) L g the tether's weight in air (A_out only when the tether is
buoyant). Air density falls with altitude, so the largest lift the balloon can have is at
the base's altitude: if even that is below the tether's weight (taken there too, with the
most buoyancy), there is no steady state, whatever the wind (horizontal wind on a tether
leaning downwind pushes it down, never up).
"""
from __future__ import annotations

from dataclasses import dataclass

from tetherdyn.errors import ScenarioError
from tetherdyn.scenarios.schema.ends import BaseKind


@dataclass(frozen=True)
class LiftBalance:
    """Forces [N] at the base's altitude: the balloon's buoyancy and weight, the tether's
    weight in air."""

    buoyancy: float
    balloon_weight: float
    tether_weight: float

    @property
    def net_lift(self) -> float:
        return self.buoyancy - self.balloon_weight


def lift_balance(model, altitude: float | None = None) -> LiftBalance | None:
    """The :class:`LiftBalance` of a model with a balloon on a tether held at the base,
    with the air at ``altitude`` [m] (default: the base's); None without a balloon, or
    with a free base (then nothing needs lifting)."""
    if not model.has_balloon or model.scenario.base.kind is BaseKind.free:
        return None
    g = model.gravity
    z0 = float(model.scenario.base.position[2]) if altitude is None else altitude
    rho = float(model.atmosphere.density(z0))
    tp, bp = model.tether, model.balloon
    displaced = rho * tp.outer_area if tp.buoyancy else 0.0
    return LiftBalance(buoyancy=rho * bp.volume * g, balloon_weight=bp.mass * g,
                       tether_weight=(tp.mass_per_length - displaced) * tp.length * g)


def check_lift(model) -> None:
    """Raise :class:`ScenarioError` with the numbers when the balloon cannot lift its tether
    (no steady state exists; see the module docstring). Call it before a steady solve."""
    balance = lift_balance(model)
    if balance is None or balance.net_lift >= balance.tether_weight:
        return
    sc = model.scenario
    raise ScenarioError(
        "the balloon cannot lift its tether, so there is no steady state to start from",
        [f"balloon net lift {balance.net_lift:.4g} N (buoyancy {balance.buoyancy:.4g} N - weight "
         f"{balance.balloon_weight:.4g} N at the base altitude, balloon.diameter = "
         f"{sc.balloon.diameter:g} m) < tether weight {balance.tether_weight:.4g} N "
         f"(tether.length = {sc.tether.length:g} m at {model.tether.mass_per_length:.4g} kg/m): "
         "enlarge the balloon, lighten or shorten the tether, or start from "
         "simulation.initial = 'vertical'"])
