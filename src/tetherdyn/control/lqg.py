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
(Doyle 1978, IEEE TAC 23(4)). The recovery is bought with sensor noise in the thrust, and it
stops short of the target with a whole interval of delay; the gain flown on the estimate is
therefore designed with its own weights (:func:`lqg_weights`, ``[control.estimator.weights]``):
a tighter ship-speed allowance damps the ship, which widens the target loop's disk margin at
its crossover, so that a moderate q brings the LQG loop above the required margin.

A motion input's DP reference (four states of its linear model) is the controller's own
state: it is read exactly, a channel of nominal noise :data:`REFERENCE_NOISE`, and the
recovery noise q / m (m: :func:`recovery_mass`) acts on the plant's rows only.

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

# a motion input's DP reference (x, y [m], vx, vy [m/s]) is the controller's own state, read
# exactly; the filter takes it as a channel with this nominal noise (well below the GNSS's,
# to keep the Riccati equation well conditioned)
REFERENCE_NOISE = np.array([1.0e-3, 1.0e-3, 1.0e-4, 1.0e-4])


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

    @property
    def n_reference(self) -> int:
        """Channels of the DP reference (a motion input's; 0 for the thrust input)."""
        return self.n_meas - len(self.sensors.channels)


def lqg_weights(weights, estimator) -> dict:
    """The LQR weights of the gain flown on the estimate: ``weights`` (ControlWeights, its dict
    or None) with the keys the estimator's ``weights`` sets replaced (module docstring)."""
    from tetherdyn.control.lqr import resolve_weights  # noqa: PLC0415

    return {**resolve_weights(weights).model_dump(), **estimator.weights.model_dump(exclude_none=True)}


def plant_states(design, model) -> np.ndarray:
    """Index into ``model``'s state of the design's plant states (all but a motion input's DP
    reference, which the controller itself generates and knows exactly)."""
    from tetherdyn.control.motion import REFERENCE_STATES, is_motion  # noqa: PLC0415
    from tetherdyn.control.states import state_map  # noqa: PLC0415

    n = len(design.state_names) - (len(REFERENCE_STATES) if is_motion(design) else 0)
    return state_map(design.state_names[:n], model)


def design_lqg(lm, design, model, estimator, interval: float, *, plant: SampledPlant | None = None
               ) -> LqgDesign:
    """Kalman filter for ``design`` (an LqrDesign on ``lm``) from the sensors of ``estimator``
    (:class:`tetherdyn.scenarios.schema.control.Estimator`); ``model`` is the nonlinear model whose
    measurement function gives C at the design's x0 (zero columns for a motion input's DP
    reference states: no sensor sees them, the filter predicts them from the commands)."""
    from tetherdyn.control.performance import n_dof  # noqa: PLC0415

    sensors = SensorSet.from_estimator(estimator)
    sensors.check_rates(interval)
    plant = plant or SampledPlant.from_linear_model(lm, interval)
    index = plant_states(design, model)
    x0 = np.empty(index.size)
    x0[index] = design.x0[: index.size]
    n, nd = plant.Phi.shape[0], n_dof(lm)
    n_ref = n - index.size
    C_x = np.zeros((len(sensors.channels) + n_ref, n))
    C_x[: len(sensors.channels), : index.size] = measurement_matrix(model, x0, sensors.names)[:, index]
    C_x[len(sensors.channels):, index.size:] = np.eye(n_ref)
    noise = np.concatenate([sensors.noise, REFERENCE_NOISE[:n_ref]])
    Gw = plant.Gamma_w
    nw = Gw.shape[1]
    E = np.zeros((n, nw))
    E[nd:2 * nd] = np.asarray(lm.B, float)[:nd, lm.n_control:]  # M^-1 B_wdot
    Phi = np.block([[plant.Phi, Gw], [np.zeros((nw, n)), np.eye(nw)]])
    Gamma = np.vstack([plant.Gamma_u, np.zeros((nw, plant.Gamma_u.shape[1]))])
    H = np.hstack([np.eye(n), E])
    W = np.zeros_like(Phi)
    q = estimator.recovery_thrust / (recovery_mass(model) if n_ref else 1.0)
    Gp = plant.Gamma_u[: index.size]  # the recovery noise acts on the plant, not on the reference
    W[: index.size, : index.size] = q**2 * Gp @ Gp.T
    W[index.size:n, index.size:n] = np.diag(REFERENCE_NOISE[:n_ref] ** 2)  # keeps its modes detectable
    W[n:, n:] = estimator.wind_noise**2 * np.eye(nw)
    W = 0.5 * (W + W.T)
    C = C_x @ H
    kalman = steady_kalman(Phi, C, W, noise)
    return LqgDesign(design=design, sensors=sensors, Phi=Phi, Gamma=Gamma, C=C, H=H, C_x=C_x, plant=plant,
                     kalman=kalman, delay=sensors.delay_steps(interval), interval=interval,
                     seed=estimator.seed)


def recovery_mass(model) -> float:
    """Mass [kg] turning the recovery thrust q [N] into the acceleration noise q / m of a
    motion input (whose input is the DP reference's acceleration): the mean of the ship's
    surge and sway masses (:func:`tetherdyn.control.limits.ship_body_mass`)."""
    from tetherdyn.control.limits import ship_body_mass  # noqa: PLC0415

    return float(np.mean(ship_body_mass(model)))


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
        self.ref0 = self._reference(0.0) if lqg.n_reference else None
        self.rng = np.random.default_rng(lqg.seed)
        self.noise = noise
        self.state = initial_state(lqg)
        self._pending: tuple[np.ndarray, np.ndarray] | None = None
        self.log: dict = {"time": [], "measured": [], "estimate_error": []}

    def _reference(self, t: float) -> np.ndarray:
        from tetherdyn.control.motion import reference_at  # noqa: PLC0415

        return reference_at(self.model.reference, t)

    def deviation(self, t: float, y: np.ndarray) -> np.ndarray:
        """dx^ on the design's state order from the sensors at state y of time t."""
        meas = measure(self.model, t, y, self.lqg.sensors.names) - self.y0
        if self.noise:
            meas = meas + self.lqg.sensors.noise * self.rng.standard_normal(meas.size)
        if self.lqg.n_reference:  # read exactly
            meas = np.concatenate([meas, self._reference(t) - self.ref0])
        x, zf = estimate_step(self.lqg, self.state, meas)
        self._pending = (zf, meas)
        self.log["time"].append(t)
        self.log["measured"].append(meas)
        return x

    def estimate(self, t: float, y: np.ndarray) -> np.ndarray:
        """dx^ of the plant's states on the model's state order."""
        x = self.deviation(t, y)
        out = np.empty(self.index.size)
        out[self.index] = x[: self.index.size]
        return out

    def applied(self, du: np.ndarray) -> None:
        zf, meas = self._pending
        self.state = advance_step(self.lqg, self.state, zf, meas, du)


class EstimatedMotion:
    """A motion input's controller (:class:`tetherdyn.control.motion.MotionController`) fed
    the estimate: it sees the plant's state as x0 + dx^ (and its own DP reference exactly);
    the estimator is told the reference acceleration actually applied."""

    def __init__(self, inner, estimator: DelayedKalman, x0_model: np.ndarray):
        self.inner, self.estimator, self.x0_model = inner, estimator, np.asarray(x0_model, float)
        self.interval, self.log = inner.interval, inner.log

    def thrust(self, t: float, y: np.ndarray) -> np.ndarray:
        bias = self.inner.thrust(t, self.x0_model + self.estimator.estimate(t, y))
        self.estimator.applied(np.asarray(self.log["applied"][-1], float))
        return bias

    def summary(self, dataset) -> dict:
        return self.inner.summary(dataset)


def controller_matrices(lqg: LqgDesign) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(Ac, Bc, Cc, Dc) of the LQG controller y_k -> u_k, state [z, samples, inputs, xi, u_prev]:
    the estimator steps and the law u = -K x^ - K_i xi (integrators xi += dt C_i x^, no
    limits), through the thrusters' filter u_k = A_d u_{k-1} + (I - A_d) u of a design with a
    roll-off (:mod:`tetherdyn.control.rolloff`; u_prev its state, absent without), found by
    applying the (linear) step functions to unit vectors."""
    d = lqg.design
    gains = d.integral
    n, p, c, m = lqg.Phi.shape[0], lqg.n_meas, lqg.Gamma.shape[1], lqg.delay
    n_i = 0 if gains is None else gains.Ci.shape[0]
    Ad = None if d.rolloff is None else d.rolloff.sampled(lqg.interval)
    n_f = 0 if Ad is None else c
    sizes = [n, m * p, m * c, n_i, n_f]
    ns = sum(sizes)

    def unpack(v):
        z, rest = v[:n], v[n:]
        samples, rest = rest[: m * p].reshape(m, p), rest[m * p:]
        inputs, rest = rest[: m * c].reshape(m, c), rest[m * c:]
        return EstimatorState(z, samples, inputs), rest[:n_i], rest[n_i:]

    def step(v, y):
        s, xi, u_prev = unpack(v)
        x, zf = estimate_step(lqg, s, y)
        u = -d.K @ x - (gains.Ki @ xi if n_i else 0.0)
        if n_f:
            u = Ad @ u_prev + u - Ad @ u
        s2 = advance_step(lqg, s, zf, y, u)
        xi2 = xi + lqg.interval * (gains.Ci @ x) if n_i else xi
        return np.concatenate([s2.z, s2.samples.ravel(), s2.inputs.ravel(), xi2, u[:n_f]]), u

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
    (with the integrators of the design, as implemented); with a roll-off the law's thrust
    passes the thrusters' filter (:mod:`tetherdyn.control.rolloff`) before the loop's break."""
    import control  # noqa: PLC0415

    from tetherdyn.control.integral import augmented_sampled  # noqa: PLC0415

    Pa, Ga, Ka = Phi, Gamma, design.K
    if design.integral is not None:
        Pa, Ga = augmented_sampled(Phi, Gamma, design.integral.Ci, interval)
        Ka = np.hstack([design.K, design.integral.Ki])
    nc = Ka.shape[0]
    loop = control.ss(Pa, Ga, Ka, np.zeros((nc, Ga.shape[1])), interval)
    if design.rolloff is None:
        return loop
    Ad = design.rolloff.sampled(interval)  # u = -(filter)(Ka x): the filter in series
    return control.ss(Ad, np.eye(nc) - Ad, Ad, np.eye(nc) - Ad, interval) * loop


def sampled_omega(interval: float, n: int = 1500) -> np.ndarray:
    """Frequencies [rad/s] from 1e-6 to just below the Nyquist frequency pi/dt."""
    return np.logspace(-6.0, math.log10(0.999 * math.pi / interval), n)


def closed_loop_radius(L) -> float:
    """Spectral radius of the loop closed by unit negative feedback (below 1: stable)."""
    import control  # noqa: PLC0415

    cl = control.feedback(L, np.eye(L.ninputs))
    return float(np.max(np.abs(np.linalg.eigvals(cl.A))))
