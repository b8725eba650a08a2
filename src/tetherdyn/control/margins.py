"""Stability margins of a state-feedback loop broken at the plant input (docs/control.md).

Loop at input channel i, the other channels closed: with the law u = -K x, cut the
loop at u_i; the return ratio is

    L_i(s) = K_i (s I - A + B_o K_o)^-1 B_i        (o: the other control channels),

closed by negative feedback (1 + L_i). Classical margins come from its Nyquist curve:
the gain margins are the factors k < 1 and k > 1 nearest to 1 for which k L_i passes
through -1 (at the phase crossovers, where L_i is real and negative); the phase margin
is the smallest phase shift, lag or lead, that puts L_i on -1 at a gain crossover
(|L_i| = 1). Disk margins (balanced, skew 0; Seiler, Packard & Gahinet 2020, "An
introduction to disk margins", IEEE Control Systems 40(5)) are computed as python-control
defines them (:func:`disk_margin`) for each L_i and, for simultaneous independent
perturbations of all channels, for the MIMO loop L(s) = K (sI - A)^-1 B.

Units: gain margins are ratios (dB only in reports), phases are radians here and
degrees only in reports, frequencies rad/s.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

DEFAULT_OMEGA = np.logspace(-6.0, 3.0, 2701)  # rad/s


@dataclass(frozen=True)
class Margins:
    """Margins of one SISO loop (ratios, radians, rad/s)."""

    gain_margin_lower: float  # largest k < 1 at which k L hits -1 (0: none)
    gain_margin_upper: float  # smallest k > 1 at which k L hits -1 (inf: none)
    phase_margin: float  # rad, smallest |phase shift| putting L on -1 (inf: |L| never 1)
    gain_crossover: float  # rad/s, where the phase margin is attained (nan: none)
    disk_margin: float  # alpha of the balanced disk (inf: no finite disk)

    @property
    def disk_gain_range(self) -> tuple[float, float]:
        """Gain interval [ratio] guaranteed by the balanced disk margin alpha."""
        return disk_gain_range(self.disk_margin)

    @property
    def disk_phase_margin(self) -> float:
        """Phase margin [rad] guaranteed by the balanced disk margin alpha."""
        return disk_phase_margin(self.disk_margin)

    def report(self) -> dict:
        """Values for tables: ratios, dB and degrees."""
        lo, hi = self.disk_gain_range
        return {"gain_margin_lower": self.gain_margin_lower,
                "gain_margin_lower_dB": to_db(self.gain_margin_lower),
                "gain_margin_upper": self.gain_margin_upper,
                "gain_margin_upper_dB": to_db(self.gain_margin_upper),
                "phase_margin_deg": math.degrees(self.phase_margin),
                "gain_crossover_rad_s": self.gain_crossover,
                "disk_margin": self.disk_margin,
                "disk_gain_lower": lo, "disk_gain_upper": hi,
                "disk_phase_margin_deg": math.degrees(self.disk_phase_margin)}


def to_db(ratio: float) -> float:
    """20 log10(ratio) [dB]; -inf for 0, inf for inf."""
    if ratio <= 0.0:
        return -math.inf
    return 20.0 * math.log10(ratio) if math.isfinite(ratio) else math.inf


def disk_gain_range(alpha: float) -> tuple[float, float]:
    """Gain interval of the balanced disk: [(1 - a/2)/(1 + a/2), (1 + a/2)/(1 - a/2)]."""
    if alpha >= 2.0:
        return 0.0, math.inf
    return (1.0 - alpha / 2.0) / (1.0 + alpha / 2.0), (1.0 + alpha / 2.0) / (1.0 - alpha / 2.0)


def disk_phase_margin(alpha: float) -> float:
    """Phase margin [rad] of the balanced disk: 2 atan(alpha / 2)."""
    return 2.0 * math.atan(alpha / 2.0) if math.isfinite(alpha) else math.pi


EIGEN_CONDITION_LIMIT = 1e8  # above it the modal form loses digits: solve per frequency


def frequency_response(sys, omega: np.ndarray) -> np.ndarray:
    """Complex response of a python-control LTI system, shape (n_omega, outputs, inputs).

    A state-space system is evaluated in its modal form, A = V diag(lambda) V^-1:
    G(z) = (C V) diag(1 / (z - lambda)) (V^-1 B) + D with z = j omega (continuous) or
    exp(j omega dt) (sampled), O(n) per frequency after one eigen-decomposition instead of
    a linear solve of size n at each frequency. When V is ill-conditioned (near-defective
    A) each frequency is solved directly instead."""
    import control  # noqa: PLC0415

    omega = np.asarray(omega, float)
    if not isinstance(sys, control.StateSpace):
        resp = sys.frequency_response(omega)
        return np.asarray(resp.complex).reshape(sys.noutputs, sys.ninputs, -1).transpose(2, 0, 1)
    A, B, C, D = (np.asarray(m, float) for m in (sys.A, sys.B, sys.C, sys.D))
    z = np.exp(1j * omega * sys.dt) if sys.isdtime(strict=True) else 1j * omega
    out = np.empty((omega.size, C.shape[0], B.shape[1]), dtype=complex)
    out[:] = D
    if A.shape[0] == 0:
        return out
    lam, V = np.linalg.eig(A)
    if np.linalg.cond(V) < EIGEN_CONDITION_LIMIT:
        CV, VB = C @ V, np.linalg.solve(V, B)
        for k in range(omega.size):
            out[k] += (CV / (z[k] - lam)) @ VB
        return out
    eye = np.eye(A.shape[0])
    for k in range(omega.size):
        out[k] += C @ np.linalg.solve(z[k] * eye - A, B)
    return out


def disk_margin(L, omega: np.ndarray = DEFAULT_OMEGA) -> float:
    """Balanced disk margin alpha (skew 0) of the square loop L (python-control LTI,
    negative feedback) over the grid ``omega`` [rad/s]: min over omega of
    1 / mu(S(j omega) - I/2), S = (I + L)^-1, with mu the structured singular value for
    independent complex perturbations of each loop (SLICOT AB13MD upper bound; |.| for
    one loop) — the definition python-control's ``disk_margins`` uses (Seiler et al. 2020),
    on the fast :func:`frequency_response`."""
    g = frequency_response(L, omega)
    m = g.shape[1]
    if g.shape[2] != m:
        raise ValueError(f"disk margin of a {m} x {g.shape[2]} loop: the loop must be square")
    eye = np.eye(m)
    best = math.inf
    if m > 1:
        from slycot import ab13md  # noqa: PLC0415 (python-control's MIMO disk margins need it too)

        blocks, kinds = np.ones(m, dtype=int), np.full(m, 2, dtype=int)
    for k in range(g.shape[0]):
        st = np.linalg.inv(eye + g[k]) - 0.5 * eye
        mu = abs(st[0, 0]) if m == 1 else ab13md(st, blocks, kinds)[0]
        best = min(best, 1.0 / mu if mu > 0.0 else math.inf)
    return float(best)


def siso_margins(L, omega: np.ndarray = DEFAULT_OMEGA) -> Margins:
    """Classical and disk margins of the SISO loop L (python-control LTI, negative feedback).

    Crossings are bracketed on the grid ``omega`` [rad/s] and refined by Brent's method
    on the exact response, so their accuracy does not depend on the grid spacing.
    """
    def value(w: float) -> complex:
        return complex(np.asarray(L(1j * w)).reshape(-1)[0])

    g = frequency_response(L, omega)[:, 0, 0]
    lower, upper = 0.0, math.inf
    # phase crossovers: Im L changes sign where Re L < 0
    for k in np.nonzero(np.sign(g.imag[:-1]) * np.sign(g.imag[1:]) < 0)[0]:
        w = brentq(lambda x: value(x).imag, omega[k], omega[k + 1], xtol=1e-14 * omega[k + 1])
        re = value(w).real
        if re < 0.0:
            ratio = -1.0 / re
            if ratio > 1.0:
                upper = min(upper, ratio)
            elif ratio < 1.0:
                lower = max(lower, ratio)
    phase, crossover = math.inf, math.nan
    mag = np.abs(g)
    for k in np.nonzero((mag[:-1] - 1.0) * (mag[1:] - 1.0) < 0)[0]:
        w = brentq(lambda x: abs(value(x)) - 1.0, omega[k], omega[k + 1], xtol=1e-14 * omega[k + 1])
        pm = math.pi - abs(np.angle(value(w)))
        if pm < phase:
            phase, crossover = pm, w
    return Margins(lower, upper, phase, crossover, disk_margin(L, omega))


def input_loop(A: np.ndarray, B: np.ndarray, K: np.ndarray, channel: int):
    """L_i(s) = K_i (sI - A + B_o K_o)^-1 B_i as a python-control StateSpace."""
    import control  # noqa: PLC0415

    others = [j for j in range(B.shape[1]) if j != channel]
    Ao = A - B[:, others] @ K[others] if others else A
    return control.ss(Ao, B[:, [channel]], K[[channel]], np.zeros((1, 1)))


def loop_at_input_margins(A: np.ndarray, B: np.ndarray, K: np.ndarray,
                          omega: np.ndarray = DEFAULT_OMEGA) -> list[Margins]:
    """Margins of each control channel with the loop broken at that input only.

    ``B`` holds only the control columns (n_state, n_control), ``K`` (n_control, n_state).
    """
    return [siso_margins(input_loop(A, B, K, i), omega) for i in range(B.shape[1])]


def multiloop_disk_margin(A: np.ndarray, B: np.ndarray, K: np.ndarray,
                          omega: np.ndarray = DEFAULT_OMEGA) -> float:
    """Balanced disk margin alpha for independent simultaneous perturbations of all inputs."""
    import control  # noqa: PLC0415

    return disk_margin(control.ss(A, B, K, np.zeros((K.shape[0], B.shape[1]))), omega)


def design_margins(lm, design, omega: np.ndarray = DEFAULT_OMEGA) -> dict:
    """Report of the design's loop-at-input margins per thrust channel and the MIMO disk margin;
    with a roll-off the loop is broken at the physical thrust, the thrusters' filter inside it
    (:func:`tetherdyn.control.rolloff.broken_at_thrust`)."""
    from tetherdyn.control.rolloff import broken_at_thrust  # noqa: PLC0415

    A = np.asarray(lm.A, float)
    B = np.asarray(lm.B, float)[:, : lm.n_control]
    K = design.K
    if design.rolloff is not None:
        A, B, K = broken_at_thrust(A, B, K, design.rolloff)
    per = loop_at_input_margins(A, B, K, omega)
    out = {name: m.report() for name, m in zip(design.control_names, per)}
    alpha = multiloop_disk_margin(A, B, K, omega) if B.shape[1] > 1 else per[0].disk_margin
    lo, hi = disk_gain_range(alpha)
    out["simultaneous"] = {"disk_margin": alpha, "disk_gain_lower": lo, "disk_gain_upper": hi,
                           "disk_phase_margin_deg": math.degrees(disk_phase_margin(alpha))}
    return out
