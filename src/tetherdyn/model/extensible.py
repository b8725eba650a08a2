"""The assembled tether + balloon + base model: state layout and right-hand side.

State vector ``y = [q, qdot]``: ``q`` holds the free coordinates of the nodes
(node-major, x y z per node, only the axes that are not driven), ``qdot`` their
velocities. Driven coordinates (a fixed or prescribed base, a pinned top, the
clamp nodes next to a clamped end, a ship's vertical) come from kinematics.

The hot path, :func:`evaluate`, is one numba kernel that adds up the force
kernels of :mod:`tetherdyn.physics` and solves each node's 3x3 mass matrix
(node mass plus the normal-only added mass of the adjacent elements, plus the
balloon's added mass at the top node).

The module stays whole (about 500 lines) because the state layout is one contract: laid out by
:func:`build_extensible_model`, held by :class:`TetherModel` and read by :func:`evaluate`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import get_type_hints

import numpy as np
import scipy.sparse as sp
from numba import njit, typeof

from tetherdyn.environment.atmosphere import Atmosphere
from tetherdyn.environment.wind import WindField
from tetherdyn.errors import ScenarioError
from tetherdyn.model.environment import atmosphere_of, wind_field_of
from tetherdyn.model.parameters import (
    BalloonProperties,
    TetherProperties,
    balloon_properties,
    tether_properties,
)
from tetherdyn.physics.balloon import balloon_forces
from tetherdyn.physics.base import (
    MOTION_HARMONIC,
    MOTION_STATIC,
    MOTION_TABLE,
    N_MOTION,
    base_motion_xyz,
    ship_hydrodynamic_xy,
)
from tetherdyn.physics.mass import node_acceleration, node_terms
from tetherdyn.physics.records import Air, BalloonParams, KernelArgs, Nodes, ShipParams, TetherParams, Work
from tetherdyn.physics.ship import N_REFERENCE, dp_thrust_xy, ship_node_acceleration
from tetherdyn.physics.tether import axial_forces, bending_forces, distributed_loads, element_geometry
from tetherdyn.scenarios.schema.ends import BaseKind, TopKind
from tetherdyn.scenarios.schema.scenario import Scenario

SOURCE_BASE, SOURCE_STATIC = 0, 1
AXES = "xyz"


# --------------------------------------------------------------------------- kernel
@njit(cache=True)
def evaluate(t, y, args, dydt):
    """Right-hand side dy/dt of the model at time t [s] (see the module docstring).

    ``args`` is the model's :class:`~tetherdyn.physics.records.KernelArgs`
    (:meth:`TetherModel.kernel_args`). Its work arrays (``args.work``) are overwritten and
    hold the evaluated quantities on return: ``force`` is the total force on each node
    except the ship's water resistance and thrust, ``tension`` the element tensions [N],
    ``moment`` the nodal bending moments [N m], ``wind`` the wind at element midpoints
    [m/s]. Allocates nothing; the force kernels are inlined.
    """
    nodes, tether, air, w = args.nodes, args.tether, args.air, args.work
    dof = nodes.dof
    r, v, force, unit, added = w.r, w.v, w.force, w.unit, w.added
    n_nodes = r.shape[0]
    n_dof = y.shape[0] // 2
    kin_node, kin_offset = nodes.kin_node, nodes.kin_offset
    if kin_node.shape[0] > 0:
        bx, by, bz, bvx, bvy, bvz = base_motion_xyz(t, nodes.motion, nodes.motion_table)
        for m in range(kin_node.shape[0]):
            i = kin_node[m]
            if nodes.kin_source[m] == SOURCE_BASE:
                r[i, 0] = bx + kin_offset[m, 0]
                r[i, 1] = by + kin_offset[m, 1]
                r[i, 2] = bz + kin_offset[m, 2]
                v[i, 0] = bvx
                v[i, 1] = bvy
                v[i, 2] = bvz
            else:
                for a in range(3):
                    r[i, a] = kin_offset[m, a]
                    v[i, a] = 0.0
    for i in range(n_nodes):
        for a in range(3):
            idx = dof[i, a]
            if idx >= 0:
                r[i, a] = y[idx]
                v[i, a] = y[n_dof + idx]
            force[i, a] = 0.0
    element_geometry(r, w.length, unit)
    axial_forces(v, w.length, unit, tether, w.tension, force)
    bending_forces(w.length, unit, tether.kb, w.moment, force)
    distributed_loads(t, r, v, unit, tether, air, w.wind, added, force)
    top = n_nodes - 1
    balloon_added = 0.0
    if args.has_balloon:
        balloon_added = balloon_forces(t, r[top], v[top], args.balloon, air, w.balloon_wind,
                                       w.dwdt, force[top])
    thrust = args.thrust
    for i in range(n_nodes):
        i0, i1, i2 = dof[i, 0], dof[i, 1], dof[i, 2]
        if i0 < 0 and i1 < 0 and i2 < 0:
            continue
        f0, f1, f2 = force[i, 0], force[i, 1], force[i, 2]
        ship_node = args.is_ship and i == 0
        if ship_node:
            ship = args.ship
            hx, hy = ship_hydrodynamic_xy(v[0, 0], v[0, 1], ship)
            ux, uy = thrust[0], thrust[1]
            if ship.dp:
                ux, uy, _, _ = dp_thrust_xy(t, r[0, 0], r[0, 1], v[0, 0], v[0, 1], ship,
                                            args.reference, thrust)
            f0 = f0 + hx + ux
            f1 = f1 + hy + uy
            f2 = f2 + thrust[2]
        m, extra, lo, e0, e1, e2, hi, h0, h1, h2 = node_terms(i, nodes.mass, added, unit,
                                                              balloon_added)
        if ship_node and args.ship.mass_surge != 0.0:
            a0, a1, a2 = ship_node_acceleration(m, extra, lo, e0, e1, e2, hi, h0, h1, h2, f0, f1,
                                                f2, i0 >= 0, i1 >= 0, i2 >= 0, args.ship)
        else:
            a0, a1, a2 = node_acceleration(m, extra, lo, e0, e1, e2, hi, h0, h1, h2, f0, f1, f2,
                                           i0 >= 0, i1 >= 0, i2 >= 0)
        if i0 >= 0:
            dydt[i0] = y[n_dof + i0]
            dydt[n_dof + i0] = a0
        if i1 >= 0:
            dydt[i1] = y[n_dof + i1]
            dydt[n_dof + i1] = a1
        if i2 >= 0:
            dydt[i2] = y[n_dof + i2]
            dydt[n_dof + i2] = a2


# --------------------------------------------------------------------------- Python side
def _plain(a: np.ndarray) -> bool:
    """A C-contiguous 1-D float64 array (the layout the cached entry point was compiled for)."""
    return isinstance(a, np.ndarray) and a.ndim == 1 and a.dtype == np.float64 and a.flags.c_contiguous


@dataclass
class Workspace:
    """Preallocated arrays the kernel writes into (one set per model instance)."""

    r: np.ndarray
    v: np.ndarray
    force: np.ndarray
    length: np.ndarray
    unit: np.ndarray
    tension: np.ndarray
    moment: np.ndarray
    wind: np.ndarray
    added: np.ndarray
    balloon_wind: np.ndarray
    dwdt: np.ndarray

    @classmethod
    def allocate(cls, n_nodes: int) -> "Workspace":
        n_el = n_nodes - 1
        return cls(r=np.zeros((n_nodes, 3)), v=np.zeros((n_nodes, 3)),
                   force=np.zeros((n_nodes, 3)), length=np.zeros(n_el), unit=np.zeros((n_el, 3)),
                   tension=np.zeros(n_el), moment=np.zeros(n_nodes), wind=np.zeros((n_el, 3)),
                   added=np.zeros(n_el), balloon_wind=np.zeros(3), dwdt=np.zeros(3))


@dataclass
class TetherModel:
    """A scenario turned into kernel arrays; :meth:`rhs` is the ODE right-hand side."""

    scenario: Scenario
    tether: TetherProperties
    balloon: BalloonProperties | None
    atmosphere: Atmosphere
    wind_field: WindField
    gravity: float
    dof: np.ndarray  # int64 (n_nodes, 3): index into q, or -1 for a driven coordinate
    node_mass: np.ndarray  # kg per node (tether share + balloon / ship)
    kin_node: np.ndarray
    kin_source: np.ndarray
    kin_offset: np.ndarray
    motion: np.ndarray
    motion_table: np.ndarray
    l0: np.ndarray
    k: np.ndarray
    c: np.ndarray
    kb: np.ndarray
    balloon_props: BalloonParams  # all zero without a balloon
    ship_props: ShipParams  # zero unless the base is a ship
    thrust: np.ndarray = field(default_factory=lambda: np.zeros(3))
    reference: np.ndarray = field(default_factory=lambda: np.zeros(N_REFERENCE))  # DP reference
    work: Workspace = None  # type: ignore[assignment]

    def __post_init__(self):
        if self.work is None:
            self.work = Workspace.allocate(self.n_nodes)
        self._dydt = np.zeros(2 * self.n_dof)
        self._args: tuple[WindField, KernelArgs] | None = None  # (wind field, its record)
        self._entry = None  # the compiled evaluate for this model's argument types

    # ----------------------------------------------------------------- sizes and names
    @property
    def n_nodes(self) -> int:
        return self.dof.shape[0]

    @property
    def n_dof(self) -> int:
        return int((self.dof >= 0).sum())

    @property
    def has_balloon(self) -> bool:
        return self.balloon is not None

    @property
    def is_ship(self) -> bool:
        return self.scenario.base.kind is BaseKind.ship

    def dof_names(self) -> list[str]:
        """Names of the coordinates in q, e.g. 'node3.x'."""
        names = [""] * self.n_dof
        for i, a in zip(*np.nonzero(self.dof >= 0)):
            names[self.dof[i, a]] = f"node{i}.{AXES[a]}"
        return names

    def state_names(self) -> list[str]:
        q = self.dof_names()
        return q + [n.replace(".", ".v") for n in q]

    # ----------------------------------------------------------------- evaluation
    def kernel_args(self, wind_field: WindField | None = None) -> KernelArgs:
        """The record :func:`evaluate` takes besides (t, y) (its work arrays are this
        model's: kernels called with it write into ``self.work``); ``wind_field`` replaces
        the scenario's wind."""
        w = self.work
        wind_field = wind_field or self.wind_field
        return KernelArgs(
            nodes=Nodes(self.dof, self.node_mass, self.kin_node, self.kin_source, self.kin_offset,
                        self.motion, self.motion_table),
            tether=tether_params(self),
            has_balloon=bool(self.has_balloon), balloon=self.balloon_props,
            is_ship=bool(self.is_ship), ship=self.ship_props,
            air=Air(self.atmosphere.params, wind_field.spec, wind_field.table, wind_field.gusts,
                    wind_field.turbulence_grid, wind_field.turbulence_coefficients),
            thrust=self.thrust, reference=self.reference,
            work=Work(w.r, w.v, w.force, w.length, w.unit, w.tension, w.moment, w.wind, w.added,
                      w.balloon_wind, w.dwdt))

    def coupling_reach(self) -> int:
        """How many nodes away a coordinate acts on an acceleration: 2 with bending
        springs (a spring at node i moves i - 1 .. i + 1, its angle depends on i - 1 .. i + 1),
        else 1 (axial, drag, added mass: the adjacent elements)."""
        return 2 if np.any(self.kb > 0) else 1

    def _call(self, t: float, y: np.ndarray, wind_field: WindField, out: np.ndarray) -> np.ndarray:
        """:func:`evaluate` from Python. The record is built once per wind field and the
        compiled entry point looked up once per model: numba's dispatch of a nested
        record on every call would cost more than the right-hand side itself."""
        if self._args is None or self._args[0] is not wind_field:
            self._args = (wind_field, self.kernel_args(wind_field))
        args = self._args[1]
        if not (_plain(y) and _plain(out)):
            evaluate(t, y, args, out)
        elif self._entry is not None:
            self._entry(float(t), y, args, out)
        else:
            evaluate(float(t), y, args, out)
            self._entry = evaluate.overloads[tuple(typeof(a) for a in (float(t), y, args, out))
                                             ].entry_point
        return out

    def rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        """dy/dt [m/s, m/s^2] at time t [s] with the scenario's wind and gusts."""
        return self._call(t, y, self.wind_field, np.empty(2 * self.n_dof)).copy()

    def rhs_into(self, t: float, y: np.ndarray, out: np.ndarray,
                 wind_field: WindField | None = None) -> np.ndarray:
        """Like :meth:`rhs` but writes into ``out`` (no allocation)."""
        return self._call(t, y, wind_field or self.wind_field, out)

    def static_forces(self, q: np.ndarray, wind_field: WindField | None = None, t: float = 0.0) -> np.ndarray:
        """Net force [N] on each free coordinate at rest (qdot = 0): the steady-state residual."""
        y = np.concatenate([q, np.zeros_like(q)])
        self._call(t, y, wind_field or self.wind_field, self._dydt)
        f = self.work.force.copy()
        if self.is_ship:
            f[0] += self.thrust
        mask = self.dof >= 0
        out = np.empty(self.n_dof)
        out[self.dof[mask]] = f[mask]
        return out

    def nodes(self, t: float, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Positions and velocities of all nodes (n_nodes, 3) for state y at time t."""
        self._call(t, y, self.wind_field, self._dydt)
        return self.work.r.copy(), self.work.v.copy()

    def pack(self, r: np.ndarray, v: np.ndarray | None = None) -> np.ndarray:
        """State vector from node positions and velocities (driven coordinates dropped)."""
        mask = self.dof >= 0
        y = np.zeros(2 * self.n_dof)
        y[self.dof[mask]] = r[mask]
        if v is not None:
            y[self.n_dof + self.dof[mask]] = v[mask]
        return y

    def base_nodes(self) -> np.ndarray:
        """Nodes moving with the base (node 0 and a clamp node), for the base force."""
        return self.kin_node[self.kin_source == SOURCE_BASE] if self.scenario.base.kind not in (
            BaseKind.free, BaseKind.ship) else np.array([0])

    # ----------------------------------------------------------------- Jacobian pattern
    def jacobian_sparsity(self) -> sp.csc_matrix:
        """Structural non-zeros of d(dy/dt)/dy: nodes couple to neighbours within
        two nodes (bending) or one (axial, drag, added mass)."""
        reach = 2 if np.any(self.kb > 0) else 1
        n, nd = self.n_nodes, self.n_dof
        rows, cols = [], []
        node_dofs = [self.dof[i][self.dof[i] >= 0] for i in range(n)]
        for i in range(n):
            for jn in range(max(0, i - reach), min(n, i + reach + 1)):
                for a in node_dofs[i]:
                    for b in node_dofs[jn]:
                        rows.append(nd + a)
                        cols.append(b)  # d acc / d q
                        if abs(jn - i) <= 1:
                            rows.append(nd + a)
                            cols.append(nd + b)  # d acc / d qdot
        rows.extend(range(nd))
        cols.extend(range(nd, 2 * nd))  # d q / d qdot = I
        data = np.ones(len(rows))
        return sp.csc_matrix((data, (rows, cols)), shape=(2 * nd, 2 * nd))


# --------------------------------------------------------------------------- construction
_TETHER_KINDS = get_type_hints(TetherParams)  # field -> declared type, resolved once


def tether_params(model: TetherModel) -> TetherParams:
    """The kernels' tether record, each field filled by its name from, in turn: the model's
    per-element arrays (``l0``, ``k``, ``c``, ``kb``) and ``gravity``, the derived
    :class:`~tetherdyn.model.parameters.TetherProperties`, the scenario's ``tether`` table.
    A coefficient named alike in the schema and in :class:`TetherParams` needs no code here.
    Scalars are cast to the record's declared type (the compiled kernels' signature)."""
    own = {"l0": model.l0, "k": model.k, "c": model.c, "kb": model.kb, "gravity": model.gravity}
    sources = (own, vars(model.tether), model.scenario.tether.__dict__)
    values = {}
    for name in TetherParams._fields:
        source = next((s for s in sources if name in s), None)
        if source is None:
            raise TypeError(f"TetherParams.{name}: no model array, TetherProperties field or "
                            "scenario tether key of that name")
        value = source[name]
        kind = _TETHER_KINDS[name]
        values[name] = value if kind is np.ndarray else kind(value)
    return TetherParams(**values)


def _motion_arrays(scenario: Scenario) -> tuple[np.ndarray, np.ndarray]:
    base = scenario.base
    motion = np.zeros(N_MOTION)
    motion[1:4] = base.position
    table = np.zeros((1, 4))
    table[0, 1:4] = base.position
    m = base.motion
    if m is None:
        motion[0] = MOTION_STATIC
    elif m.kind == "harmonic":
        motion[0] = MOTION_HARMONIC
        motion[4:7] = m.amplitude
        motion[7] = m.period
        motion[8] = math.radians(m.phase_deg)
        motion[9] = m.start
    else:
        motion[0] = MOTION_TABLE
        table = _read_motion_table(_resolve_file(scenario, m.file))
    return motion, table


def _resolve_file(scenario: Scenario, file: str) -> Path:
    """``base.motion.file``: absolute, or relative to the scenario's folder."""
    path = Path(file)
    if not path.is_absolute() and scenario.source_dir is not None:
        path = Path(scenario.source_dir) / path
    if not path.is_file():
        raise ScenarioError(f"base.motion.file = {file!r}: no such file ({path})")
    return path


def _read_motion_table(path) -> np.ndarray:
    data = np.genfromtxt(path, delimiter=",", names=True, comments="#")
    names = data.dtype.names or ()
    needed = ("time_s", "x_m", "y_m")
    missing = [n for n in needed if n not in names]
    if missing:
        raise ScenarioError(f"base.motion.file = {str(path)!r}: needs columns time_s, x_m, y_m[, z_m]; "
                            f"missing {missing}")
    table = np.zeros((data.size, 4))
    table[:, 0] = data["time_s"]
    table[:, 1] = data["x_m"]
    table[:, 2] = data["y_m"]
    table[:, 3] = data["z_m"] if "z_m" in names else 0.0
    if np.any(np.diff(table[:, 0]) <= 0):
        raise ScenarioError(f"base.motion.file = {str(path)!r}: time_s must increase strictly")
    return table


def build_extensible_model(scenario: Scenario, wind_field: WindField | None = None) -> TetherModel:
    """The extensible-tether model of a validated scenario (``wind_field`` replaces the
    scenario's wind); :func:`tetherdyn.model.build.build_model` picks the model kind."""
    env = scenario.environment
    atmosphere = atmosphere_of(env)
    if wind_field is None:
        try:
            wind_field = wind_field_of(env, scenario.source_dir)
        except (ValueError, FileNotFoundError) as exc:
            raise ScenarioError(f"environment.wind = {env.wind.model_dump()}: {exc}") from None
    tp = tether_properties(scenario)
    bp = balloon_properties(scenario, atmosphere)
    n_el = tp.elements
    n_nodes = n_el + 1
    g = env.gravity

    l0 = np.full(n_el, tp.element_length)
    k = np.full(n_el, tp.element_stiffness)
    c = np.full(n_el, tp.element_damping)
    kb = np.zeros(n_nodes)
    kb[1:-1] = tp.rotational_stiffness

    node_mass = np.zeros(n_nodes)
    node_mass[:-1] += 0.5 * tp.mass_per_length * l0
    node_mass[1:] += 0.5 * tp.mass_per_length * l0

    dof = np.zeros((n_nodes, 3), dtype=np.int64)
    kin: list[tuple[int, int, list[float]]] = []
    base, top = scenario.base, scenario.top
    if base.kind in (BaseKind.fixed, BaseKind.prescribed):
        kin.append((0, SOURCE_BASE, [0.0, 0.0, 0.0]))
        dof[0] = -1
        if base.clamped:
            direction = np.asarray(base.clamp_direction, float)
            kin.append((1, SOURCE_BASE, list(tp.element_length * direction / np.linalg.norm(direction))))
            dof[1] = -1
    elif base.kind is BaseKind.ship:
        ship = base.ship
        kin.append((0, SOURCE_STATIC, list(base.position)))
        dof[0, 2] = -1
        node_mass[0] += ship.mass + ship.added_mass
    if top.kind is TopKind.pinned:
        kin.append((n_el, SOURCE_STATIC, list(top.position)))
        dof[n_el] = -1
        if top.clamped:
            direction = np.asarray(top.clamp_direction, float)
            offset = np.asarray(top.position) + tp.element_length * direction / np.linalg.norm(direction)
            kin.append((n_el - 1, SOURCE_STATIC, list(offset)))
            dof[n_el - 1] = -1
    elif top.kind is TopKind.balloon:
        node_mass[-1] += bp.mass
    free = dof >= 0
    dof[free] = np.arange(int(free.sum()))

    motion, motion_table = _motion_arrays(scenario)
    balloon_props = BalloonParams(0.0, 0.0, 0.0, 0.0, 0.0, False, float(g))
    if bp is not None:
        balloon_props = BalloonParams(float(bp.volume), float(bp.frontal_area), float(bp.mass),
                                       float(bp.drag_coefficient),
                                       float(bp.added_mass_coefficient), bool(bp.fluid_inertia),
                                       float(g))
    ship_props = ShipParams(0.0, 0.0)
    reference = np.zeros(N_REFERENCE)
    if base.kind is BaseKind.ship:
        ship_props = ship_params(base.ship)
        reference[1:3] = base.position[:2]  # the DP holds the ship where it starts

    return TetherModel(
        scenario=scenario, tether=tp, balloon=bp, atmosphere=atmosphere, wind_field=wind_field,
        gravity=g, dof=dof, node_mass=node_mass,
        kin_node=np.array([m[0] for m in kin], dtype=np.int64),
        kin_source=np.array([m[1] for m in kin], dtype=np.int64),
        kin_offset=np.array([m[2] for m in kin], dtype=float).reshape(-1, 3),
        motion=motion, motion_table=motion_table, l0=l0, k=k, c=c, kb=kb,
        balloon_props=balloon_props, ship_props=ship_props, reference=reference)


def ship_params(ship) -> ShipParams:
    """The kernel record of a scenario's ``base.ship`` (:mod:`tetherdyn.physics.ship`)."""
    heading = math.radians(ship.heading_deg)
    rigid = float(ship.mass + ship.added_mass)
    dp = ship.input.value == "motion"
    return ShipParams(
        linear=float(ship.linear_damping), quadratic=float(ship.quadratic_damping),
        hx=math.cos(heading), hy=math.sin(heading),
        linear_surge=float(ship.surge("linear_damping") - ship.linear_damping),
        quadratic_surge=float(ship.surge("quadratic_damping") - ship.quadratic_damping),
        mass_surge=float(ship.surge("added_mass") - ship.added_mass), dp=dp, mass=rigid,
        omega=float(ship.dp.natural_frequency) if dp else 0.0,
        zeta=float(ship.dp.damping_ratio) if dp else 0.0,
        max_surge=float(ship.surge("max_thrust")), max_sway=float(ship.max_thrust))
