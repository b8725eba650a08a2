"""The steady-state report and the length search (docs/steady-state.md).

:func:`steady_state` adds what users read off a steady state of
:func:`tetherdyn.solvers.steady.solve_steady` (balloon position, blow-down, altitude loss
against still air, tensions, stresses, the end forces of :mod:`tetherdyn.model.end_forces`)
and the physical checks that apply to the case as warnings; :class:`SteadyStateReport`
saves and loads it as netCDF. :func:`length_for_altitude` finds the tether length that puts
the balloon at a target altitude.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from tetherdyn.errors import ScenarioError, SteadyStateError
from tetherdyn.model.end_forces import end_forces
from tetherdyn.model.extensible import TetherModel
from tetherdyn.scenarios.schema.ends import BaseKind, TopKind
from tetherdyn.scenarios.schema.scenario import Scenario
from tetherdyn.solvers.steady import (
    NOT_FOUND,
    SteadyState,
    as_scenario,
    solve_steady,
    stresses,
    with_length,
)


@dataclass
class SteadyStateReport:
    """A steady state with the quantities users read off it (SI units, angles in rad).

    Positions are absolute; ``balloon_position`` is the top node's (with or without
    a balloon), offsets are measured from the base position. ``blow_down_angle`` is the
    angle of the base-to-balloon chord from the vertical, ``top_angle`` and
    ``base_angle`` those of elements N and 1. ``altitude_loss`` is the still-air
    altitude of the top minus the steady one. ``base_force`` is the force the tether
    exerts on the base, ``thrust`` the ship's steady thrust (zero for other bases).
    """

    scenario_name: str
    scenario_toml: str
    converged: bool
    residual: float
    iterations: int
    message: str
    length: float  # m, unstretched
    positions: np.ndarray  # (n_nodes, 3) m
    tension: np.ndarray  # (N,) N
    axial_stress: np.ndarray  # (N,) Pa
    bending_stress: np.ndarray  # (n_nodes,) Pa (zeros without bending)
    longitudinal_stress: np.ndarray  # (N,) Pa, axial + larger bending stress of the two ends
    base_force: np.ndarray  # (3,) N, F_A: force of the tether on the base (tetherdyn.model.end_forces)
    top_force: np.ndarray  # (3,) N, F_B: force of the tether on the balloon or top support
    thrust: np.ndarray  # (3,) N
    balloon_position: np.ndarray  # (3,) m
    downwind_offset: float  # m
    crosswind_offset: float  # m
    blow_down_angle: float  # rad
    top_angle: float  # rad
    base_angle: float  # rad
    still_air_positions: np.ndarray  # (n_nodes, 3) m
    still_air_tension: np.ndarray  # (N,) N
    still_air_converged: bool
    altitude_loss: float  # m
    warnings: list = field(default_factory=list)
    state: np.ndarray = None  # type: ignore[assignment]  y = [q, 0] of the model

    @property
    def balloon_altitude(self) -> float:
        return float(self.balloon_position[2])

    def summary(self) -> dict:
        """Scalars and short lists for printing and ``--json`` (still-air values are None
        when there is no still-air equilibrium)."""

        def still(value):
            return float(value) if self.still_air_converged else None

        return {
            "scenario": self.scenario_name, "converged": self.converged,
            "residual": self.residual, "iterations": self.iterations, "message": self.message,
            "tether_length_m": self.length, "elements": int(self.tension.size),
            "balloon_altitude_m": self.balloon_altitude,
            "downwind_offset_m": self.downwind_offset, "crosswind_offset_m": self.crosswind_offset,
            "blow_down_angle_deg": math.degrees(self.blow_down_angle),
            "top_angle_deg": math.degrees(self.top_angle),
            "base_angle_deg": math.degrees(self.base_angle),
            "still_air_altitude_m": still(self.still_air_positions[-1, 2]),
            "altitude_loss_m": still(self.altitude_loss),
            "top_tension_N": float(self.tension[-1]), "base_tension_N": float(self.tension[0]),
            "min_tension_N": float(self.tension.min()),
            "still_air_min_tension_N": still(self.still_air_tension.min()),
            "max_axial_stress_Pa": float(self.axial_stress.max()),
            "max_longitudinal_stress_Pa": float(self.longitudinal_stress.max()),
            "max_stress_element": int(np.argmax(self.longitudinal_stress)) + 1,
            "base_force_N": self.base_force.tolist(), "top_force_N": self.top_force.tolist(),
            "thrust_N": self.thrust.tolist(),
            "min_node_altitude_m": float(self.positions[:, 2].min()),
            "warnings": list(self.warnings),
        }

    def to_dataset(self):
        """xarray Dataset (node, element, xyz coordinates; units attributes)."""
        import xarray as xr  # noqa: PLC0415

        from tetherdyn import __version__  # noqa: PLC0415
        from tetherdyn.io.results import XYZ  # noqa: PLC0415

        def var(dims, values, units, long_name):
            return (dims, np.asarray(values, float), {"units": units, "long_name": long_name})

        n_nodes = self.positions.shape[0]
        data = {
            "position": var(("node", "xyz"), self.positions, "m", "node position"),
            "tension": var(("element",), self.tension, "N", "element tension"),
            "axial_stress": var(("element",), self.axial_stress, "Pa", "element axial stress"),
            "bending_stress": var(("node",), self.bending_stress, "Pa", "node bending fibre stress"),
            "longitudinal_stress": var(("element",), self.longitudinal_stress, "Pa",
                                       "axial + larger bending stress of the element's ends"),
            "base_force": var(("xyz",), self.base_force, "N", "force of the tether on the base (F_A)"),
            "top_force": var(("xyz",), self.top_force, "N",
                             "force of the tether on the balloon or top support (F_B)"),
            "thrust": var(("xyz",), self.thrust, "N", "steady ship thrust"),
            "balloon_position": var(("xyz",), self.balloon_position, "m", "top node position"),
            "still_air_position": var(("node", "xyz"), self.still_air_positions, "m",
                                      "node position in still air"),
            "still_air_tension": var(("element",), self.still_air_tension, "N",
                                     "element tension in still air"),
            "state": var(("state",), self.state, "m or m/s", "model state y = [q, 0]"),
        }
        for name, units in (("downwind_offset", "m"), ("crosswind_offset", "m"),
                            ("blow_down_angle", "rad"), ("top_angle", "rad"),
                            ("base_angle", "rad"), ("altitude_loss", "m"),
                            ("residual", "1"), ("length", "m")):
            data[name] = ((), float(getattr(self, name)), {"units": units})
        coords = {"node": np.arange(n_nodes), "element": np.arange(1, n_nodes),
                  "xyz": list(XYZ)}
        attrs = {"scenario_name": self.scenario_name, "scenario_toml": self.scenario_toml,
                 "converged": int(self.converged), "still_air_converged": int(self.still_air_converged),
                 "iterations": self.iterations, "message": self.message,
                 "warnings": "\n".join(self.warnings), "tetherdyn_version": __version__,
                 "kind": "tetherdyn steady state"}
        return xr.Dataset(data, coords=coords, attrs=attrs)

    def save(self, path) -> Path:
        """Write :meth:`to_dataset` to netCDF atomically."""
        from tetherdyn.io.results import write_dataset  # noqa: PLC0415

        return write_dataset(self.to_dataset(), path)

    @classmethod
    def load(cls, path) -> "SteadyStateReport":
        """Read a file written by :meth:`save`."""
        from tetherdyn.io.results import read_dataset  # noqa: PLC0415

        ds = read_dataset(path)
        if ds.attrs.get("kind") != "tetherdyn steady state":
            raise ValueError(f"{path}: not a tetherdyn steady-state file")
        scalars = {k: float(ds[k].values) for k in ("downwind_offset", "crosswind_offset",
                                                   "blow_down_angle", "top_angle", "base_angle",
                                                   "altitude_loss", "residual", "length")}
        arrays = {k: ds[v].values for k, v in (
            ("positions", "position"), ("tension", "tension"), ("axial_stress", "axial_stress"),
            ("bending_stress", "bending_stress"), ("longitudinal_stress", "longitudinal_stress"),
            ("base_force", "base_force"), ("top_force", "top_force"), ("thrust", "thrust"),
            ("balloon_position", "balloon_position"), ("still_air_positions", "still_air_position"),
            ("still_air_tension", "still_air_tension"), ("state", "state")) if v in ds}
        arrays.setdefault("top_force", np.full(3, math.nan))  # files written before 0.2
        notes = [w for w in str(ds.attrs.get("warnings", "")).split("\n") if w]
        return cls(scenario_name=ds.attrs["scenario_name"], scenario_toml=ds.attrs["scenario_toml"],
                   converged=bool(ds.attrs["converged"]),
                   still_air_converged=bool(ds.attrs["still_air_converged"]),
                   iterations=int(ds.attrs["iterations"]), message=ds.attrs["message"],
                   warnings=notes, **scalars, **arrays)


def _angle_from_vertical(vector: np.ndarray) -> float:
    return float(math.atan2(math.hypot(vector[0], vector[1]), vector[2]))


def _node_list(nodes) -> str:
    nodes = list(map(int, nodes))
    return ", ".join(map(str, nodes[:12])) + (f" ... ({len(nodes)} in all)" if len(nodes) > 12 else "")


def initial_guess(path, model: TetherModel) -> np.ndarray:
    """q read from a steady-state file (``tetherdyn steady --out``) or a run's results
    (its last sample), for :func:`solve_steady`. A file with another number of elements
    is interpolated linearly in the node fraction i / N. Raises ValueError naming the
    file and what is wrong with it (never its contents)."""
    from tetherdyn.io.results import read_dataset  # noqa: PLC0415

    try:
        ds = read_dataset(path)
    except FileNotFoundError:
        raise ValueError(f"{path}: no such file") from None
    except (OSError, ValueError, KeyError, TypeError):
        raise ValueError(f"{path}: not a readable netCDF file") from None
    if "position" not in ds:
        raise ValueError(f"{path}: no 'position' variable (not a tetherdyn steady-state or "
                         "results file)")
    r = np.asarray(ds["position"].values, float)
    if r.ndim == 3:
        if r.shape[0] == 0:
            raise ValueError(f"{path}: no samples")
        r = r[-1]
    if r.ndim != 2 or r.shape[1] != 3 or r.shape[0] < 2:
        raise ValueError(f"{path}: 'position' has shape {r.shape}, expected (nodes, 3)")
    if not np.all(np.isfinite(r)):
        raise ValueError(f"{path}: 'position' has non-finite values")
    if r.shape[0] != model.n_nodes:
        have = np.linspace(0.0, 1.0, r.shape[0])
        want = np.linspace(0.0, 1.0, model.n_nodes)
        r = np.column_stack([np.interp(want, have, r[:, a]) for a in range(3)])
    return model.pack(r)[: model.n_dof]


def base_at_sea(scenario: Scenario) -> bool:
    """Whether the base sits on the sea surface z = 0: ``base.at_sea``, by default true
    for a ship only."""
    flag = scenario.base.at_sea
    return scenario.base.kind is BaseKind.ship if flag is None else bool(flag)


def _still_air_checks(model: TetherModel, still: SteadyState, base_z: float) -> list[str]:
    """Warnings on the still-air state (a balloon system: can the balloon hold its tether?)."""
    balloon = model.balloon is not None
    if not still.converged:
        return [f"no still-air equilibrium found ({still.message.removeprefix(NOT_FOUND)})"]
    notes = []
    slack = np.flatnonzero(still.tension <= 0.0) + 1
    if slack.size:
        why = ": the balloon cannot hold the whole tether up" if balloon else ""
        notes.append(f"still air: element(s) {_node_list(slack)} are slack (tension <= 0){why}")
    if balloon:
        notes += _hanging_below_base(model, still.positions, base_z, "still air: ")
    return notes


def _hanging_below_base(model: TetherModel, r: np.ndarray, base_z: float, prefix: str = "") -> list[str]:
    """A balloon's tether that dips below its base carries weight the balloon does not hold."""
    below = np.flatnonzero(r[:, 2] < base_z - 1e-6 * model.tether.length)
    if not below.size:
        return []
    k = below[np.argmin(r[below, 2])]
    return [f"{prefix}the tether hangs below its base (lowest: node {k} at z = {r[k, 2]:.4g} m): "
            "the balloon does not hold the whole tether up"]


def steady_state(source, *, model: TetherModel | None = None, q0: np.ndarray | None = None,
                 initial=None, max_iterations: int = 100) -> SteadyStateReport:
    """The steady state of a scenario under its steady wind, with derived outputs and checks.

    ``source`` is a Scenario, a built-in name or a TOML path (``model`` may be given
    to reuse one built from it); ``q0`` a starting guess, or ``initial`` a file to read
    one from (:func:`initial_guess`); ``max_iterations`` the Newton budget of one start
    (:func:`solve_steady`). Warnings (in the report, never silent), each only where it
    applies: no convergence; with wind, the still-air state (no equilibrium, slack
    elements, and with a balloon a tether hanging below its base: the balloon cannot hold
    it up); slack elements under the wind; a balloon's tether hanging below its base;
    nodes below the sea surface z = 0 when the base is at sea (:func:`base_at_sea`); a
    ship thrust above ``base.ship.max_thrust``.
    """
    from tetherdyn.model.build import build_model  # noqa: PLC0415
    from tetherdyn.scenarios.loader import scenario_to_toml  # noqa: PLC0415

    scenario = as_scenario(source) if model is None else model.scenario
    model = model or build_model(scenario)
    if initial is not None:
        q0 = initial_guess(initial, model)
    wind = model.wind_field.without_gusts()
    st = solve_steady(model, q0, max_iterations=max_iterations)
    f_base, f_top = end_forces(model, 0.0, st.state, wind)
    model.nodes(0.0, st.state)
    windless = not np.any(model.work.wind) and not np.any(model.work.balloon_wind)
    still = st if windless else solve_steady(model, wind_field=wind.scaled(0.0),
                                             max_iterations=max_iterations)
    model.nodes(0.0, st.state)
    moment = model.work.moment.copy()
    axial, bending, longitudinal = stresses(model, st.tension, moment)
    r = st.positions
    base = np.asarray(scenario.base.position, float)
    top = r[-1]
    unit = np.diff(r, axis=0)
    notes = []
    if not st.converged:
        notes.append(f"steady state not converged: {st.message}")
    if not windless:
        notes += _still_air_checks(model, still, base[2])
    slack = np.flatnonzero(st.tension <= 0.0) + 1
    if st.converged and slack.size:
        notes.append(f"element(s) {_node_list(slack)} are slack (tension <= 0) in the steady state")
    if st.converged and model.balloon is not None:
        notes += _hanging_below_base(model, r, base[2])
    if st.converged and base_at_sea(scenario):
        moving = np.any(model.dof >= 0, axis=1)
        below = np.flatnonzero(moving & (r[:, 2] < -1e-6 * model.tether.length))
        if below.size:
            k = below[np.argmin(r[below, 2])]
            notes.append(f"node(s) {_node_list(below)} lie below the sea surface (lowest: node "
                         f"{k} at z = {r[k, 2]:.4g} m); the model has no sea contact, so the "
                         "steady state is unphysical there")
    if model.is_ship:
        limit = scenario.base.ship.max_thrust
        if np.max(np.abs(st.thrust[:2])) > limit:
            notes.append(f"the steady thrust {np.abs(st.thrust[:2]).max():.4g} N exceeds "
                         f"base.ship.max_thrust = {limit:.4g} N")
    return SteadyStateReport(
        scenario_name=scenario.name, scenario_toml=scenario_to_toml(scenario),
        converged=bool(st.converged), residual=float(st.residual), iterations=int(st.iterations),
        message=st.message, length=model.tether.length, positions=r, tension=st.tension,
        axial_stress=axial, bending_stress=bending, longitudinal_stress=longitudinal,
        base_force=f_base, top_force=f_top, thrust=st.thrust,
        balloon_position=top.copy(), downwind_offset=float(top[0] - base[0]),
        crosswind_offset=float(top[1] - base[1]), blow_down_angle=_angle_from_vertical(top - base),
        top_angle=_angle_from_vertical(unit[-1]), base_angle=_angle_from_vertical(unit[0]),
        still_air_positions=still.positions, still_air_tension=still.tension,
        still_air_converged=bool(still.converged),
        altitude_loss=float(still.positions[-1, 2] - top[2]) if still.converged else math.nan,
        warnings=notes, state=st.state)


# --------------------------------------------------------------------------- target altitude
@dataclass
class TargetLength:
    """Result of :func:`length_for_altitude`."""

    length: float  # m, unstretched tether length found
    target: float  # m
    converged: bool
    history: list  # [(length, balloon altitude)] tried
    report: SteadyStateReport  # steady state at ``length``


def length_for_altitude(source, target: float, *, tol: float = 0.01,
                        max_iterations: int = 30) -> TargetLength:
    """Unstretched tether length that puts the top (balloon) at altitude ``target`` [m]
    in the steady wind.

    Safeguarded secant on z_top(L) - target (bisection once a bracket is known; a
    length whose steady solve fails is halved back towards the last good one). Each
    solve starts from the previous shape scaled to the new length. Raises
    :class:`ScenarioError` for a target that cannot be asked (a pinned top, below the base)
    and :class:`SteadyStateError` when it is not reached (e.g. above what the lift can hold).
    """
    from tetherdyn.model.build import build_model  # noqa: PLC0415

    scenario = as_scenario(source)
    if scenario.top.kind is TopKind.pinned:
        raise ScenarioError("top.kind = 'pinned': the top altitude is given, not found")
    base_z = float(scenario.base.position[2])
    if not target > base_z:
        raise ScenarioError(f"target altitude {target} m must be above the base ({base_z} m)")
    history: list = []
    good: list = []  # (L, z, positions)

    def altitude(length):
        model = build_model(with_length(scenario, length))
        q0 = None
        if good:
            l_prev, _, r_prev = min(good, key=lambda g: abs(g[0] - length))
            base = np.asarray(scenario.base.position, float)
            q0 = model.pack(base + (r_prev - base) * (length / l_prev))[: model.n_dof]
        st = solve_steady(model, q0)
        z = float(st.positions[-1, 2]) if st.converged else math.nan
        history.append((float(length), z))
        if st.converged:
            good.append((float(length), z, st.positions))
        return z, model, st

    length = float(scenario.tether.length)
    z, model, st = altitude(length)
    lo = hi = None  # lengths with z below / above the target
    prev = None
    for _ in range(max_iterations):
        if math.isfinite(z):
            if abs(z - target) < tol:
                report = steady_state(None, model=model, q0=st.q)
                return TargetLength(length, target, True, history, report)
            if z < target:
                lo = (length, z) if lo is None or length > lo[0] else lo
            else:
                hi = (length, z) if hi is None or length < hi[0] else hi
            if prev is not None and math.isfinite(prev[1]) and prev[1] != z:
                step_to = length + (target - z) * (length - prev[0]) / (z - prev[1])
            else:
                step_to = length + (target - z) * length / max(z - base_z, 1e-9)
            if lo is not None and hi is not None and not (min(lo[0], hi[0]) < step_to < max(lo[0], hi[0])):
                step_to = 0.5 * (lo[0] + hi[0])
            prev = (length, z)
        else:  # failed solve: go back halfway towards the last good length
            last = good[-1][0] if good else float(scenario.tether.length)
            step_to = 0.5 * (length + last)
        if step_to <= 0.0:
            step_to = 0.5 * length
        length = step_to
        z, model, st = altitude(length)
    best = max((g for g in good), key=lambda g: g[1], default=None)
    raise SteadyStateError(
        f"no tether length found for a balloon altitude of {target:g} m in {max_iterations} "
        f"steps; lengths tried and altitudes: "
        + ", ".join(f"{L:.6g} m -> {zz:.6g} m" for L, zz in history[-6:])
        + (f"; highest steady altitude found {best[1]:.6g} m at length {best[0]:.6g} m" if best else ""))
