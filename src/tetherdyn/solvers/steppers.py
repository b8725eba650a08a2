"""The steppers behind :func:`tetherdyn.solvers.driver.drive`: the native Radau IIA
(:class:`NativeStepper`) and SciPy's solvers (:class:`ScipyStepper`), one small interface
(:class:`Stepper`).

Both check every accepted step (finite state and derivative, no element stretched past
``1 + MAX_STRAIN`` or shrunk below ``MIN_LENGTH_FRACTION`` of its length) and record the
samples passed into the run's :class:`~tetherdyn.numerics.samples.Recording`.
"""
from __future__ import annotations

from typing import Protocol

import numpy as np
from scipy import integrate

from tetherdyn.errors import ScenarioError
from tetherdyn.model.extensible import TetherModel
from tetherdyn.numerics import radau_kernels as K
from tetherdyn.numerics.radau import Radau
from tetherdyn.numerics.samples import Recording, record_model, record_sample
from tetherdyn.scenarios.schema.simulation import Solver
from tetherdyn.solvers.segments import max_step, segment_max_step

SOLVER_CLASSES = {
    Solver.bdf: integrate.BDF,
    Solver.radau: integrate.Radau,
    Solver.lsoda: integrate.LSODA,
    Solver.rk45: integrate.RK45,
    Solver.dop853: integrate.DOP853,
}
MAX_STRAIN = 0.5  # an element stretched by more than this has blown up
MIN_LENGTH_FRACTION = 1e-3  # an element shorter than this fraction of l has collapsed
DONE, MORE = K.NATIVE_DONE, K.NATIVE_CHUNK_END  # advance(): segment end reached / not yet
FAILED = -1  # advance() of ScipyStepper: see failure()


class Stepper(Protocol):
    """What the driver needs of an integrator. ``advance`` returns DONE, MORE or a negative
    failure code; samples recorded so far: ``rec[:samples]``."""

    rec: Recording
    resumable: bool  # True: also checkpoint_state() -> dict and resume(dataset, state),
    #                  continued bit for bit

    @property
    def t(self) -> float: ...

    @property
    def y(self) -> np.ndarray: ...

    @property
    def samples(self) -> int: ...

    def record_start(self, y0: np.ndarray) -> None:
        """Record sample 0 (t = 0)."""

    def start(self, t0: float, y0: np.ndarray, t_bound: float) -> None:
        """Begin at (t0, y0) on the segment ending at t_bound."""

    def restart(self, t_bound: float) -> None:
        """Continue from (t, y) after a jump of the right-hand side, up to t_bound."""

    def advance(self, t_start: float, t_stop: float) -> int:
        """Some steps in the segment [t_start, t_stop], landing on t_stop exactly."""

    def failure(self, status: int) -> tuple[tuple, np.ndarray]:
        """((t, node, quantity, message), state) of a negative ``advance`` code."""

    def counts(self) -> dict:
        """steps, nfev, njev, nlu and any counters of the stepper's own."""


def _non_finite(model: TetherModel, t: float, y: np.ndarray) -> tuple[int, str] | None:
    """Node and quantity of the first non-finite entry of the ship's thrust, of the state y
    or of its derivative dy/dt at t; None when all are finite."""
    if not np.all(np.isfinite(model.thrust)):
        return 0, f"control thrust {model.thrust.tolist()} N on the ship (node 0) is not finite"
    values, what = y, "state"
    if np.all(np.isfinite(y)):
        with np.errstate(all="ignore"):
            values, what = model.rhs(t, y), "derivative"
    bad = np.flatnonzero(~np.isfinite(values))
    if not bad.size:
        return None
    name = model.state_names()[bad[0]]
    node = int(name.split(".")[0][4:])
    if what == "state":
        quantity = "velocity" if ".v" in name else "position"
        return node, f"{quantity} {name} = {values[bad[0]]} is not finite"
    return node, f"acceleration d({name})/dt = {values[bad[0]]} is not finite"


def _locate_failure(model: TetherModel, t: float, y: np.ndarray) -> tuple[int | None, str]:
    """Node and quantity of the first non-finite entry of y (or of dy/dt), or of the most
    strained element."""
    where = _non_finite(model, t, y)
    if where is not None:
        return where
    strain = model.work.length / model.l0 - 1.0
    j = int(np.argmax(np.abs(strain)))
    return j + 1, f"element {j + 1} strain {strain[j]:.3g}"


def start_failure(model: TetherModel, t: float, y: np.ndarray, what: str):
    """(t, node, quantity, message) if the state y the integrator is to start from at t
    (``what``: the initial state, a restart after a control update) or its derivative is
    not finite, else None: such a start would give a NaN first step."""
    where = _non_finite(model, t, y)
    if where is None:
        return None
    node, quantity = where
    return (t, node, quantity,
            f"{what} is not finite or gives a non-finite derivative (check the scenario's "
            "wind, gravity, initial file and control gain for values out of physical range)")


def _state_ok(model: TetherModel, t: float, y: np.ndarray) -> str | None:
    if not np.all(np.isfinite(y)):
        return "non-finite state"
    model.nodes(t, y)
    ratio = model.work.length / model.l0
    if np.any(ratio > 1.0 + MAX_STRAIN):
        return f"element strain above {MAX_STRAIN}"
    if np.any(ratio < MIN_LENGTH_FRACTION):
        return "element collapsed to less than 1e-3 of its length"
    return None


_NATIVE_FAILURES = {
    K.NATIVE_NOT_FINITE: "non-finite state",
    K.NATIVE_STRAIN: f"element strain above {MAX_STRAIN}",
    K.NATIVE_COLLAPSE: "element collapsed to less than 1e-3 of its length",
}


def native_supported(model) -> bool:
    """The native integrator runs the extensible model's own kernel; subclasses with a
    right-hand side of their own (the inextensible chain) use SciPy's solvers."""
    return type(model) is TetherModel and model.n_dof > 0


class NativeStepper:
    """The native Radau IIA (:class:`tetherdyn.numerics.radau.Radau`): compiled steps and
    sampling, Python entered every ``radau.chunk`` evaluations; the step limit of each
    segment from :func:`~tetherdyn.solvers.segments.segment_max_step`; resumable."""

    resumable = True

    def __init__(self, model: TetherModel, rtol: float, atol: np.ndarray, rec: Recording):
        self.model, self.rec = model, rec
        self.radau = Radau(model, rtol, atol, np.inf, 1.0 + MAX_STRAIN, MIN_LENGTH_FRACTION)

    @property
    def t(self) -> float:
        return self.radau.t

    @property
    def y(self) -> np.ndarray:
        return self.radau.y

    @property
    def samples(self) -> int:
        return self.radau.counter(K.SI_SAMPLE)

    def record_start(self, y0: np.ndarray) -> None:
        record_sample(0.0, y0, self.radau.args, np.empty_like(y0), self.rec, 0)
        self.radau.si[K.SI_SAMPLE] = 1

    def start(self, t0: float, y0: np.ndarray, t_bound: float) -> None:
        self.radau.max_step = segment_max_step(self.model, t0, t_bound)
        self.radau.start(t0, y0, t_bound)

    def restart(self, t_bound: float) -> None:
        self.radau.restart()

    def advance(self, t_start: float, t_stop: float) -> int:
        self.radau.max_step = segment_max_step(self.model, t_start, t_stop)
        return self.radau.advance(t_stop, self.radau.chunk, self.rec)

    def failure(self, status: int) -> tuple[tuple, np.ndarray]:
        y, model = self.radau.work.y_new, self.model
        t_fail = float(self.radau.sf[K.SF_T_FAIL])
        node, quantity = _locate_failure(model, t_fail, y)
        if status == K.NATIVE_STEP_TOO_SMALL:
            return (t_fail, node, "step size",
                    f"the step size fell below the time resolution at t = {t_fail:.6g} s "
                    f"(rtol = {self.radau.params.rtol:g}); the state may be blowing up"), y
        return (t_fail, node, quantity, _NATIVE_FAILURES[status]), y

    def counts(self) -> dict:
        c = self.radau.counter
        return {"steps": c(K.SI_STEPS), "nfev": c(K.SI_NFEV), "njev": c(K.SI_NJEV),
                "nlu": c(K.SI_NLU), "rejected_steps": c(K.SI_REJECTED),
                "newton_failures": c(K.SI_NEWTON_FAILS),
                "jacobian_band_half_width": self.radau.params.kb}

    def checkpoint_state(self) -> dict[str, np.ndarray]:
        """The arrays :meth:`resume` needs beyond the results dataset: the integrator's
        state, the moments and applied thrust of the samples, the thrust applied now."""
        k = self.samples
        return {**self.radau.state_arrays(), "moment": self.rec.moment[:k],
                "thrust_samples": self.rec.thrust[:k], "thrust": self.model.thrust.copy()}

    def resume(self, ds, state: dict[str, np.ndarray]) -> None:
        """Continue from a checkpoint (its dataset and :meth:`checkpoint_state` arrays)."""
        self.radau.load_state(state)
        self.model.thrust[:] = state["thrust"]
        rec = self.rec
        k = ds.sizes["time"]
        if k > rec.time.size or not np.array_equal(ds["time"].values, rec.sample_t[:k]):
            raise ScenarioError("the checkpoint's sample times do not match the scenario's")
        rec.time[:k] = ds["time"].values
        for name in ("position", "velocity", "tension", "base_force", "wind"):
            getattr(rec, name)[:k] = ds[name].values
        rec.moment[:k] = state["moment"]
        rec.thrust[:k] = state["thrust_samples"]


class ScipyStepper:
    """A SciPy solver object stepped by hand, one step per :meth:`advance`, a new one per
    segment; the sparse Jacobian pattern for BDF and Radau; the step limit of the whole run
    (:func:`~tetherdyn.solvers.segments.max_step`). Not resumable."""

    resumable = False

    def __init__(self, model: TetherModel, method: Solver, rtol: float, atol: np.ndarray,
                 rec: Recording):
        self.model, self.rec, self.cls = model, rec, SOLVER_CLASSES[method]
        kwargs = dict(rtol=rtol, atol=atol)
        if method in (Solver.bdf, Solver.radau):
            kwargs["jac_sparsity"] = model.jacobian_sparsity()
        if method is Solver.lsoda:
            kwargs["atol"] = float(np.min(atol))
        kwargs["max_step"] = max_step(model)
        self.kwargs = kwargs
        self.solver = None
        self.k = 0
        self.totals = {"steps": 0, "nfev": 0, "njev": 0, "nlu": 0}
        self._failure = None
        buffer = np.empty(2 * model.n_dof)

        def fun(t, y):
            return model.rhs_into(t, y, buffer).copy()

        self.fun = fun

    @property
    def t(self) -> float:
        return 0.0 if self.solver is None else float(self.solver.t)

    @property
    def y(self) -> np.ndarray:
        return self.solver.y

    @property
    def samples(self) -> int:
        return self.k

    def record_start(self, y0: np.ndarray) -> None:
        record_model(self.model, self.rec, 0.0, y0, 0)
        self.k = 1

    def _add_counts(self) -> None:
        for name in ("nfev", "njev", "nlu"):
            self.totals[name] += int(getattr(self.solver, name, 0))

    def start(self, t0: float, y0: np.ndarray, t_bound: float) -> None:
        self.solver = self.cls(self.fun, t0, y0, t_bound, **self.kwargs)

    def restart(self, t_bound: float) -> None:
        self._add_counts()
        self.start(self.solver.t, self.solver.y, t_bound)

    def advance(self, t_start: float, t_stop: float) -> int:
        solver, model, rec = self.solver, self.model, self.rec
        message = solver.step()
        self.totals["steps"] += 1
        if solver.status == "failed":
            node, _ = _locate_failure(model, solver.t, solver.y)
            self._failure = (solver.t, node, "step size", str(message))
            return FAILED
        problem = _state_ok(model, solver.t, solver.y)
        if problem:
            node, quantity = _locate_failure(model, solver.t, solver.y)
            self._failure = (solver.t, node, quantity, problem)
            return FAILED
        times = rec.sample_t
        if self.k < len(times) and times[self.k] <= solver.t:
            dense = solver.dense_output()
            while self.k < len(times) and times[self.k] <= solver.t:
                record_model(model, rec, times[self.k], dense(times[self.k]), self.k)
                self.k += 1
        return DONE if solver.status == "finished" else MORE

    def failure(self, status: int) -> tuple[tuple, np.ndarray]:
        return self._failure, self.solver.y

    def counts(self) -> dict:
        out = dict(self.totals)
        for name in ("nfev", "njev", "nlu"):
            out[name] += int(getattr(self.solver, name, 0)) if self.solver is not None else 0
        return out
