"""LQR control of the ship's thrust: design, margins, closed loop, robustness, trade-off
(docs/control.md).

- :mod:`.lqr`: the Bryson cost on named outputs and the Riccati solution (``design_lqr``,
  ``design_for_scenario``);
- :mod:`.margins`: loop-at-input gain, phase and disk margins;
- :mod:`.closed_loop`: the controller for ``simulate`` with the ship's limits, and the
  practicality figures of a run;
- :mod:`.performance`: gust cases, critical parameters, the sampled linear loop;
- :mod:`.robustness`, :mod:`.tradeoff`: off-nominal plants, weight sweeps;
- :mod:`.design_io`: the gain file (``K.nc``).
"""
from __future__ import annotations

from tetherdyn.control.lqr import LqrDesign, design_for_scenario, design_lqr

__all__ = ["LqrDesign", "design_lqr", "design_for_scenario"]
