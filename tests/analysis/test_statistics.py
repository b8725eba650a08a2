"""study.statistics against independent results: rainflow on the ASTM E1049-85 example,
Miner damage of a constant-amplitude history against the closed form, a GEV fit recovering
the parameters and return values of a large synthetic sample, exceedance counting."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from tetherdyn.analysis.statistics import (
    cycles,
    cycles_to_failure,
    exceedance,
    fatigue_damage,
    fit_extremes,
    range_at_cycles,
)
from tetherdyn.scenarios.schema.tether import FatigueCurve


def test_rainflow_on_the_astm_e1049_example():
    """ASTM E1049-85 (2017) sec. 5.4.4, Fig. 6 / Table 4: loads -2 1 -3 5 -1 3 -4 4 -2 give
    ranges 3, 4, 6, 8, 9 with counts 0.5, 1.5, 0.5, 1.0, 0.5."""
    c = cycles([-2, 1, -3, 5, -1, 3, -4, 4, -2])
    counted = {}
    for rng, _, n in c:
        counted[rng] = counted.get(rng, 0.0) + n
    assert counted == {3.0: 0.5, 4.0: 1.5, 6.0: 0.5, 8.0: 1.0, 9.0: 0.5}


def test_miner_damage_of_constant_amplitude_against_the_closed_form():
    """n cycles of range 2a about the mean m (a sampled cosine, peak to peak): D = n / N with
    N = N_ref (ds_ref (1 - m / s_u) / 2a)^k written out here."""
    curve = FatigueCurve(exponent=10.0, reference_range=400e6, cycles_at_reference=1e6,
                         ultimate=800e6)
    m, a, n = 300e6, 40e6, 25
    t = np.linspace(0.0, n, 200 * n + 1)
    res = fatigue_damage(m + a * np.cos(2 * math.pi * t), duration=n * 10.0, curve=curve)
    life = 1e6 * (400e6 * (1 - m / 800e6) / (2 * a)) ** 10
    assert res.damage == pytest.approx(n / life, rel=1e-9)
    assert res.life_s == pytest.approx(n * 10.0 * life / n, rel=1e-9)
    # a mean stress at the ultimate: no life left; a zero range: no damage
    assert cycles_to_failure(1e6, 800e6, curve) == 0.0
    assert range_at_cycles(life, m, curve) == pytest.approx(2 * a, rel=1e-12)
    assert fatigue_damage(np.full(10, 5e8), 10.0, curve).damage == 0.0


def test_gev_fit_recovers_known_parameters_and_return_values():
    """A sample of 1500 maxima from a GEV (scipy shape c = -0.1, i.e. xi = 0.1, location 10,
    scale 2): the fitted parameters near the true ones and the true return values inside the
    fitted 99 % bootstrap intervals."""
    x = stats.genextreme.rvs(-0.1, loc=10.0, scale=2.0, size=1500, random_state=3)
    fit = fit_extremes(x, periods=(10.0, 100.0), alpha=0.99, bootstrap=60)
    c, loc, scale = fit.params
    assert abs(c + 0.1) < 0.05 and abs(loc - 10.0) < 0.2 and abs(scale - 2.0) < 0.15
    truth = stats.genextreme.isf(1.0 / fit.periods, -0.1, loc=10.0, scale=2.0)
    assert np.all((fit.lower <= truth) & (truth <= fit.upper)), (fit.lower, truth, fit.upper)
    assert np.all(fit.lower < fit.levels) and np.all(fit.levels < fit.upper)
    # the fitted exceedance of the 100-run value is 1 / 100
    assert fit.exceedance_probability(fit.levels[1]) == pytest.approx(0.01, rel=1e-3)


def test_exceedance_counts_with_a_clopper_pearson_interval():
    x = np.arange(100.0)
    out = exceedance(x, 89.5)
    assert out["exceeded"] == 10 and out["fraction"] == 0.1
    ci = stats.binomtest(10, 100).proportion_ci(0.95, method="exact")
    assert (out["fraction_low"], out["fraction_high"]) == (ci.low, ci.high)
    with pytest.raises(ValueError, match="at least 3"):
        fit_extremes([1.0, 2.0])


@pytest.mark.parametrize("distribution", ["gev", "gumbel"])
def test_fit_does_not_depend_on_the_unit(distribution):
    """The same 20 maxima in MPa and in Pa (a location-scale change): the same shape, the
    location, scale and return values mapped by the change. The fit in Pa used to degenerate
    (shape -15, scale 0.4 Pa, a 1000-run stress of 1e42 Pa)."""
    mpa = stats.genextreme.rvs(-0.1, loc=18.0, scale=3.0, size=20, random_state=5)
    small = fit_extremes(mpa, distribution=distribution, bootstrap=50)
    large = fit_extremes(1e6 * mpa, distribution=distribution, bootstrap=50)
    np.testing.assert_allclose(large.params[:-2], small.params[:-2], rtol=1e-4)
    np.testing.assert_allclose(large.params[-2:], 1e6 * np.array(small.params[-2:]), rtol=1e-4)
    for what in ("levels", "lower", "upper"):
        np.testing.assert_allclose(getattr(large, what), 1e6 * getattr(small, what), rtol=1e-4)
    assert large.levels[-1] < 10 * 1e6 * mpa.max()  # a plausible 1000-run value
