"""Where a linear model's named states sit in the nonlinear model's state vector."""
from __future__ import annotations

import numpy as np

from tetherdyn.errors import ScenarioError


def state_map(state_names: list[str], model) -> np.ndarray:
    """Index into the model's state of each name in ``state_names``."""
    names = model.state_names()
    where = {n: i for i, n in enumerate(names)}
    missing = [n for n in state_names if n not in where]
    if missing or len(state_names) != len(names):
        raise ScenarioError(
            f"the gain's {len(state_names)} states do not match the model's {len(names)}",
            [f"not in the model: {', '.join(missing[:5])}"] if missing else
            ["the scenario's tether.elements or ends differ from the design's"])
    return np.array([where[n] for n in state_names])
