"""Exceptions that tetherdyn raises on purpose: one hierarchy under :class:`TetherdynError`.

The CLI maps them to exit codes by class in one place (``tetherdyn.cli.EXIT_CODES``)::

    TetherdynError
    +-- ScenarioError          bad input: scenario file, override, option, a file it names,
    |   |                      an output path (exit 2)
    |   +-- LinearisationError a linearisation the model does not allow (exit 2)
    |   +-- DesignError        a control design that cannot be made: not stabilisable, a
    |                          Riccati solution that is not usable (exit 2)
    +-- IntegrationError       a computation failed: the time integration (exit 1)
        +-- SteadyStateError   no steady state: the Newton solve, the length search or what
                               needs a steady state to start from (exit 1)

Subclasses keep the exit code of their parent, so ``except ScenarioError`` and
``except IntegrationError`` catch them too.

Anything else escaping a command is a bug in tetherdyn: the CLI reports it as an internal
error (exit code 3).
"""
from __future__ import annotations

from typing import Any, Optional, Sequence


class TetherdynError(Exception):
    """Base class of all tetherdyn errors."""


class ScenarioError(TetherdynError):
    """A scenario could not be read or validated.

    ``problems`` holds one line per problem, each naming the dotted key, the offending value
    and what is allowed (e.g. ``tether.elements = 0: must be >= 1``). ``str(err)`` is the
    ``headline`` followed by the problems, one per line.
    """

    def __init__(self, headline: str, problems: Optional[Sequence[str]] = None):
        self.headline = headline
        self.problems: list[str] = list(problems or [])
        super().__init__(self._compose())

    def _compose(self) -> str:
        if not self.problems:
            return self.headline
        return "\n".join([self.headline, *(f"  - {p}" for p in self.problems)])

    def __str__(self) -> str:  # keep the message in step with .problems
        return self._compose()


class IntegrationError(TetherdynError):
    """The time integration failed.

    Attributes
    ----------
    time : float or None
        Simulated time [s] at which it failed.
    node : int or None
        Node index (0 = base, N = top) where the trouble showed, if known.
    quantity : str or None
        What went wrong there, e.g. ``"tension is NaN"`` or ``"step size below 1e-12 s"``.
    partial : object or None
        Whatever was computed up to the failure (for ``simulate``: a result object of the
        same kind as a successful run's), or None.
    """

    def __init__(
        self,
        message: str,
        *,
        time: Optional[float] = None,
        node: Optional[int] = None,
        quantity: Optional[str] = None,
        partial: Any = None,
    ):
        self.message = message
        self.time = time
        self.node = node
        self.quantity = quantity
        self.partial = partial
        super().__init__(message)

    def __str__(self) -> str:
        where = []
        if self.time is not None:
            where.append(f"at t = {self.time:.6g} s")
        if self.node is not None:
            where.append(f"at node {self.node}")
        head = "integration failed" + (" " + ", ".join(where) if where else "")
        if self.quantity:
            head += f" ({self.quantity})"
        return f"{head}: {self.message}" if self.message else head


class SteadyStateError(IntegrationError):
    """No steady state: a steady solve did not converge, or a search over steady states
    (a length for a target altitude) found none; ``message`` says why and what was tried.
    Everything that needs a steady state (a run that starts from one, linearisation,
    a controller, a study case) raises this one type."""

    def __init__(self, message: str, *, time: Optional[float] = None, partial: Any = None):
        super().__init__(message, time=time, quantity="steady state", partial=partial)

    def __str__(self) -> str:
        return self.message


class LinearisationError(ScenarioError):
    """A linearisation the model does not allow (e.g. the closed form of a tether model
    that has none)."""


class DesignError(ScenarioError):
    """A control design that cannot be made for this plant and these weights."""
