"""The extensible model approaches the inextensible chain as EA grows (thesis ch. 5).

Hanging chain (5 elements, the built-in's gust) and tethered balloon (5 elements, a
2 m/s gust), 10 first-mode periods each, EA raised by decades. Measured (this file's
settings): tip-motion difference 0.17, 0.017, 0.0036 (chain) and 0.064, 0.0064,
0.00064 (balloon) at static strains 1e-2, 1e-3, 1e-4: proportional to 1/EA, down to
the integration tolerance.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import special

from scenario_factory import tethered_balloon
from tetherdyn.analysis.chain_vs_extensible import compare_with_extensible
from tetherdyn.plotting.chain import plot_extensible_comparison
from tetherdyn.scenarios.loader import load_scenario

STRAINS = [1e-2, 1e-3, 1e-4]
TOLERANCES = {"rtol": 1e-7, "atol_position": 1e-9}


def hanging_chain_period(sc) -> float:
    """First-mode period [s] of the continuous hanging chain, 4 pi / j_0,1 sqrt(L / g)."""
    return 4 * math.pi / special.jn_zeros(0, 1)[0] * math.sqrt(sc.tether.length / sc.environment.gravity)


def balloon_period(sc) -> float:
    """Pendulum period [s] of the balloon on its tether, 2 pi sqrt(m_eff L / net lift)
    (light tether, sea-level density)."""
    b = sc.balloon
    volume = math.pi * b.diameter**3 / 6
    rho = sc.environment.air_density if sc.environment.atmosphere.value == "constant" else 1.225
    mass = b.envelope_mass + b.payload_mass + (b.gas_mass or 0.179 * volume)  # helium at sea level
    lift = (rho * volume - mass) * sc.environment.gravity
    return 2 * math.pi * math.sqrt((mass + b.added_mass_coefficient * rho * volume) * sc.tether.length / lift)


def hanging_chain_case():
    sc = load_scenario("hanging-chain", {"tether.elements": 5, "simulation.output_interval": 0.05,
                                         **{f"simulation.{k}": v for k, v in TOLERANCES.items()}})
    return sc, 10 * hanging_chain_period(sc)


def tethered_balloon_case():
    sc = tethered_balloon(
        tether={"elements": 5, "drag_coefficient": 1.2, "axial_damping_ratio": 0.05},
        balloon={"drag_coefficient": 0.4},
        environment={"gusts": [{"amplitude": 2.0, "start": 1.0, "duration": 10.0}]},
        simulation={"output_interval": 0.5, **TOLERANCES})
    return sc, 10 * balloon_period(sc)  # ~20 s periods


@pytest.fixture(scope="module", params=["hanging chain", "tethered balloon"])
def comparison(request):
    sc, duration = (hanging_chain_case if request.param == "hanging chain" else tethered_balloon_case)()
    return compare_with_extensible(sc, STRAINS, duration)


def test_difference_falls_as_axial_rigidity_grows(comparison):
    c = comparison
    assert np.all(np.diff(c.difference) < 0), c.difference
    # one decade of EA buys at least a factor 4 while the integration error is well below
    assert np.all(c.difference[:-1] / c.difference[1:] > 4.0), c.difference
    assert c.difference[-1] < 5e-3
    # the static tip offset is the stretch: proportional to 1/EA
    np.testing.assert_allclose(c.offset * c.axial_rigidity, c.offset[0] * c.axial_rigidity[0], rtol=1e-2)
    assert np.all(c.wall_time_extensible > 0) and c.wall_time_chain > 0


def test_comparison_plot(comparison, tmp_path):
    path = plot_extensible_comparison([comparison], tmp_path / "ext_vs_inext.png")
    assert path.is_file() and path.stat().st_size > 10_000
