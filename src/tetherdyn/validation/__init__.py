"""Validation against theory: each case runs the model and compares it with a reference
derived independently (docs/validation.md gives the derivations).

A :class:`ValidationCase` is registered by its family module (``chain``, ``waves``,
``balloon_modes``, ``beams``, ``damping``, ``catenary``, ``linear_vs_nonlinear``) with
:func:`register`. Running it
returns a :class:`CaseResult`: one :class:`Check` row per compared quantity (theory value,
model value, error, tolerance, pass), plus the arrays its plot needs. Tolerances come from
the physics of the comparison (discretisation order and N, neglected terms, noise), never
from the result; each row says where its tolerance comes from.

``run_cases(names=None, plots_dir=None, fast_only=False)`` runs cases and draws their plots.
"""
from __future__ import annotations

import importlib
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterable

FAMILIES = ("chain", "waves", "balloon_modes", "beams", "damping", "catenary", "linear_vs_nonlinear")


class CaseUnavailable(Exception):
    """Raised by a case whose model part is not in the code base yet (reported, not failed)."""


@dataclass(frozen=True)
class Check:
    """One compared quantity. ``error`` is relative (model/theory - 1) unless ``relative`` is
    False, then model - theory in ``unit``; ``passed`` means |error| <= tolerance."""

    quantity: str
    theory: float
    model: float
    tolerance: float
    unit: str = ""
    relative: bool = True
    basis: str = ""  # where the tolerance comes from

    @property
    def error(self) -> float:
        if self.relative:
            return self.model / self.theory - 1.0 if self.theory != 0.0 else math.inf
        return self.model - self.theory

    @property
    def passed(self) -> bool:
        return bool(math.isfinite(self.error) and abs(self.error) <= self.tolerance)

    def as_dict(self) -> dict:
        return {"quantity": self.quantity, "unit": self.unit, "theory": self.theory,
                "model": self.model, "error": self.error,
                "error_kind": "relative" if self.relative else "absolute",
                "tolerance": self.tolerance, "passed": self.passed, "basis": self.basis}


@dataclass
class CaseResult:
    """Outcome of one case: its checks, the data its plot draws, and the files drawn."""

    name: str
    title: str
    checks: list[Check] = field(default_factory=list)
    data: dict = field(default_factory=dict)
    available: bool = True
    message: str = ""
    plots: list[Path] = field(default_factory=list)
    wall_time_s: float = 0.0

    @property
    def passed(self) -> bool:
        """All checks passed (an unavailable case has not passed)."""
        return self.available and bool(self.checks) and all(c.passed for c in self.checks)

    @property
    def status(self) -> str:
        if not self.available:
            return "not available"
        return "passed" if self.passed else "FAILED"

    def as_dict(self) -> dict:
        return {"name": self.name, "title": self.title, "status": self.status,
                "message": self.message, "wall_time_s": self.wall_time_s,
                "checks": [c.as_dict() for c in self.checks],
                "plots": [str(p) for p in self.plots]}


@dataclass(frozen=True)
class ValidationCase:
    """A registered case: ``run()`` computes it; ``plot`` names the function of
    :mod:`tetherdyn.plotting.validation` that draws it, ``plot_NAME(result, path) -> path``
    (one PNG). ``fast`` cases run in the default test suite; the others in ``make validate``."""

    name: str
    title: str
    family: str
    run: Callable[[], CaseResult]
    plot: str | None = None
    fast: bool = True


_REGISTRY: dict[str, ValidationCase] = {}


def register(name: str, title: str, *, fast: bool = True, plot: str | None = None):
    """Decorator for a family's ``def case() -> CaseResult`` (checks and data filled)."""

    def wrap(func: Callable[[], CaseResult]) -> Callable[[], CaseResult]:
        if name in _REGISTRY:
            raise ValueError(f"validation case {name!r} registered twice")
        family = func.__module__.rsplit(".", 1)[-1]
        _REGISTRY[name] = ValidationCase(name, title, family, func, plot, fast)
        return func

    return wrap


def cases() -> dict[str, ValidationCase]:
    """All registered cases in registration order (the family modules are imported here)."""
    for family in FAMILIES:
        importlib.import_module(f"{__name__}.{family}")
    return dict(_REGISTRY)


def run_case(case: ValidationCase, plots_dir: Path | None = None) -> CaseResult:
    """Run one case and draw its plot. A case whose model part is missing comes back
    "not available"; one that raises comes back failed with the exception as its message."""
    start = time.perf_counter()
    try:
        result = case.run()
    except CaseUnavailable as exc:
        result = CaseResult(case.name, case.title, available=False, message=str(exc))
    except Exception as exc:  # noqa: BLE001 (one broken case must not hide the others' results)
        result = CaseResult(case.name, case.title, message=f"{type(exc).__name__}: {exc}")
    result.name, result.title = case.name, case.title
    result.wall_time_s = time.perf_counter() - start
    if plots_dir is not None and case.plot is not None and result.available and result.checks:
        plots_dir = Path(plots_dir)
        plots_dir.mkdir(parents=True, exist_ok=True)
        draw = getattr(importlib.import_module("tetherdyn.plotting.validation"), f"plot_{case.plot}")
        result.plots.append(draw(result, plots_dir / f"{case.name}.png"))
    return result


def run_cases(names: Iterable[str] | None = None, plots_dir: Path | None = None,
              fast_only: bool = False) -> list[CaseResult]:
    """Run the named cases (default: all, or all fast ones) in registry order.

    Raises KeyError naming the unknown case and the known ones.
    """
    registry = cases()
    if names is None:
        selected = [c for c in registry.values() if c.fast or not fast_only]
    else:
        names = list(names)
        unknown = [n for n in names if n not in registry]
        if unknown:
            raise KeyError(f"unknown validation case(s) {unknown}; known: {', '.join(registry)}")
        selected = [registry[n] for n in names]
    return [run_case(c, plots_dir) for c in selected]
