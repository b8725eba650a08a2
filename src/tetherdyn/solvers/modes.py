"""Natural frequencies, damping ratios and mode shapes of the linear model about a steady state.

Each eigenvalue lambda of A (one of each complex pair) gives a mode with natural
frequency omega_n = |lambda| [rad/s], damping ratio zeta = -Re(lambda) / |lambda| and
the node displacements of its eigenvector (the dq part). A mode is labelled by where
its mass-weighted motion goes: along the local tether direction (``axial``), across
it in the x-z plane (``in-plane``) or across it along y (``out-of-plane``); the
fractions are reported. Modes with |lambda| below 1e-9 of the largest are
``rigid`` (a ship base drifts: nothing holds it horizontally but its thrust), and
for the inextensible chain the roots within 1 % of -w, the double root of its Baumgarte
stabilisation of each link (split slightly by the coupling), are ``constraint`` (not
physical).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from tetherdyn.model.build import build_model
from tetherdyn.solvers.linearize import linearize
from tetherdyn.solvers.steady import as_scenario

LABELS = ("in-plane", "out-of-plane", "axial")
CONDITIONS = {"design": "design wind", "still": "still air"}
DENSE_LIMIT = 2000  # states: dense eigen-decomposition up to this size, sparse shift-invert above


@dataclass
class ModeSet:
    """The lowest modes of one linear model (sorted by natural frequency)."""

    scenario_name: str
    condition: str  # "design wind" or "still air"
    eigenvalues: np.ndarray  # (k,) complex, 1/s
    natural_frequency: np.ndarray  # (k,) rad/s
    damping_ratio: np.ndarray  # (k,) -
    labels: list
    fractions: np.ndarray  # (k, 3) in-plane, out-of-plane, axial shares of the motion
    shapes: np.ndarray  # (k, n_nodes, 3) complex, largest component 1
    positions: np.ndarray  # (n_nodes, 3) m, the equilibrium
    warnings: list = field(default_factory=list)

    @property
    def frequency_hz(self) -> np.ndarray:
        return self.natural_frequency / (2.0 * np.pi)

    @property
    def period(self) -> np.ndarray:
        """Undamped natural period 2 pi / omega_n [s] (inf for a rigid mode)."""
        with np.errstate(divide="ignore"):
            return np.where(self.natural_frequency > 0, 2.0 * np.pi / self.natural_frequency, np.inf)

    def table(self) -> list[dict]:
        """One dict per mode (for printing and JSON)."""
        return [{"mode": k + 1, "label": self.labels[k],
                 "frequency_hz": float(self.frequency_hz[k]), "period_s": float(self.period[k]),
                 "damping_ratio": float(self.damping_ratio[k]),
                 "eigenvalue": [float(self.eigenvalues[k].real), float(self.eigenvalues[k].imag)],
                 "fractions": dict(zip(LABELS, map(float, self.fractions[k])))}
                for k in range(len(self.labels))]

    def to_dataset(self):
        """xarray Dataset (mode, node, xyz); complex shapes as real and imaginary parts."""
        import xarray as xr  # noqa: PLC0415 (start-up: xarray only when a file is written)

        from tetherdyn.io.results import XYZ  # noqa: PLC0415 (the same)

        k = len(self.labels)
        data = {
            "eigenvalue_real": (("mode",), self.eigenvalues.real, {"units": "1/s"}),
            "eigenvalue_imag": (("mode",), self.eigenvalues.imag, {"units": "rad/s"}),
            "natural_frequency": (("mode",), self.natural_frequency, {"units": "rad/s"}),
            "damping_ratio": (("mode",), self.damping_ratio, {"units": "1"}),
            "fraction": (("mode", "direction"), self.fractions, {"units": "1"}),
            "shape_real": (("mode", "node", "xyz"), self.shapes.real, {"units": "1"}),
            "shape_imag": (("mode", "node", "xyz"), self.shapes.imag, {"units": "1"}),
            "position": (("node", "xyz"), self.positions, {"units": "m"}),
        }
        coords = {"mode": np.arange(1, k + 1), "node": np.arange(self.positions.shape[0]),
                  "xyz": list(XYZ), "direction": list(LABELS), "label": ("mode", self.labels)}
        return xr.Dataset(data, coords=coords, attrs={
            "kind": "tetherdyn modes", "scenario_name": self.scenario_name,
            "condition": self.condition, "warnings": "\n".join(self.warnings)})

    def save(self, path) -> Path:
        from tetherdyn.io.results import write_dataset  # noqa: PLC0415 (start-up, as above)

        return write_dataset(self.to_dataset(), path)


def _eigen(A: np.ndarray, count: int):
    """Eigenvalues and vectors of A, the 2 count + 4 smallest in magnitude when sparse."""
    n = A.shape[0]
    if n <= DENSE_LIMIT:
        return np.linalg.eig(A)

    k = min(2 * count + 4, n - 2)
    return spla.eigs(sp.csc_matrix(A), k=k, sigma=-1e-9)


def _tangents(positions: np.ndarray) -> np.ndarray:
    """Unit tether direction at each node (mean of the adjacent elements)."""
    d = np.diff(positions, axis=0)
    e = d / np.linalg.norm(d, axis=1)[:, None]
    t = np.zeros_like(positions)
    t[:-1] += e
    t[1:] += e
    return t / np.linalg.norm(t, axis=1)[:, None]


def classify(shape: np.ndarray, positions: np.ndarray, node_mass: np.ndarray) -> np.ndarray:
    """Shares (in-plane, out-of-plane, axial) of the mass-weighted squared motion of a
    mode shape (n_nodes, 3) complex about the equilibrium ``positions``."""
    t = _tangents(positions)
    ey = np.array([0.0, 1.0, 0.0])
    ny = ey - t[:, 1:2] * t
    norm = np.linalg.norm(ny, axis=1)
    ny = np.where(norm[:, None] > 1e-12, ny / np.maximum(norm, 1e-300)[:, None], 0.0)
    total = np.sum(node_mass * np.sum(np.abs(shape) ** 2, axis=1))
    axial = np.sum(node_mass * np.abs(np.sum(shape * t, axis=1)) ** 2)
    out = np.sum(node_mass * np.abs(np.sum(shape * ny, axis=1)) ** 2)
    if total <= 0.0:
        return np.array([np.nan, np.nan, np.nan])
    return np.array([max(total - axial - out, 0.0), out, axial]) / total


def _separate_degenerate(values, vectors, order, y_weight, weight):
    """Within groups of equal eigenvalues (still air: x and y swing alike), rotate the
    eigenvectors to those of extreme out-of-plane share (generalised eigenproblem of the
    mass-weighted y part against the whole), so each mode is in-plane or out-of-plane."""
    vectors = vectors.copy()
    done = set()
    for a in order:
        if a in done:
            continue
        group = [b for b in order if abs(values[b] - values[a]) <= 1e-6 * max(abs(values[a]), 1e-300)]
        done.update(group)
        if len(group) < 2:
            continue
        v = vectors[:, group]
        gy = v.conj().T @ (y_weight[:, None] * v)
        g = v.conj().T @ (weight[:, None] * v)
        _, c = sla.eigh(gy, g)
        vectors[:, group] = v @ c
    return vectors


def modes_of(lm, model, count: int = 10, condition: str = "design wind") -> ModeSet:
    """The ``count`` lowest modes of the linear model ``lm`` of ``model`` (see module doc)."""
    values, vectors = _eigen(lm.A, count)
    keep = values.imag >= -1e-12 * max(np.max(np.abs(values)), 1e-300)
    values, vectors = values[keep], vectors[:, keep]
    omega = np.abs(values)
    nd = lm.n_dof
    model.rhs_into(0.0, lm.x0, np.empty_like(lm.x0), model.wind_field.without_gusts())
    positions = model.work.r.copy()
    mask = model.dof >= 0
    mass = np.zeros(nd)
    mass[model.dof[mask]] = np.broadcast_to(model.node_mass[:, None], mask.shape)[mask]
    is_y = np.zeros(nd)
    is_y[model.dof[:, 1][model.dof[:, 1] >= 0]] = 1.0
    order = list(np.argsort(omega)[: count + 4])
    vectors = np.vstack([_separate_degenerate(values, vectors[:nd], order, mass * is_y, mass),
                         vectors[nd:]])
    order = order[:count]
    biggest = max(float(np.max(omega)), 1e-300)
    stabilisation = getattr(model, "stabilisation", None)
    labels, fractions, shapes = [], [], []
    for idx in order:
        shape = np.zeros((model.n_nodes, 3), dtype=complex)
        shape[mask] = vectors[:nd, idx][model.dof[mask]]
        peak = shape.flat[np.argmax(np.abs(shape))]
        shape = shape / peak if abs(peak) > 0 else shape
        frac = classify(shape, positions, model.node_mass)
        if omega[idx] < 1e-9 * biggest:
            label = "rigid"
        elif stabilisation and abs(values[idx] + stabilisation) < 1e-2 * stabilisation:
            label = "constraint"
        else:
            label = LABELS[int(np.nanargmax(frac))]
        labels.append(label)
        fractions.append(frac)
        shapes.append(shape)
    lam = values[order]
    w = omega[order]
    rigid = np.array([lab == "rigid" for lab in labels])
    zeta = np.where(rigid, 0.0, -lam.real / np.where(w > 0, w, 1.0))
    return ModeSet(scenario_name=lm.scenario_name, condition=condition, eigenvalues=lam,
                   natural_frequency=w, damping_ratio=zeta, labels=labels,
                   fractions=np.array(fractions).reshape(-1, 3),
                   shapes=np.array(shapes).reshape(-1, model.n_nodes, 3), positions=positions,
                   warnings=list(lm.warnings))


def modes(source, count: int = 10, *, wind: str = "design", method: str = "auto") -> ModeSet:
    """Modes of a scenario (Scenario, built-in name or TOML path) about its steady state
    under the design wind (``wind = "design"``) or in still air (``"still"``).

    ``method`` is the linearisation route (:func:`tetherdyn.solvers.linearize.linearize`).
    """

    if wind not in CONDITIONS:
        raise ValueError(f"wind = {wind!r}: allowed are {', '.join(CONDITIONS)}")
    if count < 1:
        raise ValueError(f"count = {count}: must be at least 1")
    scenario = as_scenario(source)
    if wind == "still":
        scenario = scenario.model_copy(deep=True)
        scenario.environment.wind_scale = 0.0
    model = build_model(scenario)
    lm = linearize(model, method)
    return modes_of(lm, model, count, CONDITIONS[wind])


ROUNDOFF = 1e-9  # |Re| or |Im| below this fraction of |lambda| is round-off, not data


@dataclass
class ModeTables:
    """The modes of a :class:`ModeSet` sorted for a reader: oscillatory modes by kind, real
    (overdamped) poles with their time constants, and the count of rigid or constraint modes.

    Oscillatory rows: damped period 2 pi / Im(lambda) [s], undamped period 2 pi / |lambda| [s],
    damping ratio (None when |Re(lambda)| is round-off, below ROUNDOFF |lambda|) and the
    (in-plane, out-of-plane, axial) shares of the motion. Real rows: time constant
    -1 / Re(lambda) [s] (negative: an unstable pole) and the shares.
    """

    oscillatory: dict  # kind -> list of rows, lowest first
    real: list
    rigid: int


def mode_tables(ms: ModeSet, per_kind: int | None = None) -> ModeTables:
    """Sort ``ms`` into :class:`ModeTables` (at most ``per_kind`` rows of each kind)."""
    osc: dict = {kind: [] for kind in LABELS}
    real, rigid = [], 0
    for k, lam in enumerate(ms.eigenvalues):
        label = ms.labels[k]
        size = abs(lam)
        shares = dict(zip(LABELS, map(float, ms.fractions[k])))
        if label in ("rigid", "constraint"):
            rigid += 1
        elif abs(lam.imag) <= ROUNDOFF * size:
            real.append({"mode": k + 1, "kind": label, "time_constant_s": float(-1.0 / lam.real),
                         "shares": shares})
        else:
            zeta = None if abs(lam.real) <= ROUNDOFF * size else float(ms.damping_ratio[k])
            osc[label].append({"mode": k + 1, "kind": label,
                               "damped_period_s": float(2.0 * np.pi / abs(lam.imag)),
                               "period_s": float(2.0 * np.pi / size), "damping_ratio": zeta,
                               "shares": shares})
    if per_kind is not None:
        osc = {kind: rows[:per_kind] for kind, rows in osc.items()}
    return ModeTables(oscillatory=osc, real=real, rigid=rigid)
