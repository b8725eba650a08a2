"""A roll-off designed into the gain: the thrust command low-passed (docs/control.md, section 10).

The thrusters are given a first-order low-pass of corner omega_c = 1/tau [rad/s] on each
channel, f' = (v - f) / tau, with v the command [N] and f the physical thrust [N], and the LQR
is designed on the plant augmented with these filter states (Gupta 1980, "Frequency-shaped
cost functionals", IEEE TAC 25(6); Anderson & Moore 1990, Optimal Control, ch. 9):

    [x; f]' = [[A, B], [0, -I/tau]] [x; f] + [0; I/tau] v,
    J = integral of  z^T W_z z + v^T R_u v  dt,   z = C_z x + D_z f.

The Bryson thrust cost R_u is charged on the command: on the physical thrust it reads
R_u |1 + j omega tau|^2, a weight rising above the corner. The gain v = -K_x x - K_f f gives
the closed filter f' = -F (f + K_eff x), F = (I + K_f) / tau, K_eff = (I + K_f)^-1 K_x: the
law is the static gain K_eff low-passed by the corner matrix F. Sampled at the control
interval dt with the estimate held (zero-order hold), the thrust applied over interval k is
the filter's value at its end,

    u_k = A_d u_{k-1} + (I - A_d)(-K_eff x^_k),   A_d = exp(-F dt),

so that an infinitely fast filter (A_d -> 0) gives back the plain law (the reduced problem of
the singular perturbation is the plain LQR: Kokotovic, Khalil & O'Reilly 1986, ch. 6). The
filter state is the thrust last applied: a controller state, known exactly, so the Kalman
filter needs no model of it (its input is that thrust). With integral action x holds the
integrators too (K_eff then splits into the design's K and K_i).

For the PBH and Riccati solvers the filter state is taken in units of the thrust allowance
(f = U f_s, U = diag(sqrt(effort / R_u)), the scaling of :func:`tetherdyn.control.lqr.checked_gain`).
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import scipy.linalg as sla


@dataclass
class RolloffGains:
    """The roll-off part of a design: ``corner`` omega_c [rad/s] of the thrusters' filter and
    ``Kf`` [-] (n_control, n_control), the augmented gain on the filter states (physical units)."""

    corner: float
    Kf: np.ndarray

    @property
    def closed_corner(self) -> np.ndarray:
        """F = (I + K_f) omega_c [1/s], the corner matrix of the closed filter."""
        return (np.eye(self.Kf.shape[0]) + self.Kf) * self.corner

    def sampled(self, dt: float) -> np.ndarray:
        """A_d = exp(-F dt) of the sampled law (module docstring)."""
        return sla.expm(-self.closed_corner * dt)


def augmented_problem(p, corner: float, effort: float):
    """(the problem on [x; f_s], U [N] per channel) of a
    :class:`tetherdyn.control.lqr.LqrProblem` ``p`` (module docstring; f_s = f / U)."""
    n, nc = p.B.shape
    U = np.sqrt(effort / p.thrust_weights)
    A = np.block([[p.A, p.B * U], [np.zeros((nc, n)), -corner * np.eye(nc)]])
    B = np.vstack([np.zeros((n, nc)), corner * np.diag(1.0 / U)])
    thrust_cost = p.R - np.diag(p.thrust_weights)  # D_z^T W_z D_z, now on the physical thrust
    Q = np.block([[p.Q, p.N * U], [(p.N * U).T, U[:, None] * thrust_cost * U]])
    return replace(p, A=A, B=B, Q=0.5 * (Q + Q.T), R=np.diag(p.thrust_weights), N=np.zeros((n + nc, nc))), U


def split_gain(K: np.ndarray, corner: float, U: np.ndarray) -> tuple[np.ndarray, RolloffGains]:
    """(K_eff on x, RolloffGains) of the augmented gain K = [K_x, K_fs] on [x; f_s]."""
    nc = U.size
    Kf = K[:, -nc:] / U[None, :]
    return np.linalg.solve(np.eye(nc) + Kf, K[:, :-nc]), RolloffGains(corner=float(corner), Kf=Kf)


def broken_at_thrust(A: np.ndarray, B: np.ndarray, K: np.ndarray, gains: RolloffGains
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(A_L, B_L, K_L) of the continuous loop broken at the physical thrust u as a state
    feedback u = -K_L X on X = [x; f]: x' = A x + B u, f' = -F (f + K x), u = f, so
    K_L = [0, -I] (for :func:`tetherdyn.control.margins.loop_at_input_margins`)."""
    n, nc = B.shape
    F = gains.closed_corner
    A_L = np.block([[A, np.zeros((n, nc))], [-F @ K, -F]])
    return A_L, np.vstack([B, np.zeros((nc, nc))]), np.hstack([np.zeros((nc, n)), -np.eye(nc)])


def sampled_closed_loop(Phi: np.ndarray, Gamma: np.ndarray, K: np.ndarray, gains: RolloffGains, dt: float
                        ) -> np.ndarray:
    """The sampled loop's matrix on [x_k; u_(k-1)] under u_k = A_d u_(k-1) - (I - A_d) K x_k."""
    Ad = gains.sampled(dt)
    G = (np.eye(Ad.shape[0]) - Ad) @ K
    return np.block([[Phi - Gamma @ G, Gamma @ Ad], [-G, Ad]])


def sampled_radius(plant, K: np.ndarray, gains: RolloffGains | None, dt: float) -> float:
    """Spectral radius of the sampled loop u = -K x on ``plant`` (a SampledPlant), through the
    thrusters' filter of ``gains`` when given (below 1: stable)."""
    if gains is None:
        return plant.closed_loop_radius(K)
    loop = sampled_closed_loop(plant.Phi, plant.Gamma_u, K, gains, dt)
    return float(np.max(np.abs(np.linalg.eigvals(loop))))


class Rolloff:
    """The filter of a running controller: :meth:`filtered` turns the static law's thrust
    deviation u_s [N] into u_k = A_d u_{k-1} + (I - A_d) u_s; :meth:`applied` records the
    deviation actually applied (after the ship's limits), the filter's state."""

    def __init__(self, gains: RolloffGains, dt: float):
        self.Ad = gains.sampled(dt)
        self.u = np.zeros(self.Ad.shape[0])

    def filtered(self, u_static: np.ndarray) -> np.ndarray:
        return self.Ad @ self.u + u_static - self.Ad @ u_static

    def applied(self, du: np.ndarray) -> None:
        self.u = np.asarray(du, float).copy()
