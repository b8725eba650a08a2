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

This module holds the driver :func:`linearize` and the :class:`LinearModel` record; the routes
are in :mod:`.linear_numerical` and :mod:`.linear_closed_form`, the outputs in
:mod:`.linear_outputs`, the state-space assembly in :mod:`.linear_state_space`.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from tetherdyn.environment.wind import WindField
from tetherdyn.errors import LinearisationError, SteadyStateError
from tetherdyn.numerics.tangent import WindBand
from tetherdyn.solvers.linear_closed_form import closed_form_second_order
from tetherdyn.solvers.linear_numerical import numerical_second_order
from tetherdyn.solvers.linear_outputs import output_set, output_values
from tetherdyn.solvers.linear_state_space import REFERENCE_STATES, dense, state_space

METHODS = ("numerical", "closed-form")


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


def wind_bands(top_altitude: float) -> list[WindBand]:
    """The six disturbance inputs: x and y wind offsets over the whole height, the jet
    band (10-14 km when the top is above 5 km, else 50-70 % of its altitude) and the
    upper 10 % (from 0.9 of the top altitude up, so the balloon is inside)."""
    jet = (10000.0, 14000.0) if top_altitude > 5000.0 else (0.5 * top_altitude, 0.7 * top_altitude)
    spans = {"full": (-math.inf, math.inf), "jet": jet, "top": (0.9 * top_altitude, math.inf)}
    return [WindBand(f"wind_{'xy'[axis]}_{name}", axis, lo, hi)
            for name, (lo, hi) in spans.items() for axis in (0, 1)]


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
    outputs = output_set(model)
    out0 = output_values(model, outputs)
    bands = wind_bands(float(model.work.r[-1, 2]))
    t0 = time.perf_counter()
    if method == "numerical":
        so = numerical_second_order(model, y0, wind, bands, 6 if dp else n_control, outputs, sparse)
    else:
        so = closed_form_second_order(model, y0, wind, bands, 6 if dp else n_control, outputs)
    model.rhs_into(0.0, y0, np.empty_like(y0), wind)
    A, B, C, D = state_space(model, so, n_control)
    t_route = time.perf_counter() - t0
    controls = (["accel_x", "accel_y"] if dp else ["thrust_x", "thrust_y"])[:n_control]
    u0 = np.zeros(2) if dp else st.thrust[:n_control].copy()
    return LinearModel(
        A=A, B=B, C=C, D=D, state_names=model.state_names() + (REFERENCE_STATES if dp else []),
        input_names=controls + [b.name for b in bands], output_names=outputs.names,
        n_control=n_control, x0=np.concatenate([y0, model.reference[1:5]]) if dp else y0.copy(),
        y0=out0, M=dense(so.M), C_damping=dense(so.C),
        K=dense(so.K), B_u=so.B_u[:, :n_control], B_w=so.B_w,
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
