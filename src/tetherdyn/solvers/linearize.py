"""Linear model about the steady state: second-order and state-space forms (docs/linearisation.md).

About the steady state y0 = [q0, 0] (thrust u0 holding a ship) the deviations obey

    M dq'' + C dq' + K dq = B_u du + B_w dw + B_wdot dw'

with inputs u the ship's thrust_x, thrust_y [N] (control; only for a ship base) and w
uniform wind offsets [m/s] along x and y in altitude bands (disturbances; see
:func:`wind_bands`). ``B_wdot`` carries the balloon's fluid-inertia force
rho V (1 + Ca) dw/dt; it is absorbed in the state-space form by the state

    x = [dq, dq' - M^-1 B_wdot dw]

(exact; x is the plain deviation whenever dw is constant or the band misses the
balloon), which gives x' = A x + B [du; dw], y = C x + D [du; dw] with

    A = [[0, I], [-M^-1 K, -M^-1 C]],
    B = [[0, M^-1 B_wdot], [M^-1 B_u, M^-1 (B_w - C M^-1 B_wdot)]],
    D = [0, C_v M^-1 B_wdot]            (C_v: output rows over dq').

Two routes give the same matrices:

- ``"numerical"``: coloured central differences of the nonlinear right-hand side
  (steps 1e-6 of the element length for positions, 1e-4 m/s for velocities and wind
  offsets) with Richardson extrapolation 2 D(h) - D(2h), which also removes the
  first-order error of central differences at the |v| v kinks (quadratic drag at zero
  relative speed, ship resistance at rest). Works for any model with the
  TetherModel interface (the inextensible chain too).
- ``"closed-form"``: hand-derived M, K, C, B (:mod:`tetherdyn.numerics.tangent`),
  extensible model only.

The output ``max_stress`` is the longitudinal stress of the element that has the
largest one at the steady state (and of its end node with the larger bending
stress), linearised there. The bending stress k_b |beta| (d/2)/I has a kink at a
straight node, so where the node's angle beta is below BETA_LINEAR its term is left
out of the linearisation (a displacement of that fraction of an element length would
already flip it); ``y0`` keeps it.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import scipy.sparse as sp

from tetherdyn.environment.wind import GUST_RAMP, GUST_STEP, WindField
from tetherdyn.errors import LinearisationError, SteadyStateError
from tetherdyn.model.extensible import TetherModel
from tetherdyn.numerics.differences import SparseDifferentiator
from tetherdyn.numerics.tangent import WindBand, mass_matrix, tangent_matrices
from tetherdyn.physics.stresses import axial_stress, bending_stress

METHODS = ("numerical", "closed-form")
REL_STEP = 1e-6  # position step, of the element length
VELOCITY_STEP = 1e-5  # velocity and wind-offset step, of the largest wind speed (at least 1 m/s)
OUTPUT_VELOCITY_FACTOR = 1000.0  # larger velocity step for the outputs (see _numerical)
BETA_LINEAR = 1e-3  # rad: a smaller bend angle leaves its bending stress out of the linear max_stress


@dataclass
class LinearModel:
    """Linear model about a steady state (see the module docstring for the forms).

    ``x0`` is the nonlinear model's state at the equilibrium, ``y0`` the outputs
    there, ``u0`` the control inputs there (the ship's steady thrust). States are
    named as :meth:`TetherModel.state_names`, inputs control first then disturbances.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    state_names: list
    input_names: list
    output_names: list
    n_control: int
    x0: np.ndarray
    y0: np.ndarray
    M: np.ndarray
    C_damping: np.ndarray
    K: np.ndarray
    B_u: np.ndarray
    B_w: np.ndarray
    scenario_name: str
    u0: np.ndarray = field(default_factory=lambda: np.zeros(0))
    B_wdot: np.ndarray = None  # type: ignore[assignment]  (n_dof, n_w) kg
    input_units: list = field(default_factory=list)
    output_units: list = field(default_factory=list)
    wind_bands: list = field(default_factory=list)  # [(name, axis, z_lo, z_hi)]
    method: str = "numerical"
    warnings: list = field(default_factory=list)
    info: dict = field(default_factory=dict)

    @property
    def n_states(self) -> int:
        return self.A.shape[0]

    @property
    def n_dof(self) -> int:
        return self.M.shape[0]

    def index(self, kind: str, name: str) -> int:
        """Position of ``name`` among the 'state', 'input' or 'output' names."""
        names = {"state": self.state_names, "input": self.input_names,
                 "output": self.output_names}[kind]
        if name not in names:
            raise KeyError(f"no {kind} named {name!r}; {kind}s: {', '.join(names)}")
        return names.index(name)

    def to_dataset(self):
        """xarray Dataset (:func:`tetherdyn.io.linear_model_file.linear_model_dataset`)."""
        from tetherdyn.io.linear_model_file import linear_model_dataset  # noqa: PLC0415 (xarray)

        return linear_model_dataset(self)

    def save(self, path) -> Path:
        """Write :meth:`to_dataset` to netCDF atomically."""
        from tetherdyn.io.linear_model_file import write_linear_model  # noqa: PLC0415 (xarray)

        return write_linear_model(self, path)

    @classmethod
    def load(cls, path) -> "LinearModel":
        """Read a file written by :meth:`save`."""
        from tetherdyn.io.linear_model_file import read_linear_model  # noqa: PLC0415 (xarray)

        return cls(**read_linear_model(path))


# --------------------------------------------------------------------------- inputs, outputs
def wind_bands(top_altitude: float) -> list[WindBand]:
    """The six disturbance inputs: x and y wind offsets over the whole height, the jet
    band (10-14 km when the top is above 5 km, else 50-70 % of its altitude) and the
    upper 10 % (from 0.9 of the top altitude up, so the balloon is inside)."""
    jet = (10000.0, 14000.0) if top_altitude > 5000.0 else (0.5 * top_altitude, 0.7 * top_altitude)
    spans = {"full": (-math.inf, math.inf), "jet": jet, "top": (0.9 * top_altitude, math.inf)}
    return [WindBand(f"wind_{'xy'[axis]}_{name}", axis, lo, hi)
            for name, (lo, hi) in spans.items() for axis in (0, 1)]


@dataclass
class _Outputs:
    """Output definitions at an equilibrium: names, units and what each reads."""

    names: list
    units: list
    stress_element: int  # 0-based element of max_stress
    stress_node: int  # node whose bending stress enters max_stress (-1: none)
    bending_linear: bool  # its angle is at least BETA_LINEAR: the bending term is linearised


def _output_set(model: TetherModel) -> _Outputs:
    from tetherdyn.solvers.steady import stresses  # noqa: PLC0415

    w = model.work
    _, bending, longitudinal = stresses(model, w.tension, w.moment)
    j = int(np.argmax(longitudinal))
    node = j if bending[j] >= bending[j + 1] else j + 1
    names = ["balloon_altitude", "top_tension", "base_tension", "max_stress"]
    units = ["m", "N", "N", "Pa"]
    if model.is_ship:
        names += ["ship_x", "ship_y"]
        units += ["m", "m"]
    names += ["balloon_x", "balloon_y"]
    units += ["m", "m"]
    beta = w.moment[node] / model.kb[node] if model.kb[node] > 0.0 else 0.0
    return _Outputs(names, units, j, node if bending[node] > 0.0 else -1, beta >= BETA_LINEAR)


def _output_values(model: TetherModel, outputs: _Outputs, linearised: bool = False) -> np.ndarray:
    """Output vector from the work arrays of the last evaluation (absolute values);
    ``linearised`` leaves out a bending term that is not linearised (see BETA_LINEAR)."""
    w = model.work
    tp = model.tether
    stress = float(axial_stress(w.tension[outputs.stress_element], tp.wall_area))
    if outputs.stress_node >= 0 and (outputs.bending_linear or not linearised):
        stress += float(bending_stress(w.moment[outputs.stress_node], tp.outer_diameter,
                                       tp.second_moment))
    top = w.r[-1]
    values = {"balloon_altitude": top[2], "top_tension": w.tension[-1],
              "base_tension": w.tension[0], "max_stress": stress, "ship_x": w.r[0, 0],
              "ship_y": w.r[0, 1], "balloon_x": top[0], "balloon_y": top[1]}
    return np.array([values[n] for n in outputs.names])


def _closed_form_outputs(model: TetherModel, outputs: _Outputs) -> tuple[np.ndarray, np.ndarray]:
    """(C_q, C_v) output rows over dq and dq' from the element geometry (closed form)."""
    from tetherdyn.numerics.tangent import free_indices  # noqa: PLC0415

    w = model.work
    n = model.n_nodes
    tp = model.tether
    cq = np.zeros((len(outputs.names), 3 * n))
    cv = np.zeros_like(cq)

    def tension_row(row, j, scale=1.0):
        if tp.slack and w.length[j] <= model.l0[j]:
            return
        e = w.unit[j]
        cq[row, 3 * (j + 1):3 * (j + 2)] += scale * model.k[j] * e
        cq[row, 3 * j:3 * (j + 1)] -= scale * model.k[j] * e
        cv[row, 3 * (j + 1):3 * (j + 2)] += scale * model.c[j] * e
        cv[row, 3 * j:3 * (j + 1)] -= scale * model.c[j] * e

    for row, name in enumerate(outputs.names):
        if name == "balloon_altitude":
            cq[row, 3 * (n - 1) + 2] = 1.0
        elif name in ("balloon_x", "balloon_y"):
            cq[row, 3 * (n - 1) + "xy".index(name[-1])] = 1.0
        elif name in ("ship_x", "ship_y"):
            cq[row, "xy".index(name[-1])] = 1.0
        elif name == "top_tension":
            tension_row(row, n - 2)
        elif name == "base_tension":
            tension_row(row, 0)
        elif name == "max_stress":
            tension_row(row, outputs.stress_element, float(axial_stress(1.0, tp.wall_area)))
            i = outputs.stress_node
            if i >= 0 and outputs.bending_linear:
                a, b = w.unit[i - 1], w.unit[i]
                c = float(a @ b)
                s = float(np.linalg.norm(np.cross(a, b)))
                # d beta = -(d cos beta) / sin beta; d cos / d d_a = (b - a c) / l_a
                ga = -(b - a * c) / (w.length[i - 1] * s)
                gb = -(a - b * c) / (w.length[i] * s)
                # d sigma_b / d beta: the bending stress of the moment k_b per radian
                f = float(bending_stress(model.kb[i], tp.outer_diameter, tp.second_moment))
                cq[row, 3 * (i - 1):3 * i] -= f * ga
                cq[row, 3 * i:3 * (i + 1)] += f * (ga - gb)
                cq[row, 3 * (i + 1):3 * (i + 2)] += f * gb
    free = free_indices(model)
    return cq[:, free], cv[:, free]


# --------------------------------------------------------------------------- routes
@dataclass
class _SecondOrder:
    M: sp.spmatrix
    K: np.ndarray
    C: np.ndarray
    B_u: np.ndarray
    B_w: np.ndarray
    B_wdot: np.ndarray
    Cq: np.ndarray
    Cv: np.ndarray


def _perturbed_wind(steady: WindField, band: WindBand, amplitude: float, rate: bool) -> WindField:
    """The steady wind plus a uniform offset (a step gust that has already risen) of
    ``amplitude`` in ``band``, or (``rate``) a ramp starting at t = 0, so that at t = 0
    the offset is zero and its rate ``amplitude`` per second."""
    shape, start = (GUST_RAMP, 0.0) if rate else (GUST_STEP, -2.0)
    gust = np.array([[shape, band.axis, amplitude, start, 1.0, band.z_lo, band.z_hi, 0.0]])
    return WindField(steady.spec, steady.table, gust)


def _richardson(fun, h: float) -> np.ndarray:
    """2 D(h) - D(2h), D(h) = (fun(h) - fun(-h)) / 2h."""
    d1 = (fun(h) - fun(-h)) / (2.0 * h)
    d2 = (fun(2.0 * h) - fun(-2.0 * h)) / (4.0 * h)
    return 2.0 * d1 - d2


def _steps(model, wind: WindField) -> np.ndarray:
    """Difference steps: REL_STEP of the element length [m] for positions, VELOCITY_STEP of
    the largest wind speed along the tether [m/s] for velocities (and wind offsets)."""
    nd = model.n_dof
    z = model.work.r[:, 2]
    speed = max(float(np.max(np.linalg.norm(wind.steady(z), axis=1))), 1.0)
    return np.concatenate([np.full(nd, REL_STEP * model.tether.element_length),
                           np.full(nd, VELOCITY_STEP * speed)])


def _state_jacobian(model, y0: np.ndarray, wind: WindField, sparse: bool) -> np.ndarray:
    """d(dy/dt)/dy at y0 (dense array), Richardson-extrapolated central differences."""
    out = np.empty_like(y0)

    def fun(dy):
        return model.rhs_into(0.0, y0 + dy, out, wind).copy()

    steps = _steps(model, wind)
    n = y0.size
    if sparse:
        pattern = model.jacobian_sparsity()
        d1 = SparseDifferentiator(pattern, steps, rel_step=1.0)(fun, np.zeros(n))
        d2 = SparseDifferentiator(pattern, steps, rel_step=2.0)(fun, np.zeros(n))
        return (2.0 * d1 - d2).toarray()
    return _columns(fun, steps, np.arange(n), n)


def _columns(fun, steps: np.ndarray, columns, n: int) -> np.ndarray:
    """Richardson differences of ``fun(dy)`` for the given state columns, one at a time."""
    jac = None
    for col in columns:
        unit = np.zeros(n)
        unit[col] = 1.0
        d = _richardson(lambda h: fun(h * unit), steps[col])
        if jac is None:
            jac = np.zeros((d.size, n))
        jac[:, col] = d
    return jac


def _numerical(model, y0, wind, bands, n_control, outputs, sparse=True) -> _SecondOrder:
    nd = model.n_dof
    jac = _state_jacobian(model, y0, wind, sparse)
    model.rhs_into(0.0, y0, np.empty_like(y0), wind)
    mass = mass_matrix(model)
    out = np.empty_like(y0)

    def acc(wf, t=0.0):
        return model.rhs_into(t, y0, out, wf)[nd:].copy()

    steps = _steps(model, wind)
    h = steps[-1]
    b_w = np.column_stack([_richardson(lambda a: acc(_perturbed_wind(wind, b, a, False)), h)
                           for b in bands]) if bands else np.zeros((nd, 0))
    b_wd = np.column_stack([_richardson(lambda a: acc(_perturbed_wind(wind, b, a, True)), h)
                            for b in bands]) if bands else np.zeros((nd, 0))
    thrust0, reference0 = model.thrust.copy(), model.reference.copy()
    force = REL_STEP * model.tether.mass_per_length * model.tether.length * model.gravity
    # the ship's inputs (closed_form.ship_input_matrix): thrust_x, thrust_y, or the DP
    # reference's a, r, v (entries of model.reference) with steps of ~`force` in thrust
    dp = model.is_ship and model.ship_props.dp
    inputs = ([(model.reference, i, force / model.ship_props.mass / scale) for i, scale in
               ((5, 1.0), (6, 1.0), (1, model.ship_props.omega**2), (2, model.ship_props.omega**2),
                (3, 2.0 * model.ship_props.zeta * model.ship_props.omega),
                (4, 2.0 * model.ship_props.zeta * model.ship_props.omega))] if dp else
              [(model.thrust, axis, force) for axis in range(n_control)])

    def acc_input(array, i, value):
        model.thrust[:], model.reference[:] = thrust0, reference0
        array[i] += value
        return acc(wind)

    b_u = np.column_stack([_richardson(lambda a: acc_input(array, i, a), step)
                           for array, i, step in inputs]) if inputs else np.zeros((nd, 0))
    model.thrust[:], model.reference[:] = thrust0, reference0

    def out_values(dy):
        model.rhs_into(0.0, y0 + dy, out, wind)
        return _output_values(model, outputs, linearised=True)

    # the outputs are at most quadratic in the velocities (damping, the chain's centripetal
    # terms), for which central differences are exact: a larger step beats round-off there
    out_steps = steps.copy()
    out_steps[nd:] *= OUTPUT_VELOCITY_FACTOR
    c_out = _columns(out_values, out_steps, _output_columns(model, outputs), 2 * nd)
    model.rhs_into(0.0, y0, out, wind)
    md = mass.toarray()
    return _SecondOrder(M=mass, K=-md @ jac[nd:, :nd], C=-md @ jac[nd:, nd:], B_u=md @ b_u,
                        B_w=md @ b_w, B_wdot=md @ b_wd, Cq=c_out[:, :nd], Cv=c_out[:, nd:])


def _output_columns(model, outputs: _Outputs) -> np.ndarray:
    """State columns the outputs can depend on (all of them unless the model is local)."""
    nd = model.n_dof
    if type(model) is not TetherModel:
        return np.arange(2 * nd)
    j, n = outputs.stress_element, model.n_nodes
    nodes = {0, 1, n - 2, n - 1, j, j + 1}
    if outputs.stress_node >= 0 and outputs.bending_linear:
        nodes |= {outputs.stress_node - 1, outputs.stress_node, outputs.stress_node + 1}
    idx = np.concatenate([model.dof[i][model.dof[i] >= 0] for i in sorted(nodes) if 0 <= i < n])
    return np.concatenate([idx, idx + nd])


def _closed_form(model, y0, wind, bands, n_control, outputs) -> _SecondOrder:
    nd = model.n_dof
    tg = tangent_matrices(model, y0[:nd], wind, bands, n_control)
    model.rhs_into(0.0, y0, np.empty_like(y0), wind)
    cq, cv = _closed_form_outputs(model, outputs)
    return _SecondOrder(M=tg.M, K=tg.K, C=tg.C, B_u=tg.B_u, B_w=tg.B_w, B_wdot=tg.B_wdot,
                        Cq=cq, Cv=cv)


def _dense(x) -> np.ndarray:
    return x.toarray() if sp.issparse(x) else np.asarray(x)


def _state_space(model, so: _SecondOrder, n_control: int):
    """A, B, C, D from the second-order matrices (module docstring); the model must
    have been evaluated at the equilibrium (for M^-1). A ship with the motion input gets
    its DP reference as four more states (:func:`_with_reference`)."""
    if model.is_ship and model.ship_props.dp:
        return _with_reference(_state_space_q(model, so, so.B_u.shape[1]), model.n_dof)
    return _state_space_q(model, so, n_control)


REFERENCE_STATES = ["ship_ref.x", "ship_ref.y", "ship_ref.vx", "ship_ref.vy"]


def _with_reference(abcd, nd: int):
    """The motion input's state space: x = [dq, dq', dr_ref, dv_ref], input the reference
    acceleration a (r_ref' = v_ref, v_ref' = a), from the model over (dq, dq') whose six
    ship inputs are (a, r_ref, v_ref) (:func:`tetherdyn.numerics.tangent.ship_input_matrix`)."""
    A, B, C, D = abcd
    n = 2 * nd
    n_w = B.shape[1] - 6
    Aa = np.zeros((n + 4, n + 4))
    Aa[:n, :n] = A
    Aa[:n, n:] = B[:, 2:6]
    Aa[n:n + 2, n + 2:] = np.eye(2)
    Ba = np.zeros((n + 4, 2 + n_w))
    Ba[:n, :2] = B[:, :2]
    Ba[n + 2:, :2] = np.eye(2)
    Ba[:n, 2:] = B[:, 6:]
    Ca = np.hstack([C, np.zeros((C.shape[0], 4))])
    Da = np.hstack([D[:, :2], D[:, 6:]])
    return Aa, Ba, Ca, Da


def _state_space_q(model, so: _SecondOrder, n_control: int):
    """A, B, C, D over (dq, dq') with ``n_control`` columns of B_u."""
    nd = model.n_dof
    minv = mass_matrix(model, inverse=True)
    e = _dense(minv @ so.B_wdot)  # (nd, n_w)
    A = np.zeros((2 * nd, 2 * nd))
    A[:nd, nd:] = np.eye(nd)
    A[nd:, :nd] = -_dense(minv @ so.K)
    A[nd:, nd:] = -_dense(minv @ so.C)
    n_w = so.B_w.shape[1]
    B = np.zeros((2 * nd, n_control + n_w))
    B[nd:, :n_control] = _dense(minv @ so.B_u)
    B[:nd, n_control:] = e
    B[nd:, n_control:] = _dense(minv @ (so.B_w - so.C @ e))
    C = np.hstack([so.Cq, so.Cv])
    D = np.zeros((C.shape[0], n_control + n_w))
    D[:, n_control:] = so.Cv @ e
    return A, B, C, D


def _as_model(source):
    from tetherdyn.model.build import build_model  # noqa: PLC0415
    from tetherdyn.solvers.steady import as_scenario  # noqa: PLC0415

    if hasattr(source, "rhs_into"):
        return source
    return build_model(as_scenario(source))


def linearize(source, method: str = "auto", *, steady=None, sparse: bool = True) -> LinearModel:
    """Linear model of a scenario (Scenario, built-in name, TOML path or built model)
    about its steady state under the steady wind.

    ``method`` is ``"numerical"`` or ``"closed-form"`` (module docstring), or ``"auto"``:
    the closed form where the model has one (extensible tether), else numerical; ``steady``
    a :class:`~tetherdyn.solvers.steady.SteadyState` of the same model to reuse; ``sparse``
    (numerical route) uses the coloured differences, else one column at a time.
    A ship is held at the equilibrium by its steady thrust ``u0`` (``model.thrust`` is
    set to it). Raises :class:`LinearisationError` for an unknown method or a closed form asked of a
    model without one, :class:`SteadyStateError` for a steady state that did not converge.
    """
    from tetherdyn.solvers.steady import has_closed_form, solve_steady  # noqa: PLC0415

    if method not in METHODS + ("auto",):
        raise LinearisationError(f"method = {method!r}: allowed are {', '.join(METHODS)} or auto")
    model = _as_model(source)
    if method == "auto":
        method = "closed-form" if has_closed_form(model) else "numerical"
    if method == "closed-form" and not has_closed_form(model):
        raise LinearisationError(f"method = 'closed-form' is derived for the extensible tether "
                                 f"only, not tether.model = {model.scenario.tether.model.value!r}; "
                                 "use 'numerical'")
    t_start = time.perf_counter()
    st = steady if steady is not None else solve_steady(model)
    if not st.converged:
        raise SteadyStateError(f"no steady state to linearise about: {st.message}")
    t_steady = time.perf_counter() - t_start
    wind = model.wind_field.without_gusts()
    n_control = 2 if model.is_ship else 0
    dp = model.is_ship and model.ship_props.dp
    model.thrust[:] = st.thrust
    if dp:  # the DP reference at the equilibrium: the ship's own station, at rest
        model.reference[:] = 0.0
        model.reference[1:3] = st.state[model.dof[0, :2]]
    y0 = st.state
    model.rhs_into(0.0, y0, np.empty_like(y0), wind)
    outputs = _output_set(model)
    out0 = _output_values(model, outputs)
    bands = wind_bands(float(model.work.r[-1, 2]))
    t0 = time.perf_counter()
    if method == "numerical":
        so = _numerical(model, y0, wind, bands, 6 if dp else n_control, outputs, sparse)
    else:
        so = _closed_form(model, y0, wind, bands, 6 if dp else n_control, outputs)
    model.rhs_into(0.0, y0, np.empty_like(y0), wind)
    A, B, C, D = _state_space(model, so, n_control)
    t_route = time.perf_counter() - t0
    controls = (["accel_x", "accel_y"] if dp else ["thrust_x", "thrust_y"])[:n_control]
    u0 = np.zeros(2) if dp else st.thrust[:n_control].copy()
    return LinearModel(
        A=A, B=B, C=C, D=D, state_names=model.state_names() + (REFERENCE_STATES if dp else []),
        input_names=controls + [b.name for b in bands], output_names=outputs.names,
        n_control=n_control, x0=np.concatenate([y0, model.reference[1:5]]) if dp else y0.copy(),
        y0=out0, M=_dense(so.M), C_damping=_dense(so.C),
        K=_dense(so.K), B_u=so.B_u[:, :n_control], B_w=so.B_w,
        B_wdot=so.B_wdot, scenario_name=model.scenario.name, u0=u0,
        input_units=["m/s^2" if dp else "N"] * n_control + ["m/s"] * len(bands),
        output_units=outputs.units,
        wind_bands=[(b.name, b.axis, b.z_lo, b.z_hi) for b in bands], method=method,
        warnings=_kink_warnings(model, wind),
        info={"route_time_s": t_route, "steady_time_s": t_steady,
              "elements": model.n_nodes - 1, "max_stress_element": outputs.stress_element + 1})


def _kink_warnings(model, wind: WindField) -> list[str]:
    """Warn when the balloon or an element midpoint sits within 1 m of a wind-table knot
    (the shear jumps there; the linear model takes the segment above)."""
    from tetherdyn.numerics.tangent import wind_knots  # noqa: PLC0415

    knots = wind_knots(wind)
    if knots.size == 0:
        return []
    r = model.work.r
    points = {"the balloon": r[-1, 2]} if model.has_balloon else {}
    zm = 0.5 * (r[1:, 2] + r[:-1, 2])
    points.update({f"element {j + 1}": z for j, z in enumerate(zm)})
    out = []
    for what, z in points.items():
        near = knots[np.abs(knots - z) < 1.0]
        if near.size:
            out.append(f"{what} is {z - near[0]:+.3g} m from the wind-table knot at {near[0]:g} m: "
                       "the wind shear jumps there, so the linear model holds only for "
                       "altitude changes smaller than that distance")
    return out


MATRICES = ("A", "B", "C", "D", "M", "K", "C_damping", "B_u", "B_w", "B_wdot")
ENTRY_FLOOR = 1e-3  # entries below this fraction of a matrix's largest are "tiny"


def compare(a: LinearModel, b: LinearModel) -> dict:
    """Relative differences of the matrices of two linear models of the same model.

    Per matrix: ``norm`` = max |a - b| / max |b|; ``entry`` = max |a - b| / |b| over
    the entries of b above ``ENTRY_FLOOR`` times its largest.
    """
    out = {}
    for name in MATRICES:
        x, y = getattr(a, name), getattr(b, name)
        if y is None or y.size == 0:
            continue
        scale = float(np.max(np.abs(y)))
        if scale == 0.0:
            out[name] = {"norm": float(np.max(np.abs(x))), "entry": 0.0}
            continue
        big = np.abs(y) > ENTRY_FLOOR * scale
        out[name] = {"norm": float(np.max(np.abs(x - y)) / scale),
                     "entry": float(np.max(np.abs(x - y)[big] / np.abs(y[big])))}
    return out
