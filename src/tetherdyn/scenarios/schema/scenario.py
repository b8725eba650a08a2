"""Scenario schema, the root table: :class:`Scenario` holds the sections of
:mod:`.environment`, :mod:`.tether`, :mod:`.ends`, :mod:`.simulation` and :mod:`.control`, the
checks across sections (end kinds against the balloon and the control, the stored-sample
budget) and where the scenario came from.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, ClassVar, Optional

from pydantic import Field, PrivateAttr

from tetherdyn.scenarios.fields import Check, SafeName, Strict
from tetherdyn.scenarios.schema.control import Control
from tetherdyn.scenarios.schema.ends import Base, Top
from tetherdyn.scenarios.schema.environment import Environment
from tetherdyn.scenarios.schema.simulation import Simulation
from tetherdyn.scenarios.schema.tether import Balloon, Tether

MAX_STORED_VALUES = 2.0e7  # output samples x nodes (positions and velocities ~ 1 GB)


def _sample_budget(duration: float, interval: float, elements: int) -> Optional[str]:
    """Refuse runs whose stored samples would not fit in memory."""
    values = (math.floor(duration / interval) + 1) * (elements + 1)
    if values <= MAX_STORED_VALUES:
        return None
    return (f"simulation.duration = {duration:g} s with output_interval = {interval:g} s and "
            f"{elements} elements stores {values:.3g} node samples: at most {MAX_STORED_VALUES:.0e} "
            "allowed (shorten the run or sample less often)")


class Scenario(Strict):
    """A whole scenario: environment, tether, balloon, base and top ends, simulation, control."""

    name: SafeName  # names the default output files: see NAME_RULE
    description: Annotated[str, Field(strict=True, max_length=10000)] = ""
    environment: Environment = Field(default_factory=Environment)
    tether: Tether
    balloon: Optional[Balloon] = None
    base: Base = Field(default_factory=Base)
    top: Top = Field(default_factory=Top)
    simulation: Simulation = Field(default_factory=Simulation)
    control: Optional[Control] = None

    # Where the scenario came from (set by the loader; not part of the TOML).
    _source_dir: Optional[Path] = PrivateAttr(default=None)
    _toml_text: str = PrivateAttr(default="")

    @property
    def source_dir(self) -> Optional[Path]:
        """Directory of the scenario's TOML file (the built-in folder for a built-in); relative
        file names in the scenario (wind tables, motion tables) are resolved against it."""
        return self._source_dir

    @property
    def toml_text(self) -> str:
        """TOML text that reproduces this scenario: the file as read when no overrides were
        applied, otherwise the normalised text with the overrides folded in."""
        return self._toml_text

    checks: ClassVar[tuple[Check, ...]] = (
        lambda v: "top.kind = 'balloon' needs a [balloon] table"
        if v("top", "kind") == "balloon" and v("balloon") is None else None,
        lambda v: f"[balloon] is given but top.kind = {v('top', 'kind')!r}"
        if v("top", "kind") != "balloon" and v("balloon") is not None else None,
        lambda v: "a free bottom end needs top.kind = 'pinned' (a hanging tether)"
        if v("base", "kind") == "free" and v("top", "kind") != "pinned" else None,
        lambda v: "clamped ends need the extensible model with bending"
        if v("tether", "model") == "inextensible" and (v("base", "clamped") or v("top", "clamped")) else None,
        lambda v: f"[control] needs base.kind = 'ship', not {v('base', 'kind')!r}"
        if v("control") is not None and v("base", "kind") != "ship" else None,
        lambda v: _sample_budget(v("simulation", "duration"), v("simulation", "output_interval"),
                                 v("tether", "elements")),
    )
