"""LQR design on the linear model about the steady state (docs/control.md).

The cost is written on named outputs z (balloon altitude deviation, maximum-stress
deviation, ship displacement and speed) and on the thrust deviations du:

    J = integral of  z^T W_z z + du^T R_u du  dt,   z = C_z dx + D_z du,

with Bryson's rule W_z = diag(1 / z_max^2), R_u = effort * diag(1 / u_max^2)
(Bryson & Ho 1975, Applied Optimal Control, sec. 5.4). In state form
Q = C_z^T W_z C_z, N = C_z^T W_z D_z, R = D_z^T W_z D_z + R_u, and the gain
K = R^-1 (B^T S + N^T) comes from the algebraic Riccati equation
A^T S + S A - (S B + N) R^-1 (B^T S + N^T) + Q = 0. The law is du = -K dx.

The linear model is duck-typed on the contract of :mod:`tetherdyn.solvers.linearize`:
``A, B, C, D, state_names, input_names, output_names, n_control, x0``, and
``u0`` (the steady thrust holding the ship) when it has one.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla

from tetherdyn.control.rolloff import augmented_problem, split_gain
from tetherdyn.errors import DesignError, ScenarioError
from tetherdyn.scenarios.schema.control import ControlWeights

# cost output -> (field of ControlWeights giving its allowed size, state used when the linear
# model has no output of that name); "lean_y" is the difference of two outputs (LEAN)
COST_TERMS: dict[str, tuple[str, str | None]] = {
    "balloon_altitude": ("altitude", None),
    "max_stress": ("stress", None),
    "lean_y": ("lean", None),
    "ship_x": ("ship_displacement", "node0.x"),
    "ship_y": ("ship_displacement", "node0.y"),
    "ship_vx": ("ship_speed", "node0.vx"),
    "ship_vy": ("ship_speed", "node0.vy"),
}
LEAN = {"lean_y": ("balloon_y", "ship_y")}  # out-of-plane offset of the balloon from the ship
THRUST_AXES = ("x", "y", "z")


@dataclass
class LqrDesign:
    """A state-feedback gain and everything needed to apply and report it.

    ``K`` [N per state unit] (n_control, n_state) acts on dx = y - x0 (state ``y`` of the
    nonlinear model, in ``state_names`` order); the thrust is u = u0 - K dx [N].
    ``S`` is the Riccati solution, ``poles`` the closed-loop eigenvalues of A - B K
    [1/s], ``open_loop_poles`` those of A.
    """

    K: np.ndarray
    S: np.ndarray
    poles: np.ndarray
    open_loop_poles: np.ndarray
    state_names: list[str]
    control_names: list[str]
    x0: np.ndarray
    u0: np.ndarray  # N, steady thrust per control input
    cost_outputs: list[str]
    cost_weights: np.ndarray  # diag of W_z, 1 / unit^2
    thrust_weights: np.ndarray  # diag of R_u, 1 / N^2
    weights: dict  # the ControlWeights used, as a dict
    scenario_name: str = ""
    solver: str = "python-control"
    info: dict = field(default_factory=dict)
    # integral action (tetherdyn.control.integral.IntegralGains) or None; K is then the
    # state part of the augmented gain, ``poles`` the augmented loop's
    integral: object | None = None
    # a roll-off designed into the gain (tetherdyn.control.rolloff.RolloffGains) or None; K
    # (and K_i) are then the static gain the thrusters' filter tracks, K_eff
    rolloff: object | None = None

    @property
    def max_real_pole(self) -> float:
        """Largest real part of the closed-loop poles [1/s] (negative: stable)."""
        return float(np.max(self.poles.real))

    @property
    def gain_norm(self) -> float:
        """Largest singular value of K [N per state unit]."""
        return float(np.linalg.norm(self.K, 2))

    def thrust_vector(self, du: np.ndarray) -> np.ndarray:
        """3-vector [N] of the control inputs ``du`` placed on their axes (thrust_x, ...)."""
        out = np.zeros(3)
        for name, value in zip(self.control_names, du):
            out[THRUST_AXES.index(name.rsplit("_", 1)[-1])] += value
        return out


def resolve_weights(weights: ControlWeights | dict | None) -> ControlWeights:
    """ControlWeights from a model, a dict of its fields, or None (the defaults)."""
    if weights is None:
        return ControlWeights()
    if isinstance(weights, ControlWeights):
        return weights
    try:
        return ControlWeights.model_validate(dict(weights))
    except Exception as exc:  # pydantic ValidationError: name the keys
        raise ScenarioError("bad LQR weights", [str(exc)]) from None


def cost_matrices(lm, names: list[str]) -> tuple[np.ndarray, np.ndarray]:
    """Rows C_z (n_z, n_state) and D_z (n_z, n_control) of the named cost outputs.

    A name is looked up in ``lm.output_names``; ship speeds (and displacements, when the
    model has no such outputs) are picked from the state by name (``node0.vx`` ...);
    ``lean_y`` is balloon_y - ship_y.
    """
    n_c = lm.n_control
    cz, dz = [], []
    for name in names:
        if name in LEAN:
            (c_hi, d_hi), (c_lo, d_lo) = (cost_matrices(lm, [part]) for part in LEAN[name])
            cz.append(c_hi[0] - c_lo[0])
            dz.append(d_hi[0] - d_lo[0])
            continue
        if name in lm.output_names:
            i = lm.output_names.index(name)
            cz.append(np.asarray(lm.C)[i])
            dz.append(np.asarray(lm.D)[i, :n_c])
            continue
        state = COST_TERMS.get(name, (None, None))[1]
        if state is None or state not in lm.state_names:
            raise ScenarioError(
                f"cost output {name!r} is neither an output of the linear model "
                f"({', '.join(lm.output_names)}) nor a state")
        row = np.zeros(len(lm.state_names))
        row[lm.state_names.index(state)] = 1.0
        cz.append(row)
        dz.append(np.zeros(n_c))
    return np.array(cz), np.array(dz)


def steady_thrust(lm) -> np.ndarray:
    """u0 [N] of the linear model (zeros when it records none)."""
    u0 = getattr(lm, "u0", None)
    return np.zeros(lm.n_control) if u0 is None else np.asarray(u0, float)[: lm.n_control]


def bryson_weights(lm, weights: ControlWeights, max_thrust: float | None
                   ) -> tuple[list[str], np.ndarray, np.ndarray]:
    """Cost outputs present for this model, W_z diagonal [1/unit^2], R_u diagonal [1/N^2]."""
    def available(name: str) -> bool:
        if name in LEAN:
            return all(available(part) for part in LEAN[name])
        state = COST_TERMS.get(name, (None, None))[1]
        return name in lm.output_names or (state is not None and state in lm.state_names)

    names = [n for n in COST_TERMS if available(n)]
    wz = np.array([1.0 / getattr(weights, COST_TERMS[n][0]) ** 2 for n in names])
    thrust_input = list(getattr(lm, "input_units", ["N"]))[:1] in (["N"], [])
    u_max = weights.thrust if weights.thrust is not None and thrust_input else max_thrust
    if u_max is None:
        raise ScenarioError("the thrust weight needs control.weights.thrust or the ship's max_thrust")
    ru = np.full(lm.n_control, weights.effort / u_max**2)
    return names, wz, ru


def uncontrollable_modes(A: np.ndarray, B: np.ndarray, *, tol: float = 1e-9,
                         stable_margin: float = 0.0) -> np.ndarray:
    """Eigenvalues of A with Re >= -stable_margin that B cannot move (PBH test).

    A mode with left eigenvector w is uncontrollable when |w^H B| / (|w| |B|) < tol
    (columns of B normalised first, so that inputs of different units count alike).
    """
    lam, w = sla.eig(A, left=True, right=False)
    bn = B / np.maximum(np.linalg.norm(B, axis=0), 1e-300)
    keep = lam.real >= -stable_margin
    reach = np.linalg.norm(w[:, keep].conj().T @ bn, axis=1) / np.linalg.norm(w[:, keep], axis=0)
    return lam[keep][reach < tol]


def unobservable_modes(A: np.ndarray, C: np.ndarray, *, tol: float = 1e-9,
                       stable_margin: float = 0.0) -> np.ndarray:
    """Eigenvalues of A with Re >= -stable_margin that the rows of C do not see."""
    return uncontrollable_modes(A.T, C.T, tol=tol, stable_margin=stable_margin)


def solve_lqr(A, B, Q, R, N) -> tuple[np.ndarray, np.ndarray, str]:
    """K, S of the continuous LQR with cross term N.

    python-control (SLICOT) first; SciPy's ``solve_continuous_are`` when python-control is
    missing or SLICOT refuses the problem (it reports an inaccurate solution when
    Hamiltonian eigenvalues lie close to the imaginary axis, e.g. for undamped modes).
    """
    try:
        import control  # noqa: PLC0415 (optional at import time)

        K, S, _ = control.lqr(A, B, Q, R, N)
        return np.asarray(K), np.asarray(S), "python-control"
    except ImportError:
        solver = "scipy"
    except Exception as exc:  # slycot's arithmetic errors and inaccuracy warnings-as-errors
        solver = f"scipy (python-control: {str(exc).strip().splitlines()[0]})"
    S = sla.solve_continuous_are(A, B, Q, R, s=N)
    K = np.linalg.solve(R, B.T @ S + N.T)
    return K, S, solver


def riccati_residual(A, B, Q, R, N, S) -> float:
    """max |A^T S + S A - (S B + N) R^-1 (B^T S + N^T) + Q| relative to max |Q| + max |S A|."""
    G = S @ B + N
    res = A.T @ S + S @ A - G @ np.linalg.solve(R, G.T) + Q
    return float(np.max(np.abs(res)) / (np.max(np.abs(Q)) + np.max(np.abs(S @ A)) + 1e-300))


@dataclass
class LqrProblem:
    """The Bryson cost of a linear model in state form: x' = A x + B u,
    J = integral of x^T Q x + 2 x^T N u + u^T R u dt (cost outputs and their weights kept)."""

    A: np.ndarray
    B: np.ndarray
    Q: np.ndarray
    R: np.ndarray
    N: np.ndarray
    cost_outputs: list[str]
    cost_weights: np.ndarray  # diag W_z, 1 / unit^2
    thrust_weights: np.ndarray  # diag R_u, 1 / N^2


def lqr_problem(lm, w: ControlWeights, max_thrust: float | None) -> LqrProblem:
    """Q, R, N of the Bryson cost of ``w`` on the control inputs of ``lm``."""
    n_c = lm.n_control
    names, wz, ru = bryson_weights(lm, w, max_thrust)
    cz, dz = cost_matrices(lm, names)
    Q = cz.T @ (wz[:, None] * cz)
    Q = 0.5 * (Q + Q.T)  # exactly symmetric (the solvers check)
    return LqrProblem(A=np.asarray(lm.A, float), B=np.asarray(lm.B, float)[:, :n_c], Q=Q,
                      R=dz.T @ (wz[:, None] * dz) + np.diag(ru), N=cz.T @ (wz[:, None] * dz),
                      cost_outputs=names, cost_weights=wz, thrust_weights=ru)


def checked_gain(p: LqrProblem, effort: float, input_names: list[str], seen: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, str, float]:
    """(K, S, closed-loop poles, solver, relative Riccati residual) of problem ``p``.

    ``seen`` are the rows through which the cost sees the state (sqrt(W_z) C_z), for the
    detectability check. Raises :class:`ScenarioError` when an unstable or marginal mode
    cannot be moved by the inputs or is not seen by the cost, or when the solution fails
    its residual or stability check.
    """
    A, B = p.A, p.B
    open_poles = np.linalg.eigvals(A)
    margin = 1e-9 * max(1.0, float(np.max(np.abs(open_poles))))
    stuck = uncontrollable_modes(A, B, stable_margin=margin)
    if stuck.size:
        raise DesignError(f"the linear model is not stabilisable by {', '.join(input_names)}",
                            [f"uncontrollable mode with eigenvalue {lam:.4g} 1/s" for lam in stuck])
    hidden = unobservable_modes(A, seen, stable_margin=margin)
    if hidden.size:
        raise DesignError("a marginal or unstable mode is not seen by the LQR cost",
                            [f"eigenvalue {lam:.4g} 1/s: weigh an output that moves with it "
                             f"(cost outputs: {', '.join(p.cost_outputs)})" for lam in hidden])
    # solve with the thrust in units of its allowance u_max (R ~ effort I), then scale back
    scale = np.sqrt(effort / p.thrust_weights)
    R = p.R * np.outer(scale, scale)
    Ks, S, solver = solve_lqr(A, B * scale, p.Q, R, p.N * scale)
    K = Ks * scale[:, None]
    residual = riccati_residual(A, B * scale, p.Q, R, p.N * scale, S)
    poles = np.linalg.eigvals(A - B @ K)
    if residual > 1e-6 or np.max(poles.real) >= 0.0:
        raise DesignError(f"the Riccati solution ({solver}) is not usable",
                            [f"relative residual {residual:.3g}, largest real part of the "
                             f"closed-loop poles {np.max(poles.real):.3g} 1/s; scale the weights "
                             "or check the linear model for undamped modes"])
    return K, S, poles, solver, residual


def designed_gain(p: LqrProblem, effort: float, input_names: list[str], seen: np.ndarray,
                  corner: float | None):
    """(K, S, poles, open-loop poles, solver, residual, RolloffGains or None) of problem ``p``:
    the plain :func:`checked_gain` without ``corner`` [rad/s], else the
    gain of the augmented problem with K = K_eff and S, the poles of the augmented loop."""
    if corner is None:
        K, S, poles, solver, residual = checked_gain(p, effort, input_names, seen)
        return K, S, poles, np.linalg.eigvals(p.A), solver, residual, None
    n = p.A.shape[0]
    aug, U = augmented_problem(p, corner, effort)
    K, S, poles, solver, residual = checked_gain(aug, effort, input_names,
                                                 np.hstack([seen, np.zeros((seen.shape[0], U.size))]))
    K_eff, gains = split_gain(K, corner, U)
    return K_eff, S[:n, :n], poles, np.linalg.eigvals(aug.A), solver, residual, gains



def design_lqr(lm, weights: ControlWeights | dict | None = None, *,
               max_thrust: float | None = None, rolloff: float | None = None) -> LqrDesign:
    """LQR gain on the control inputs of ``lm`` for the Bryson cost of ``weights``.

    ``max_thrust`` [N] is the thrust allowance when ``weights.thrust`` is not set (the
    ship's ``max_thrust``). Raises :class:`ScenarioError` when an unstable or marginal
    mode cannot be moved by the thrust or is not seen by the cost (then no stabilising
    solution exists: add a cost output that sees it, e.g. the ship displacement). With
    ``rolloff`` [rad/s] the gain is designed with the thrusters' filter of that corner
    (:mod:`tetherdyn.control.rolloff`).
    """
    w = resolve_weights(weights)
    p = lqr_problem(lm, w, max_thrust)
    cz, _ = cost_matrices(lm, p.cost_outputs)
    K, S, poles, open_poles, solver, residual, gains = designed_gain(
        p, w.effort, list(lm.input_names[: lm.n_control]), np.sqrt(p.cost_weights)[:, None] * cz, rolloff)
    return LqrDesign(
        K=K, S=S, poles=poles, open_loop_poles=open_poles, state_names=list(lm.state_names),
        control_names=list(lm.input_names[: lm.n_control]), x0=np.asarray(lm.x0, float).copy(),
        u0=steady_thrust(lm), cost_outputs=p.cost_outputs, cost_weights=p.cost_weights,
        thrust_weights=p.thrust_weights, weights=asdict_weights(w, max_thrust),
        scenario_name=getattr(lm, "scenario_name", ""), solver=solver,
        info={"riccati_residual": residual}, rolloff=gains)


def asdict_weights(w: ControlWeights, max_thrust: float | None) -> dict:
    """The weights as a plain dict, with the thrust allowance actually used filled in."""
    out = dict(w.model_dump())
    if out.get("thrust") is None:
        out["thrust"] = max_thrust
    return out


def closed_loop_matrix(lm, K: np.ndarray) -> np.ndarray:
    """A - B_u K of ``lm`` under the gain K (n_control, n_state)."""
    return np.asarray(lm.A, float) - np.asarray(lm.B, float)[:, : lm.n_control] @ K


def input_allowance(ship) -> float:
    """Bryson's allowance per control input of a ``base.ship``: max_thrust [N] (the
    smaller thruster group) for the thrust input, max_acceleration [m/s^2] for the motion
    input (``control.weights.thrust`` applies to the thrust input only)."""
    if ship.input.value == "motion":
        return float(ship.max_acceleration)
    return float(min(ship.max_thrust, ship.surge("max_thrust")))
