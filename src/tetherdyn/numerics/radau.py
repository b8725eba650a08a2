"""The native Radau IIA integrator of the extensible model: its named records and the
Python handle :class:`Radau` that owns their arrays (the compiled step loop is
:mod:`tetherdyn.numerics.radau_kernels`; the method, its references and the banded linear
algebra are described there and in docs/performance.md)."""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from tetherdyn.errors import ScenarioError
from tetherdyn.model.extensible import evaluate
from tetherdyn.numerics import radau_kernels as K
from tetherdyn.numerics.banded import band_half_width
from tetherdyn.numerics.jacobian import (
    JacobianWork,
    acceleration_jacobian_analytic,
    analytic_jacobian_work,
)
from tetherdyn.numerics.samples import Recording

# Work between returns to Python (progress, checkpoints, Ctrl-C), in right-hand-side
# evaluations (a recorded sample counts as one): NATIVE_CHUNK_WORK / n_dof within
# [NATIVE_CHUNK_MIN, NATIVE_CHUNK], so that a chunk takes ~0.1 s whatever the model's size or
# the number of samples in a step (an evaluation costs ~0.1 us per degree of freedom, a return
# ~30 us: the chunking costs < 0.1 %; 8000 evaluations are the ~400 steps of 0.1.0's chunk).
NATIVE_CHUNK = 8000
NATIVE_CHUNK_MIN = 50
NATIVE_CHUNK_WORK = 1_000_000


class RadauParams(NamedTuple):
    """Constants of one run."""

    dof: np.ndarray  # (N+1, 3) int64 index of each node coordinate in q, -1 if driven
    reach: int  # nodes i and j couple when |i - j| <= reach
    kb: int  # band half-width of the Jacobian blocks
    l0: np.ndarray  # (N,) unstretched element lengths [m] (the strain check)
    rtol: float  # relative tolerance
    atol: np.ndarray  # (2 n,) absolute tolerances of [q, q'] [m, m/s]
    tol: float  # Newton convergence tolerance (RADAU5's FNEWT rule)
    max_ratio: float  # a step that stretches an element beyond max_ratio x l0 fails ...
    min_ratio: float  # ... and one that shrinks it below min_ratio x l0
    jac_rate: float  # Newton contraction above which the Jacobian is renewed
    theta_grow: float  # Newton contraction the step is grown to at most
    keep_low: float  # keep h (and the LU) when the proposed change is within [this, 1.2]


class RadauState(NamedTuple):
    """What carries the integrator from one step to the next (a checkpoint holds these; the
    LU is refactored from the Jacobian on resume: same inputs, same factors)."""

    sf: np.ndarray  # (N_SF,) float state, indices SF_* of radau_kernels
    si: np.ndarray  # (N_SI,) int64 state and counters, indices SI_*
    y: np.ndarray  # (2 n,) state at sf[SF_T]
    f: np.ndarray  # (2 n,) dy/dt there
    y_old: np.ndarray  # (2 n,) state at the start of the last step
    Q: np.ndarray  # (2 n, 3) dense-output coefficients of the last step
    jac_q: np.ndarray  # (n, 2 kb + 1) band of d(acceleration)/dq [1/s^2]
    jac_v: np.ndarray  # (n, 2 kb + 1) band of d(acceleration)/dq' [1/s]


class RadauWork(NamedTuple):
    """Scratch of the step loop (no allocation inside it)."""

    y_new: np.ndarray  # (2 n,) candidate state; the state at a failure
    Z0: np.ndarray  # (3, 2 n) extrapolated stage increments
    Z: np.ndarray  # (3, 2 n) stage increments
    W: np.ndarray  # (3, 2 n) transformed stage increments
    F: np.ndarray  # (3, 2 n) stage derivatives
    dW: np.ndarray  # (3, 2 n) Newton corrections
    scale: np.ndarray  # (2 n,) error weights
    err: np.ndarray  # (2 n,) error estimate
    ytmp: np.ndarray  # (2 n,)
    ftmp: np.ndarray  # (2 n,)
    breal: np.ndarray  # (2 n,) right-hand side of the real system
    bcplx: np.ndarray  # (2 n,) complex right-hand side
    outr: np.ndarray  # (2 n,) solution of the real system
    outc: np.ndarray  # (2 n,) complex solution
    x1r: np.ndarray  # (n,) reduced real unknowns
    x1c: np.ndarray  # (n,) reduced complex unknowns
    lur: np.ndarray  # (n, 3 kb + 1) banded LU of the real shifted matrix
    pivr: np.ndarray  # (n,) int64 its pivots
    luc: np.ndarray  # (n, 3 kb + 1) complex banded LU
    pivc: np.ndarray  # (n,) int64
    jac: JacobianWork  # the analytic Jacobian's work arrays


class Radau:
    """The native Radau IIA on ``model`` (a plain
    :class:`~tetherdyn.model.extensible.TetherModel`): owns the records, starts, restarts,
    advances by chunks of work, saves and loads its state.

    ``max_ratio`` / ``min_ratio``: element length limits, as fractions of l0, past which a
    step fails (torn, collapsed). ``max_step`` [s] may be changed between calls."""

    def __init__(self, model, rtol: float, atol: np.ndarray, max_step: float,
                 max_ratio: float, min_ratio: float):
        self.model = model
        self.args = model.kernel_args()
        n = model.n_dof
        m = 2 * n
        reach = model.coupling_reach()
        kb = band_half_width(model.dof, reach)
        self.max_step = float(max_step)
        self.chunk = int(min(NATIVE_CHUNK, max(NATIVE_CHUNK_MIN, NATIVE_CHUNK_WORK // n)))
        self.params = RadauParams(
            dof=model.dof, reach=reach, kb=kb, l0=np.ascontiguousarray(model.l0, dtype=float),
            rtol=float(rtol), atol=np.ascontiguousarray(atol, dtype=float),
            tol=max(10.0 * np.finfo(float).eps / rtol, min(0.03, rtol ** 0.5)),
            max_ratio=float(max_ratio), min_ratio=float(min_ratio), jac_rate=K.JACOBIAN_RATE,
            theta_grow=K.THETA_GROW, keep_low=K.KEEP_STEP_LOW)
        jac = analytic_jacobian_work(model.n_nodes, n, reach, kb)
        sf = np.zeros(K.N_SF)
        sf[K.SF_FACCON] = 1.0
        sf[K.SF_H_LU] = np.nan
        self.state = RadauState(sf=sf, si=np.zeros(K.N_SI, dtype=np.int64), y=np.zeros(m),
                                f=np.zeros(m), y_old=np.zeros(m), Q=np.zeros((m, 3)),
                                jac_q=jac.jac_q, jac_v=jac.jac_v)
        stages = [np.zeros((3, m)) for _ in range(5)]
        vectors = [np.zeros(m) for _ in range(6)]
        self.work = RadauWork(
            y_new=np.zeros(m), Z0=stages[0], Z=stages[1], W=stages[2], F=stages[3], dW=stages[4],
            scale=vectors[0], err=vectors[1], ytmp=vectors[2], ftmp=vectors[3], breal=vectors[4],
            bcplx=np.zeros(m, dtype=complex), outr=vectors[5], outc=np.zeros(m, dtype=complex),
            x1r=np.zeros(n), x1c=np.zeros(n, dtype=complex), lur=np.zeros((n, 3 * kb + 1)),
            pivr=np.zeros(n, dtype=np.int64), luc=np.zeros((n, 3 * kb + 1), dtype=complex),
            pivc=np.zeros(n, dtype=np.int64), jac=jac)

    @property
    def t(self) -> float:
        return float(self.state.sf[K.SF_T])

    @property
    def y(self) -> np.ndarray:
        return self.state.y

    @property
    def sf(self) -> np.ndarray:
        return self.state.sf

    @property
    def si(self) -> np.ndarray:
        return self.state.si

    def counter(self, index: int) -> int:
        """One of the integer counters ``si[SI_*]``."""
        return int(self.state.si[index])

    def _jacobian(self, t: float) -> None:
        st, p = self.state, self.params
        st.si[K.SI_NFEV] += acceleration_jacobian_analytic(t, st.y, self.args, p.dof, p.reach,
                                                           p.kb, self.work.jac)
        st.si[K.SI_NJEV] += 1
        st.si[K.SI_JAC_CURRENT] = 1
        st.si[K.SI_LU_VALID] = 0

    def _fresh_derivative(self) -> None:
        st = self.state
        evaluate(self.t, st.y, self.args, st.f)
        st.si[K.SI_NFEV] += 1
        st.si[K.SI_HAVE_DENSE] = 0
        st.si[K.SI_FIRST] = 1

    def start(self, t0: float, y0: np.ndarray, t_bound: float) -> None:
        """State y0 at t0; first step from SciPy's rule, Jacobian at the start."""
        st = self.state
        st.y[:] = y0
        st.sf[K.SF_T] = t0
        st.sf[K.SF_T_OLD] = t0
        self._fresh_derivative()
        self._jacobian(t0)
        st.sf[K.SF_H] = K.initial_step(t0, t_bound, self.max_step, self.args, self.params, st,
                                       self.work)

    def restart(self) -> None:
        """After a jump of the right-hand side at the current time (a control update, a
        gust edge): fresh f, no extrapolation from the previous step, careful first step."""
        self._fresh_derivative()

    def state_arrays(self) -> dict[str, np.ndarray]:
        """Copies of the :class:`RadauState` arrays, by field name."""
        return {name: value.copy() for name, value in self.state._asdict().items()}

    def load_state(self, arrays: dict[str, np.ndarray]) -> None:
        """Continue from :meth:`state_arrays` of an integrator of the same model."""
        for name, target in self.state._asdict().items():
            if arrays[name].shape != target.shape:
                raise ScenarioError(f"checkpoint array {name!r} has shape {arrays[name].shape}, "
                                    f"the model needs {target.shape}")
            target[...] = arrays[name]
        self.state.si[K.SI_LU_VALID] = 0

    def advance(self, t_stop: float, max_work: int, rec: Recording) -> int:
        """:func:`tetherdyn.numerics.radau_kernels.advance` towards ``t_stop`` for about
        ``max_work`` evaluations, recording the samples passed into ``rec``."""
        return K.advance(self.args, self.params, self.state, self.work, rec, self.max_step,
                         float(t_stop), int(max_work))
