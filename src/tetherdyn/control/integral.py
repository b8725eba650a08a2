"""Integral action in the LQR: station keeping against persistent disturbances (docs/control.md).

The LQR of :mod:`tetherdyn.control.lqr` is proportional in the state: under a persistent
wind change its altitude and stress terms keep asking for thrust downwind, and the ship
sails away (issue 13). Integrators of chosen outputs z_i = C_i dx (the ship's displacement
from its station),

    xi' = C_i dx,      dx = y - x0(station)

are appended to the state and weighed by Bryson's rule with an allowance Xi [unit s]:
the augmented plant [[A, 0], [C_i, 0]], [B; 0] with cost Q_a = diag(Q, I / Xi^2),
N_a = [N; 0] gives du = -K dx - K_i xi. At a closed-loop equilibrium xi' = 0, hence
C_i dx = 0 exactly, whatever constant disturbance holds it there. A commanded station
(x_s, y_s) moves the set point x0 by that horizontal translation of every node (an
equilibrium again: the wind depends on altitude only, see :func:`translated_state`).

Such an equilibrium exists only when the square matrix condition of integral action holds:
[[A, B], [C_i, 0]] has full row rank (Davison 1976, IEEE TAC 21(1); Franklin, Powell &
Emami-Naeini, Feedback Control of Dynamic Systems, sec. 7.10); with more integrators than
inputs, or an integrated output that no steady input can move, it fails. The balloon's
altitude is such an output: the wind depends on altitude only, so the whole tether
translated horizontally is again an equilibrium (A has the translations in its null space)
with the same altitude, and in a steady wind the steady altitude does not depend on where
the ship holds station. Only a ship that keeps moving changes the relative wind, which is
the run-away the integrators are there to stop.

The same design serves both ship inputs (``base.ship.input``). For the motion input the
state has the DP reference (r_ref, v_ref) appended and the input is its acceleration a
(:mod:`tetherdyn.control.motion`); at a closed-loop equilibrium a = 0 and v_ref = 0, and
the integrators place the reference where the DP loop (proportional-derivative, no
integral of its own) holds the ship exactly at its station: upwind of it by the loop's
static error dF / (M_s omega^2) under a pull change dF (:mod:`tetherdyn.physics.ship`).

Anti-windup (Astrom & Hagglund 2006, Advanced PID Control, sec. 3.5), when the ship's
limits cut the command (the thrust: :func:`tetherdyn.control.closed_loop.limited_thrust`;
the reference's acceleration and speed: :class:`tetherdyn.control.motion.MotionController`):
back-calculation, xi += (dt / T_t) K_i^+ (du_command - du_applied), drives the
integrators back until the command fits the limits, with tracking time T_t; conditional
integration freezes them while a limit cuts the command.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from tetherdyn.control.lqr import (
    LqrDesign,
    LqrProblem,
    asdict_weights,
    cost_matrices,
    designed_gain,
    lqr_problem,
    resolve_weights,
    steady_thrust,
)
from tetherdyn.control.rolloff import Rolloff
from tetherdyn.errors import ScenarioError
from tetherdyn.scenarios.schema.control import ControlWeights, IntegralAction

RANK_TOL = 1e-10  # smallest singular value, relative to the largest, of the scaled rank test


@dataclass
class IntegralGains:
    """The integrator part of an augmented LQR design.

    ``Ki`` [input unit (N or m/s^2) per unit s] (n_control, n_integrators), ``Ci``
    (n_integrators, n_state) the integrated outputs on the design's state, ``station`` [m]
    the commanded (x, y) offset of the ship from its steady position.
    """

    Ki: np.ndarray
    Ci: np.ndarray
    outputs: list[str]
    station: np.ndarray
    allowance: float  # unit s
    anti_windup: str
    tracking_time: float  # s


def integrator_rows(lm, outputs: list[str]) -> np.ndarray:
    """C_i (n_integrators, n_state) of the named outputs (names of :func:`cost_matrices`).

    Raises :class:`ScenarioError` when an output feeds through the thrust (an integrator of
    it would close an algebraic loop)."""
    ci, di = cost_matrices(lm, outputs)
    if np.any(np.abs(di) > 0.0):
        raise ScenarioError("an integrated output depends directly on the thrust",
                            [f"{n}: feedthrough {d}" for n, d in zip(outputs, di) if np.any(d)])
    return ci


def rank_problem(A: np.ndarray, B: np.ndarray, Ci: np.ndarray, outputs: list[str]) -> str | None:
    """Why no equilibrium can zero the integrated outputs, or None.

    Tests the full row rank of [[A, B], [C_i, 0]] after scaling every row and column to unit
    norm (the states mix metres, m/s and newtons); deficient when its smallest singular value
    is below RANK_TOL of the largest.
    """
    n_i, n_c = Ci.shape[0], B.shape[1]
    if n_i > n_c:
        return (f"{n_i} integrators ({', '.join(outputs)}) but {n_c} control inputs: at most "
                f"{n_c} outputs can be held at their set points")
    M = np.block([[A, B], [Ci, np.zeros((n_i, n_c))]])
    M = M / np.maximum(np.linalg.norm(M, axis=0), 1e-300)
    M = M / np.maximum(np.linalg.norm(M, axis=1), 1e-300)[:, None]
    s = np.linalg.svd(M, compute_uv=False)
    if s[-1] >= RANK_TOL * s[0]:
        return None
    hint = ("; the steady altitude in a steady wind does not depend on the ship's station "
            "(only a ship that keeps moving changes it)") if "balloon_altitude" in outputs else ""
    return (f"[[A, B], [C_i, 0]] is rank deficient (smallest relative singular value "
            f"{s[-1] / s[0]:.2g}): no steady input holds {', '.join(outputs)} at their set points{hint}")


def augmented_problem(p: LqrProblem, Ci: np.ndarray, allowance: float) -> tuple[LqrProblem, np.ndarray]:
    """The problem on [dx; xi] (module docstring) and the integrators' cost rows 1/Xi."""
    n, n_c = p.B.shape
    n_i = Ci.shape[0]
    A = np.block([[p.A, np.zeros((n, n_i))], [Ci, np.zeros((n_i, n_i))]])
    B = np.vstack([p.B, np.zeros((n_i, n_c))])
    Q = np.zeros((n + n_i, n + n_i))
    Q[:n, :n] = p.Q
    Q[n:, n:] = np.eye(n_i) / allowance**2
    N = np.vstack([p.N, np.zeros((n_i, n_c))])
    aug = LqrProblem(A=A, B=B, Q=Q, R=p.R, N=N, cost_outputs=p.cost_outputs,
                     cost_weights=p.cost_weights, thrust_weights=p.thrust_weights)
    return aug, np.eye(n_i) / allowance


def design_integral_lqr(lm, weights: ControlWeights | dict | None = None,
                        integral: IntegralAction | None = None, *,
                        max_thrust: float | None = None, rolloff: float | None = None) -> LqrDesign:
    """LQR with integrators of ``integral.outputs`` (module docstring); with ``rolloff``
    [rad/s] designed with the thrusters' filter of that corner (:mod:`tetherdyn.control.rolloff`).

    Returns an :class:`LqrDesign` whose ``K`` is the state part of the augmented gain,
    ``integral`` the :class:`IntegralGains`, ``poles`` the augmented closed loop's and ``S``
    the state block of the augmented Riccati solution. Raises :class:`ScenarioError` naming
    the outputs when the rank condition of integral action fails.
    """
    integral = integral or IntegralAction()
    w = resolve_weights(weights)
    p = lqr_problem(lm, w, max_thrust)
    outputs = list(integral.outputs)
    Ci = integrator_rows(lm, outputs)
    why = rank_problem(p.A, p.B * (max_thrust or 1.0), Ci, outputs)
    if why:
        raise ScenarioError(f"control.integral.outputs = {outputs} cannot be used", [why])
    aug, rows = augmented_problem(p, Ci, integral.allowance)
    n = p.A.shape[0]
    cz, _ = cost_matrices(lm, p.cost_outputs)
    seen = np.zeros((cz.shape[0] + len(outputs), n + len(outputs)))
    seen[: cz.shape[0], :n] = np.sqrt(p.cost_weights)[:, None] * cz
    seen[cz.shape[0]:, n:] = rows
    names = list(lm.input_names[: lm.n_control])
    K, S, poles, open_poles, solver, residual, filt = designed_gain(aug, w.effort, names, seen, rolloff)
    gains = IntegralGains(Ki=K[:, n:], Ci=Ci, outputs=outputs, station=np.array(integral.station, float),
                          allowance=integral.allowance, anti_windup=integral.anti_windup,
                          tracking_time=integral.tracking_time)
    return LqrDesign(
        K=K[:, :n], S=S[:n, :n], poles=poles, open_loop_poles=open_poles,
        state_names=list(lm.state_names), control_names=names, x0=np.asarray(lm.x0, float).copy(),
        u0=steady_thrust(lm), cost_outputs=p.cost_outputs, cost_weights=p.cost_weights,
        thrust_weights=p.thrust_weights, weights=asdict_weights(w, max_thrust),
        scenario_name=getattr(lm, "scenario_name", ""), solver=solver,
        info={"riccati_residual": residual}, integral=gains, rolloff=filt)


def augmented_sampled(Phi: np.ndarray, Gamma: np.ndarray, Ci: np.ndarray, dt: float
                      ) -> tuple[np.ndarray, np.ndarray]:
    """The sampled plant with the integrators as implemented, xi_{k+1} = xi_k + dt C_i x_k:
    Phi_a = [[Phi, 0], [dt C_i, I]], Gamma_a = [Gamma; 0]."""
    n, n_i = Phi.shape[0], Ci.shape[0]
    Pa = np.block([[Phi, np.zeros((n, n_i))], [dt * Ci, np.eye(n_i)]])
    return Pa, np.vstack([Gamma, np.zeros((n_i, Gamma.shape[1]))])


@dataclass
class Integrators:
    """The integrator states of a running controller and their anti-windup.

    ``Ci`` acts on the controller's state deviation (the model's order, then the DP
    reference's); :meth:`feedback` is the command's part -K_i xi [N for the thrust input,
    m/s^2 for the motion input], :meth:`update` advances xi over one interval ``dt`` [s]."""

    gains: IntegralGains
    Ci: np.ndarray  # (n_integrators, n_controller_state)
    dt: float
    xi: np.ndarray = field(init=False)

    def __post_init__(self):
        self.xi = np.zeros(self.Ci.shape[0])
        self._back = np.linalg.pinv(self.gains.Ki)

    def feedback(self) -> np.ndarray:
        return -self.gains.Ki @ self.xi

    def update(self, dx: np.ndarray, commanded: np.ndarray, applied: np.ndarray) -> None:
        """xi += dt C_i dx, with the anti-windup of the design (module docstring);
        ``commanded``/``applied`` are the command's deviations (thrust [N] or reference
        acceleration [m/s^2]) before and after the limits."""
        cut = commanded - applied
        if self.gains.anti_windup == "conditional" and np.any(cut != 0.0):
            return
        self.xi += self.dt * (self.Ci @ dx)
        if self.gains.anti_windup == "back-calculation":
            self.xi += (self.dt / self.gains.tracking_time) * (self._back @ cut)


def controller_integrators(gains: IntegralGains | None, index: np.ndarray, state_names: list[str],
                           x0: np.ndarray, interval: float) -> tuple[Integrators | None, np.ndarray]:
    """(Integrators, set point) of a running controller, for either ship input.

    The controller's state is named ``state_names`` (the nonlinear model's, then the DP
    reference's for the motion input); ``index`` maps the design's state i onto it, ``x0``
    [controller state] is the steady set point. Returns the integrators with C_i in the
    controller's order and x0 moved to the commanded station (:func:`translated_state`),
    or (None, x0) without ``gains``."""
    if gains is None:
        return None, x0
    Ci = np.zeros((gains.Ci.shape[0], len(state_names)))
    Ci[:, index] = gains.Ci
    return Integrators(gains, Ci, interval), translated_state(x0, state_names, gains.station)


def translated_state(x0: np.ndarray, state_names: list[str], station) -> np.ndarray:
    """x0 with every node moved horizontally by ``station`` = (dx, dy) [m]: positions
    ``nodeK.x`` / ``nodeK.y`` (and the DP reference's ``ship_ref.x`` / ``ship_ref.y``)
    shifted, velocities unchanged."""
    out = np.array(x0, float)
    for i, name in enumerate(state_names):
        axis = name.rsplit(".", 1)[-1]
        if axis in ("x", "y"):
            out[i] += station["xy".index(axis)]
    return out


def sampled_law(command, gains: IntegralGains | None, interval: float, rolloff=None):
    """The law dx -> u [N] of a sampled linear loop: u = command(dx, integrators), the
    integrators (None without ``gains``) advanced after each step, through the thrusters'
    filter of ``rolloff`` (RolloffGains of :mod:`tetherdyn.control.rolloff`, or None); no limits."""
    ints = Integrators(gains, gains.Ci, interval) if gains is not None else None
    filt = Rolloff(rolloff, interval) if rolloff is not None else None

    def law(dx: np.ndarray) -> np.ndarray:
        u = command(dx, ints)
        if filt is not None:
            u = filt.filtered(u)
            filt.applied(u)
        if ints is not None:
            ints.update(dx, u, u)
        return u

    return law
