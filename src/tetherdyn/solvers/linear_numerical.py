"""The numerical route of the linearisation: M, K, C, B and the output rows by coloured central
differences of the nonlinear right-hand side with Richardson extrapolation 2 D(h) - D(2h)
(steps in :data:`REL_STEP` of the element length, :data:`VELOCITY_STEP` of the wind speed;
:mod:`tetherdyn.solvers.linearize`). Any model with the TetherModel interface.
"""
from __future__ import annotations

import numpy as np

from tetherdyn.environment.wind import GUST_RAMP, GUST_STEP, WindField
from tetherdyn.model.extensible import TetherModel
from tetherdyn.numerics.differences import SparseDifferentiator
from tetherdyn.numerics.tangent import WindBand, mass_matrix
from tetherdyn.solvers.linear_outputs import Outputs, output_values
from tetherdyn.solvers.linear_state_space import SecondOrder

REL_STEP = 1e-6  # position step, of the element length
VELOCITY_STEP = 1e-5  # velocity and wind-offset step, of the largest wind speed (at least 1 m/s)
OUTPUT_VELOCITY_FACTOR = 1000.0  # larger velocity step for the outputs (see numerical_second_order)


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


def numerical_second_order(model, y0, wind, bands, n_control, outputs, sparse=True) -> SecondOrder:
    """M, K, C, B_u, B_w, B_wdot and the output rows by differences at ``y0`` (module docstring)."""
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
        return output_values(model, outputs, linearised=True)

    # the outputs are at most quadratic in the velocities (damping, the chain's centripetal
    # terms), for which central differences are exact: a larger step beats round-off there
    out_steps = steps.copy()
    out_steps[nd:] *= OUTPUT_VELOCITY_FACTOR
    c_out = _columns(out_values, out_steps, _output_columns(model, outputs), 2 * nd)
    model.rhs_into(0.0, y0, out, wind)
    md = mass.toarray()
    return SecondOrder(M=mass, K=-md @ jac[nd:, :nd], C=-md @ jac[nd:, nd:], B_u=md @ b_u,
                        B_w=md @ b_w, B_wdot=md @ b_wd, Cq=c_out[:, :nd], Cv=c_out[:, nd:])


def _output_columns(model, outputs: Outputs) -> np.ndarray:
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
