"""The inextensible chain model (``tether.model = "inextensible"``), docs/chain-model.md.

Rigid massless links of fixed length l = L/N between point masses at the nodes,
no bending stiffness, the loads of the extensible model (drag, weight, buoyancy,
normal added mass, balloon, base). The state is the extensible model's,
``y = [q, qdot]`` with Cartesian node coordinates; the link tensions are Lagrange
multipliers found at every evaluation from one tridiagonal solve
(:mod:`tetherdyn.physics.chain`), with Baumgarte stabilisation of the link lengths.

:class:`ChainModel` is a :class:`~tetherdyn.model.extensible.TetherModel` whose axial springs
are removed (``k = c = kb = 0``, so ``simulate`` sees no stiff axial modes) and whose
right-hand side adds the link forces, so ``simulate()`` and ``solve_steady()`` use
it unchanged. A link whose multiplier turns negative (it would have to push) is
reported: negative ``tension`` in the results, :attr:`ChainModel.slack_times` and one
:class:`SlackLinkWarning` per run.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field, fields

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from tetherdyn.environment.wind import WindField
from tetherdyn.errors import ScenarioError
from tetherdyn.model.extensible import TetherModel, Workspace, build_extensible_model
from tetherdyn.model.parameters import tether_properties
from tetherdyn.physics.base import MOTION_STATIC
from tetherdyn.physics.chain import link_tensions, node_mobilities
from tetherdyn.scenarios.schema.scenario import Scenario
from tetherdyn.scenarios.schema.tether import TetherModel as TetherKind

BAUMGARTE_FRACTION = 0.1  # Baumgarte frequency / transverse frequency bound
STABLE_STEP = 3.0  # explicit step limit x transverse frequency bound
PROJECTION_TOL = 1e-14  # relative link-length error left by ChainModel.pack
PROJECTION_ITERATIONS = 20


class SlackLinkWarning(UserWarning):
    """A chain link needs a compressive force: a real chain would go slack there."""


@dataclass
class ChainWorkspace(Workspace):
    """The extensible model's work arrays plus the chain's (mobilities, tridiagonal system)."""

    mob_lo: np.ndarray = None  # type: ignore[assignment]  (n_nodes, 3) W_i e_i, element below [1/kg]
    mob_hi: np.ndarray = None  # type: ignore[assignment]  (n_nodes, 3) W_i e_{i+1}, element above
    acc: np.ndarray = None  # type: ignore[assignment]  (n_nodes, 3) accelerations without links
    diag: np.ndarray = None  # type: ignore[assignment]
    upper: np.ndarray = None  # type: ignore[assignment]
    rhs: np.ndarray = None  # type: ignore[assignment]
    base_acc: np.ndarray = None  # type: ignore[assignment]
    slack_count: int = 0  # links with negative tension at the last evaluation

    @classmethod
    def allocate(cls, n_nodes: int) -> "ChainWorkspace":
        n_el = n_nodes - 1
        base = Workspace.allocate(n_nodes)
        return cls(**{f.name: getattr(base, f.name) for f in fields(Workspace)},
                   mob_lo=np.zeros((n_nodes, 3)), mob_hi=np.zeros((n_nodes, 3)),
                   acc=np.zeros((n_nodes, 3)), diag=np.zeros(n_el), upper=np.zeros(n_el),
                   rhs=np.zeros(n_el), base_acc=np.zeros(3))


@dataclass
class ChainModel(TetherModel):
    """Inextensible chain: a :class:`TetherModel` without axial springs plus link tensions.

    ``transverse_frequency`` [rad/s] bounds the fastest transverse link mode;
    ``stabilisation`` is the Baumgarte frequency w [rad/s] of the link-length
    constraints (critically damped), ``BAUMGARTE_FRACTION`` times the former. ``slack_times`` maps
    an element (1..N) to the first time [s] it was seen with negative tension by
    :meth:`nodes` (at an accepted integrator step or a recorded sample).
    """

    transverse_frequency: float = 1.0
    stabilisation: float = 0.1
    slack_times: dict = field(default_factory=dict)

    def __post_init__(self):
        if self.work is None:
            self.work = ChainWorkspace.allocate(self.n_nodes)
        super().__post_init__()
        self._base_moves = True
        self._motion_at_rest = self.motion.copy()
        self._motion_at_rest[0] = MOTION_STATIC

    def _call(self, t: float, y: np.ndarray, wind_field: WindField, out: np.ndarray) -> np.ndarray:
        super()._call(t, y, wind_field, out)  # loads and accelerations without the links
        w = self.work
        node_mobilities(self.dof, self.node_mass, w.added, self.has_balloon, self.balloon_props,
                        self.atmosphere.params, w.r, w.unit, w.mob_lo, w.mob_hi)
        w.slack_count = link_tensions(t, y, self.dof, self.kin_node, self.kin_source,
                                      self.motion if self._base_moves else self._motion_at_rest,
                                      self.l0, self.stabilisation, w.r, w.v, w.length, w.unit,
                                      w.mob_lo, w.mob_hi, w.base_acc, w.acc, w.diag, w.upper,
                                      w.rhs, w.tension, w.force, out)
        return out

    def static_forces(self, q: np.ndarray, wind_field: WindField | None = None, t: float = 0.0) -> np.ndarray:
        """Net force [N] on each free coordinate at rest, with the base at rest too.

        (A moving base's acceleration would otherwise enter the link tensions.)
        """
        self._base_moves = False
        try:
            return super().static_forces(q, wind_field, t)
        finally:
            self._base_moves = True

    def step_limit(self) -> float:
        """Largest integrator step [s]: ``STABLE_STEP`` / transverse frequency.

        An explicit solver left to itself settles at its stability limit for the
        fastest transverse link modes; there their noise, at the tolerance, shows in
        the dense output between steps as link-length and tension errors far above it
        (docs/chain-model.md). Below this bound they are resolved.
        """
        return STABLE_STEP / self.transverse_frequency

    def nodes(self, t: float, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Positions and velocities (n_nodes, 3) at time t; notes and warns about slack links."""
        r, v = super().nodes(t, y)
        if self.work.slack_count:
            new = [int(j) + 1 for j in np.nonzero(self.work.tension < 0.0)[0]
                   if int(j) + 1 not in self.slack_times]
            if new and not self.slack_times:
                warnings.warn(
                    f"inextensible chain: element(s) {new} need a compressive force at t = {t:.6g} s; "
                    "a real chain would go slack there, the rigid links of this model do not "
                    "(see the negative values of `tension`)", SlackLinkWarning, stacklevel=2)
            self.slack_times.update({j: t for j in new})
        return r, v

    def link_length_error(self, t: float, y: np.ndarray) -> float:
        """max_j | |r_{j+1} - r_j| / l_j - 1 | [-], the constraint drift of state y."""
        TetherModel.nodes(self, t, y)
        return float(np.max(np.abs(self.work.length / self.l0 - 1.0)))

    def pack(self, r: np.ndarray, v: np.ndarray | None = None) -> np.ndarray:
        """State vector from node positions and velocities, made consistent with the links.

        Positions move (least squares on the free coordinates, Gauss-Newton) until
        every link has its length to ``PROJECTION_TOL``; velocities lose their
        components that would change a link length. Driven nodes are taken at t = 0.
        """
        y = super().pack(r, v)
        nd = self.n_dof
        for _ in range(PROJECTION_ITERATIONS):
            rf, _ = TetherModel.nodes(self, 0.0, y)
            d = np.diff(rf, axis=0)
            if np.max(np.abs(np.sqrt((d * d).sum(axis=1)) / self.l0 - 1.0)) < PROJECTION_TOL:
                break
            y[:nd] -= self._min_norm_correction(d, 0.5 * ((d * d).sum(axis=1) - self.l0**2))
        rf, vf = TetherModel.nodes(self, 0.0, y)
        d = np.diff(rf, axis=0)
        y[nd:] -= self._min_norm_correction(d, (d * np.diff(vf, axis=0)).sum(axis=1))
        return y

    def _min_norm_correction(self, d: np.ndarray, residual: np.ndarray) -> np.ndarray:
        """G^T (G G^T)^-1 residual: the smallest change of q (or qdot) that removes a
        first-order ``residual`` of the constraints, G = dC/dq (row j: -d_j, +d_j)."""
        rows, cols, vals = [], [], []
        for j in range(self.n_el):
            for node, sign in ((j, -1.0), (j + 1, 1.0)):
                for a in range(3):
                    if self.dof[node, a] >= 0:
                        rows.append(j)
                        cols.append(self.dof[node, a])
                        vals.append(sign * d[j, a])
        g = sp.csr_matrix((vals, (rows, cols)), shape=(self.n_el, self.n_dof))
        return g.T @ spla.spsolve(sp.csc_matrix(g @ g.T), residual)

    @property
    def n_el(self) -> int:
        return self.n_nodes - 1

    def jacobian_sparsity(self) -> sp.csc_matrix:
        """Dense: each link tension depends on the state of the whole chain (so a steady
        solve or an implicit solver costs O(N^2) memory; fine to a few hundred elements)."""
        n = 2 * self.n_dof
        pattern = np.ones((n, n))
        pattern[: self.n_dof, : self.n_dof] = 0.0
        pattern[: self.n_dof, self.n_dof:] = np.eye(self.n_dof)
        return sp.csc_matrix(pattern)


def _transverse_frequency(model: TetherModel) -> float:
    """2 sqrt(T / (m l)) [rad/s], an upper bound of the fastest transverse link mode.

    T is a tension scale (the tether's weight plus the balloon's net lift or weight
    at the base altitude), m the lightest moving node, l the link length.
    """
    tp = model.tether
    tension = tp.mass_per_length * tp.length * model.gravity
    if model.balloon is not None:
        rho = float(model.atmosphere.density(model.scenario.base.position[2]))
        tension += abs(rho * model.balloon.volume - model.balloon.mass) * model.gravity
    moving = np.any(model.dof >= 0, axis=1)
    m = float(np.min(model.node_mass[moving]))
    return 2.0 * math.sqrt(tension / (m * tp.element_length))


def build_chain_model(scenario: Scenario, wind_field: WindField | None = None) -> ChainModel:
    """The chain model of a scenario with ``tether.model = "inextensible"``.

    The node layout, masses and load constants are those of the extensible model
    of the same scenario (built with a placeholder modulus, one source of truth);
    the axial springs are then replaced by the link constraints.
    """
    twin = scenario.model_copy(update={"tether": scenario.tether.model_copy(
        update={"model": TetherKind.extensible, "youngs_modulus": 1.0})})
    ext = build_extensible_model(twin, wind_field)
    for j in range(ext.n_nodes - 1):
        if not (np.any(ext.dof[j] >= 0) or np.any(ext.dof[j + 1] >= 0)):
            raise ScenarioError(f"element {j + 1} of the inextensible chain joins two driven nodes; "
                                "use more elements or the extensible model")
    n_el = ext.n_nodes - 1
    values = {f.name: getattr(ext, f.name) for f in fields(TetherModel) if f.name != "work"}
    values.update(scenario=scenario, tether=tether_properties(scenario), k=np.zeros(n_el),
                  c=np.zeros(n_el), kb=np.zeros(ext.n_nodes))
    model = ChainModel(**values)
    model.transverse_frequency = _transverse_frequency(model)
    model.stabilisation = BAUMGARTE_FRACTION * model.transverse_frequency
    return model
