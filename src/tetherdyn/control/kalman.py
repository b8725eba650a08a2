"""Steady-state discrete Kalman filter (docs/control.md, output feedback).

For x_{k+1} = Phi x_k + Gamma u_k + w_k, y_k = C x_k + v_k with white noises of
covariances E[w w^T] = W, E[v v^T] = V, the a priori error covariance P of the steady-state
filter solves the filter Riccati equation (Anderson & Moore 1979, Optimal Filtering, ch. 4)

    P = Phi P Phi^T - Phi P C^T (C P C^T + V)^-1 C P Phi^T + W,

the measurement update is x^_{k|k} = x^_{k|k-1} + M (y_k - C x^_{k|k-1}) with
M = P C^T (C P C^T + V)^-1, and the prediction x^_{k+1|k} = Phi x^_{k|k} + Gamma u_k. The
a priori error obeys e_{k+1} = Phi (I - M C) e_k + noise: its eigenvalues are the filter's
poles. The measurements are whitened (divided by their noise standard deviation) before
the Riccati equation is solved, so that channels of different units count alike.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from tetherdyn.errors import ScenarioError


@dataclass
class KalmanFilter:
    """Steady-state gains: ``M`` (n_state, n_meas) of the measurement update, ``P`` the a
    priori error covariance [state unit^2], ``poles`` the eigenvalues of Phi (I - M C)."""

    M: np.ndarray
    P: np.ndarray
    poles: np.ndarray

    @property
    def spectral_radius(self) -> float:
        return float(np.max(np.abs(self.poles)))


def steady_kalman(Phi: np.ndarray, C: np.ndarray, W: np.ndarray, noise: np.ndarray) -> KalmanFilter:
    """Steady-state filter of (Phi, C) with process noise covariance W and independent
    measurement noises of standard deviations ``noise`` (module docstring).

    Raises :class:`ScenarioError` when the Riccati equation has no stabilising solution
    (a mode on or outside the unit circle that the sensors do not see or the noise does not
    excite).
    """
    Cs = C / noise[:, None]  # whitened: V = I
    try:
        P = sla.solve_discrete_are(Phi.T, Cs.T, W, np.eye(C.shape[0]))
    except (np.linalg.LinAlgError, ValueError) as exc:
        raise ScenarioError("the Kalman filter's Riccati equation has no stabilising solution",
                            [f"{exc}; check that the sensors see every undamped mode"]) from None
    P = 0.5 * (P + P.T)
    Ms = P @ Cs.T @ np.linalg.inv(Cs @ P @ Cs.T + np.eye(C.shape[0]))
    M = Ms / noise[None, :]
    poles = np.linalg.eigvals(Phi @ (np.eye(Phi.shape[0]) - M @ C))
    if np.max(np.abs(poles)) >= 1.0:
        raise ScenarioError("the Kalman filter is not stable",
                            [f"largest |pole| of Phi (I - M C): {np.max(np.abs(poles)):.6g}"])
    return KalmanFilter(M=M, P=P, poles=poles)
