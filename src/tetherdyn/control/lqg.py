"""Output feedback (LQG): the LQR law on a Kalman estimate from real sensors (docs/control.md).

Separation principle: the gain K (and K_i) of the LQR design is kept; the state it acts on
is estimated by a steady-state Kalman filter (:mod:`tetherdyn.control.kalman`) on the linear
model sampled with a zero-order hold at the control interval dt, fed by the sensors of
:mod:`tetherdyn.control.sensors` (measurement rows C by differences of the measurement
function). The filter also estimates the wind: the offsets w of every band of the linear
model are states of its model, random walks w_{k+1} = w_k + n_k with steps of standard
deviation ``wind_noise`` (a persistent load the tether states are seen through; without
them the filter takes a gust for white noise and lags it),

    [x; w]_{k+1} = [[Phi, Gamma_w], [0, I]] [x; w] + [Gamma_u; 0] u,   y = C (x + E w),

where x + E w is the physical deviation dx (E = [0; M^-1 B_wdot], the state definition of
:mod:`tetherdyn.solvers.linearize`) on which the gain acts: dx^ = x^ + E w^. For loop-transfer
recovery a fictitious thrust noise q (``recovery_thrust``) adds q^2 Gamma_u Gamma_u^T to
the process noise of x (Doyle & Stein 1979, IEEE TAC 24(4); for sampled loops Maciejowski
1985, Automatica 21(1)): as q grows the loop broken at the plant input tends to the
state-feedback loop K (zI - Phi)^-1 Gamma, whose margins LQG alone does not guarantee
(Doyle 1978, IEEE TAC 23(4)).

Delays: a sample taken at t_k is used from t_{k+m} on, m the largest sensor delay rounded up
to whole control intervals (conservative for the faster sensors). The filter runs on the
delayed time line and its estimate is carried forward over the m intervals with the
thrusts applied meanwhile:

    z_j = s^_{j|j-1},   zf_j = z_j + M (y_j - C z_j),   z_{j+1} = Phi zf_j + Gamma u_j,
    s^_k = Phi^m zf_{k-m} + sum_{i=1..m} Phi^(i-1) Gamma u_{k-i},   dx^_k = H s^_k

(s = [x; w], Phi, Gamma, C of the filter's model above, H = [I, E]).

The loop analysed for the margins (:func:`lqg_loop`) is built from the same step functions
the running estimator uses (:class:`DelayedKalman`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tetherdyn.control.kalman import KalmanFilter, steady_kalman
from tetherdyn.control.performance import SampledPlant
from tetherdyn.control.sensors import SensorSet, measure, measurement_matrix


@dataclass
class LqgDesign:
    """A state-feedback design with its estimator: the filter's model (Phi, Gamma, C on
    s = [x; w], the design's state order then the wind bands), H (dx = H s), the sensor rows
    C_x on x of the plant, the filter, the delay m [intervals] and dt [s]."""

    design: object  # LqrDesign (K, integral)
    sensors: SensorSet
    Phi: np.ndarray
    Gamma: np.ndarray
    C: np.ndarray
    H: np.ndarray
    C_x: np.ndarray
    plant: SampledPlant
    kalman: KalmanFilter
    delay: int
    interval: float
    seed: int = 0

    @property
    def n_meas(self) -> int:
        return self.C.shape[0]


def design_lqg(lm, design, model, estimator, interval: float, *, plant: SampledPlant | None = None
               ) -> LqgDesign:
    """Kalman filter for ``design`` (an LqrDesign on ``lm``) from the sensors of ``estimator``
    (:class:`tetherdyn.scenarios.schema.control.Estimator`); ``model`` is the nonlinear model whose
    measurement function gives C at the design's x0."""
    from tetherdyn.control.states import state_map  # noqa: PLC0415

    sensors = SensorSet.from_estimator(estimator)
    sensors.check_rates(interval)
    plant = plant or SampledPlant.from_linear_model(lm, interval)
    index = state_map(design.state_names, model)
    x0 = np.empty(index.size)
    x0[index] = design.x0
    C_x = measurement_matrix(model, x0, sensors.names)[:, index]
    n, nd = plant.Phi.shape[0], plant.Phi.shape[0] // 2
    Gw = plant.Gamma_w
    nw = Gw.shape[1]
    E = np.zeros((n, nw))
    E[nd:] = np.asarray(lm.B, float)[:nd, lm.n_control:]  # M^-1 B_wdot
    Phi = np.block([[plant.Phi, Gw], [np.zeros((nw, n)), np.eye(nw)]])
    Gamma = np.vstack([plant.Gamma_u, np.zeros((nw, plant.Gamma_u.shape[1]))])
    H = np.hstack([np.eye(n), E])
    W = np.zeros_like(Phi)
    W[:n, :n] = estimator.recovery_thrust**2 * plant.Gamma_u @ plant.Gamma_u.T
    W[n:, n:] = estimator.wind_noise**2 * np.eye(nw)
    W = 0.5 * (W + W.T)
    C = C_x @ H
    kalman = steady_kalman(Phi, C, W, sensors.noise)
    return LqgDesign(design=design, sensors=sensors, Phi=Phi, Gamma=Gamma, C=C, H=H, C_x=C_x, plant=plant,
                     kalman=kalman, delay=sensors.delay_steps(interval), interval=interval,
                     seed=estimator.seed)


@dataclass
class EstimatorState:
    """z = x^_{j|j-1} on the delayed time line, the samples waiting (newest first) and the
    thrusts applied since (newest first), all deviations on the design's state order."""

    z: np.ndarray
    samples: np.ndarray  # (m, n_meas)
    inputs: np.ndarray  # (m, n_control)


def initial_state(lqg: LqgDesign) -> EstimatorState:
    """At the steady state: no deviation, nothing pending."""
    m = lqg.delay
    return EstimatorState(np.zeros(lqg.Phi.shape[0]), np.zeros((m, lqg.n_meas)),
                          np.zeros((m, lqg.Gamma.shape[1])))


def estimate_step(lqg: LqgDesign, s: EstimatorState, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(dx^_k, zf) from the estimator state and the sample y_k just taken (module docstring)."""
    due = s.samples[-1] if lqg.delay else y
    zf = s.z + lqg.kalman.M @ (due - lqg.C @ s.z)
    x = zf
    for u in s.inputs[::-1]:  # oldest first: u_{k-m} ... u_{k-1}
        x = lqg.Phi @ x + lqg.Gamma @ u
    return lqg.H @ x, zf


def advance_step(lqg: LqgDesign, s: EstimatorState, zf: np.ndarray, y: np.ndarray, u: np.ndarray
                 ) -> EstimatorState:
    """The estimator state for k + 1, after the thrust deviation u_k was applied."""
    if lqg.delay == 0:
        return EstimatorState(lqg.Phi @ zf + lqg.Gamma @ u, s.samples, s.inputs)
    z = lqg.Phi @ zf + lqg.Gamma @ s.inputs[-1]
    return EstimatorState(z, np.vstack([y, s.samples[:-1]]), np.vstack([u, s.inputs[:-1]]))


class DelayedKalman:
    """The running estimator of a controller (:class:`tetherdyn.control.closed_loop.LqrController`):
    :meth:`estimate` samples the sensors on the nonlinear model with seeded white noise and
    returns the estimated deviation dx^ (model state order); :meth:`applied` takes the thrust
    deviation actually applied."""

    def __init__(self, lqg: LqgDesign, model, x0_model: np.ndarray, index: np.ndarray, *, noise: bool = True):
        self.lqg, self.model, self.index = lqg, model, index
        self.y0 = measure(model, 0.0, x0_model, lqg.sensors.names)
        self.rng = np.random.default_rng(lqg.seed)
        self.noise = noise
        self.state = initial_state(lqg)
        self._pending: tuple[np.ndarray, np.ndarray] | None = None
        self.log: dict = {"time": [], "measured": [], "estimate_error": []}

    def estimate(self, t: float, y: np.ndarray) -> np.ndarray:
        meas = measure(self.model, t, y, self.lqg.sensors.names) - self.y0
        if self.noise:
            meas = meas + self.lqg.sensors.noise * self.rng.standard_normal(meas.size)
        x, zf = estimate_step(self.lqg, self.state, meas)
        self._pending = (zf, meas)
        out = np.empty(x.size)
        out[self.index] = x
        self.log["time"].append(t)
        self.log["measured"].append(meas)
        return out

    def applied(self, du: np.ndarray) -> None:
        zf, meas = self._pending
        self.state = advance_step(self.lqg, self.state, zf, meas, du)


def controller_matrices(lqg: LqgDesign) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(Ac, Bc, Cc, Dc) of the LQG controller y_k -> u_k, state [z, samples, inputs, xi]:
    the estimator steps and the law u = -K x^ - K_i xi (integrators xi += dt C_i x^, no
    limits), found by applying the (linear) step functions to unit vectors."""
    d = lqg.design
    gains = d.integral
    n, p, c, m = lqg.Phi.shape[0], lqg.n_meas, lqg.Gamma.shape[1], lqg.delay
    n_i = 0 if gains is None else gains.Ci.shape[0]
    sizes = [n, m * p, m * c, n_i]
    ns = sum(sizes)

    def unpack(v):
        z, rest = v[:n], v[n:]
        samples, rest = rest[: m * p].reshape(m, p), rest[m * p:]
        inputs, xi = rest[: m * c].reshape(m, c), rest[m * c:]
        return EstimatorState(z, samples, inputs), xi

    def step(v, y):
        s, xi = unpack(v)
        x, zf = estimate_step(lqg, s, y)
        u = -d.K @ x - (gains.Ki @ xi if n_i else 0.0)
        s2 = advance_step(lqg, s, zf, y, u)
        xi2 = xi + lqg.interval * (gains.Ci @ x) if n_i else xi
        return np.concatenate([s2.z, s2.samples.ravel(), s2.inputs.ravel(), xi2]), u

    Ac, Cc = np.empty((ns, ns)), np.empty((c, ns))
    for j in range(ns):
        e = np.zeros(ns)
        e[j] = 1.0
        Ac[:, j], Cc[:, j] = step(e, np.zeros(p))
    Bc, Dc = np.empty((ns, p)), np.empty((c, p))
    for j in range(p):
        e = np.zeros(p)
        e[j] = 1.0
        Bc[:, j], Dc[:, j] = step(np.zeros(ns), e)
    return Ac, Bc, Cc, Dc


def lqg_loop(lqg: LqgDesign):
    """The LQG loop broken at the plant input (negative feedback), a discrete python-control
    StateSpace: L(z) = -Ctrl(z) C_x (zI - Phi_x)^-1 Gamma_u (the plant without wind)."""
    import control  # noqa: PLC0415

    p = lqg.plant
    plant = control.ss(p.Phi, p.Gamma_u, lqg.C_x, np.zeros((lqg.n_meas, p.Gamma_u.shape[1])), lqg.interval)
    ctrl = control.ss(*controller_matrices(lqg), lqg.interval)
    return -(ctrl * plant)


def state_feedback_loop(Phi: np.ndarray, Gamma: np.ndarray, design, interval: float):
    """The sampled state-feedback loop at the plant input, K_a (zI - Phi_a)^-1 Gamma_a
    (with the integrators of the design, as implemented)."""
    import control  # noqa: PLC0415

    from tetherdyn.control.integral import augmented_sampled  # noqa: PLC0415

    if design.integral is None:
        return control.ss(Phi, Gamma, design.K, np.zeros((design.K.shape[0], Gamma.shape[1])), interval)
    Pa, Ga = augmented_sampled(Phi, Gamma, design.integral.Ci, interval)
    Ka = np.hstack([design.K, design.integral.Ki])
    return control.ss(Pa, Ga, Ka, np.zeros((Ka.shape[0], Ga.shape[1])), interval)


def sampled_omega(interval: float, n: int = 1500) -> np.ndarray:
    """Frequencies [rad/s] from 1e-6 to just below the Nyquist frequency pi/dt."""
    return np.logspace(-6.0, math.log10(0.999 * math.pi / interval), n)


def closed_loop_radius(L) -> float:
    """Spectral radius of the loop closed by unit negative feedback (below 1: stable)."""
    import control  # noqa: PLC0415

    cl = control.feedback(L, np.eye(L.ninputs))
    return float(np.max(np.abs(np.linalg.eigvals(cl.A))))
