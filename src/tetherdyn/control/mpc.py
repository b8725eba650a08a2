"""Model-predictive control of the ship's thrust where its limits bind (docs/control.md).

On the sampled linear model (zero-order hold over the control interval dt, with the
integrators of the design when it has integral action: :func:`augmented_sampled`) the
predicted states over a horizon of N steps are affine in the thrust moves, X = S_x x_0 +
S_u U (condensed form; Maciejowski 2002, Predictive Control with Constraints, ch. 3). The
inputs are held in blocks of ``block`` steps (move blocking), so U has
n_control ceil(N / block) entries. The cost is the LQR's, sampled:

    J = sum_{k<N} x_k^T Q_d x_k + 2 x_k^T N_d u_k + u_k^T R_d u_k + x_N^T P x_N,

Q_d = Q dt, N_d = N dt, R_d = R dt, and the terminal P from the discrete Riccati equation
of that cost (so that with no limit active and no blocking the law is the discrete LQR).
Constraints, per horizontal axis and step: the thrust |u0 + du| <= max_thrust (hard), the
ship's predicted speed |v_k| <= max_speed and acceleration |v_{k+1} - v_k| <= max_acceleration
dt (soft: one slack per kind and axis, penalised, so that the QP stays feasible). The QP is
solved by OSQP (Stellato et al. 2020, Math. Prog. Comp. 12) set up once: only its linear
term and bounds change with x_0, so the factorisation is reused, and every solve is warm
started from the previous one. A solve that does not converge falls back to the LQR law.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp

SLACK_WEIGHT = 1.0e3  # a slack of max_speed costs as much as this many full-thrust moves


@dataclass
class MpcProblem:
    """The condensed QP: cost 1/2 U^T H U + (F x0)^T U, constraint rows G U with bounds
    lo0 + Lx x0 <= G U <= hi0 + Lx x0 (slacks appended to U)."""

    H: np.ndarray
    F: np.ndarray
    G: np.ndarray
    Lx: np.ndarray
    lo0: np.ndarray
    hi0: np.ndarray
    n_moves: int  # thrust entries of U (the rest are slacks)
    n_control: int
    Phi: np.ndarray
    Gamma: np.ndarray


def sampled_cost(design, lm, dt: float):
    """(Q_d, N_d, R_d) of the design's cost on [dx; xi] sampled at dt (module docstring)."""
    from tetherdyn.control.integral import augmented_problem  # noqa: PLC0415
    from tetherdyn.control.lqr import lqr_problem, resolve_weights  # noqa: PLC0415

    w = resolve_weights({**design.weights})
    p = lqr_problem(lm, w, design.weights.get("thrust"))
    if design.integral is not None:
        p, _ = augmented_problem(p, design.integral.Ci, design.integral.allowance)
    return p.Q * dt, p.N * dt, p.R * dt


def build_problem(design, lm, plant, limits, u0: np.ndarray, horizon: int, block: int) -> MpcProblem:
    """The condensed QP of ``design`` on the sampled ``plant`` (SampledPlant) with the ship's
    ``limits`` (ShipLimits) and steady thrust ``u0`` [N] per control input."""
    from tetherdyn.control.integral import augmented_sampled  # noqa: PLC0415

    dt = plant.dt
    Phi, Gamma = plant.Phi, plant.Gamma_u
    if design.integral is not None:
        Phi, Gamma = augmented_sampled(Phi, Gamma, design.integral.Ci, dt)
    Q, N, R = sampled_cost(design, lm, dt)
    n, c = Gamma.shape
    P = sla.solve_discrete_are(Phi, Gamma, Q, R, s=N)
    moves = math.ceil(horizon / block)
    nu = c * moves
    # predictions x_1 .. x_N: Sx (N n, n), Su (N n, nu)
    Sx = np.empty((horizon * n, n))
    Su = np.zeros((horizon * n, nu))
    x_pow = np.eye(n)
    for k in range(horizon):  # x_{k+1} = Phi x_k + Gamma u_k
        prev = Su[(k - 1) * n:k * n] if k else np.zeros((n, nu))
        Su[k * n:(k + 1) * n] = Phi @ prev
        j = k // block
        Su[k * n:(k + 1) * n, j * c:(j + 1) * c] += Gamma
        x_pow = Phi @ x_pow
        Sx[k * n:(k + 1) * n] = x_pow
    # input of step k in terms of U: u_k = T_k U
    T = np.zeros((horizon * c, nu))
    for k in range(horizon):
        T[k * c:(k + 1) * c, (k // block) * c:(k // block + 1) * c] = np.eye(c)
    # states x_0 .. x_{N-1} entering the stage cost: x_0 itself, then Sx/Su rows shifted
    Sx0 = np.vstack([np.eye(n), Sx[:-n]])
    Su0 = np.vstack([np.zeros((n, nu)), Su[:-n]])
    Qbar = sp.block_diag([Q] * horizon).toarray()
    Nbar = sp.block_diag([N] * horizon).toarray()
    Rbar = sp.block_diag([R] * horizon).toarray()
    last = slice((horizon - 1) * n, horizon * n)
    H = (Su0.T @ Qbar @ Su0 + Su0.T @ Nbar @ T + T.T @ Nbar.T @ Su0 + T.T @ Rbar @ T
         + Su[last].T @ P @ Su[last])
    F = Su0.T @ Qbar @ Sx0 + T.T @ Nbar.T @ Sx0 + Su[last].T @ P @ Sx[last]
    H, F = 2.0 * H, 2.0 * F  # 1/2 U^T H U + (F x0)^T U

    names = list(design.state_names)
    vel = [names.index(f"node0.v{a}") for a in (n.rsplit("_", 1)[-1] for n in design.control_names)]
    # rows: thrust (moves x c), speed (N x c), acceleration (N x c)
    V = np.vstack([Sx[k * n + np.array(vel)] for k in range(horizon)])  # (N c, n)
    Vu = np.vstack([Su[k * n + np.array(vel)] for k in range(horizon)])
    V_prev = np.vstack([np.eye(n)[vel]] + [Sx[k * n + np.array(vel)] for k in range(horizon - 1)])
    Vu_prev = np.vstack([np.zeros((c, nu))] + [Su[k * n + np.array(vel)] for k in range(horizon - 1)])
    n_slack = 2 * c  # speed and acceleration, per axis
    G_thrust = np.hstack([np.eye(nu), np.zeros((nu, n_slack))])
    slack_of = np.zeros((horizon * c, n_slack))
    for k in range(horizon):
        slack_of[k * c:(k + 1) * c, :c] = np.eye(c)
    acc_slack = np.roll(slack_of, c, axis=1)
    rows_v = horizon * c
    G = np.vstack([G_thrust,
                   np.hstack([Vu, -slack_of]), np.hstack([Vu, slack_of]),
                   np.hstack([Vu - Vu_prev, -acc_slack]), np.hstack([Vu - Vu_prev, acc_slack]),
                   np.hstack([np.zeros((n_slack, nu)), np.eye(n_slack)])])
    big = 1e30
    u_lo = np.tile(-limits.max_thrust - u0, moves)
    u_hi = np.tile(limits.max_thrust - u0, moves)
    vmax, amax = limits.max_speed, limits.max_acceleration * dt
    lo0 = np.concatenate([u_lo, np.full(rows_v, -big), np.full(rows_v, -vmax), np.full(rows_v, -big),
                          np.full(rows_v, -amax), np.zeros(n_slack)])
    hi0 = np.concatenate([u_hi, np.full(rows_v, vmax), np.full(rows_v, big), np.full(rows_v, amax),
                          np.full(rows_v, big), np.full(n_slack, big)])
    Lx = np.vstack([np.zeros((nu, n)), -V, -V, -(V - V_prev), -(V - V_prev), np.zeros((n_slack, n))])
    scale = max(float(np.max(np.abs(np.diag(H)))), 1e-300) * (limits.max_thrust / limits.max_speed) ** 2
    Hs = np.zeros((nu + n_slack, nu + n_slack))
    Hs[:nu, :nu] = H
    Hs[nu:, nu:] = 2.0 * SLACK_WEIGHT * scale * np.eye(n_slack)
    Fs = np.vstack([F, np.zeros((n_slack, n))])
    return MpcProblem(H=Hs, F=Fs, G=G, Lx=Lx, lo0=lo0, hi0=hi0, n_moves=nu, n_control=c, Phi=Phi, Gamma=Gamma)


@dataclass
class MpcLaw:
    """The running MPC: :meth:`command` solves the QP from the (estimated) deviation dx and
    the integrator states, and returns the first thrust move [N]; ``log`` keeps every solve's
    time [s], iterations and status. ``index`` maps the design's state order to the model's."""

    problem: MpcProblem
    index: np.ndarray
    fallback: np.ndarray  # the LQR gain [K, K_i] on [dx (design order); xi]
    thrust_scale: float  # N, the thrust is solved for in these units
    log: dict = field(default_factory=lambda: {"solve_time": [], "iterations": [], "status": [],
                                               "fallback": []})

    def __post_init__(self):
        import osqp  # noqa: PLC0415

        p = self.problem
        s = np.ones(p.H.shape[0])
        s[: p.n_moves] = self.thrust_scale  # U = s * U_scaled
        self._s = s
        self._solver = osqp.OSQP()
        H = (p.H * s[:, None]) * s[None, :]
        self._hnorm = float(np.max(np.abs(np.diag(H)[: p.n_moves])))  # the thrust moves' scale
        self._solver.setup(sp.csc_matrix(np.triu(H / self._hnorm)), np.zeros(p.H.shape[0]),
                           sp.csc_matrix(p.G * s[None, :]), p.lo0, p.hi0, verbose=False, warm_starting=True,
                           polishing=False, eps_abs=1e-7, eps_rel=1e-7, max_iter=20000)

    def command(self, dx: np.ndarray, integrators) -> np.ndarray:
        """Thrust deviation [N] of the first move, from dx (model order) and the integrators."""
        x = dx[self.index]
        if integrators is not None:
            x = np.concatenate([x, integrators.xi])
        p = self.problem
        q = (p.F @ x) * self._s / self._hnorm
        shift = p.Lx @ x
        self._solver.update(q=q, l=p.lo0 + shift, u=p.hi0 + shift)
        started = time.perf_counter()
        res = self._solver.solve()
        self.log["solve_time"].append(time.perf_counter() - started)
        self.log["iterations"].append(int(res.info.iter))
        self.log["status"].append(str(res.info.status))
        ok = res.info.status_val in (1, 2) and res.x is not None and np.all(np.isfinite(res.x))
        self.log["fallback"].append(not ok)
        if not ok:
            return -self.fallback @ x
        return (res.x * self._s)[: p.n_control]


def mpc_for(design, lm, model, limits, u0: np.ndarray, interval: float, horizon: int, block: int) -> MpcLaw:
    """The MPC of ``design`` (an LqrDesign on ``lm``) for ``model``'s state order."""
    from tetherdyn.control.performance import SampledPlant  # noqa: PLC0415
    from tetherdyn.control.states import state_map  # noqa: PLC0415

    plant = SampledPlant.from_linear_model(lm, interval)
    problem = build_problem(design, lm, plant, limits, np.asarray(u0, float), horizon, block)
    gain = design.K if design.integral is None else np.hstack([design.K, design.integral.Ki])
    return MpcLaw(problem=problem, index=state_map(design.state_names, model), fallback=gain,
                  thrust_scale=limits.max_thrust)


def solve_time_stats(log: dict) -> dict:
    """Median, 95th percentile and largest solve time [s], mean iterations, fallbacks."""
    t = np.asarray(log["solve_time"], float)
    if t.size == 0:
        return {"solves": 0}
    return {"solves": int(t.size), "solve_time_median_s": float(np.median(t)),
            "solve_time_p95_s": float(np.percentile(t, 95)), "solve_time_max_s": float(t.max()),
            "iterations_mean": float(np.mean(log["iterations"])), "fallbacks": int(np.sum(log["fallback"]))}
