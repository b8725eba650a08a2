"""The worst-gust search (tetherdyn.sweep.worst) on objectives whose worst case is known
independently: a damped oscillator under a 1-cos pulse, with its peak found by brute force."""
from __future__ import annotations

import math

import numpy as np
import pytest

from tetherdyn.sweep import worst

PERIOD, DAMPING = 22.0, 0.037  # s, -: the vhatb axial mode (tetherdyn modes vhatb)


def oscillator_peak(T: float, period: float = PERIOD, zeta: float = DAMPING) -> float:
    """Peak |x| of x'' + 2 zeta w x' + w^2 x = w^2 g(t), g the unit 1-cos pulse of duration T
    (a quasi-static response of 1), from rest, over the pulse and six periods after it: the
    closed-form solution (particular + homogeneous during the pulse, free decay after it)
    sampled 400 times per period and per pulse."""
    w = 2.0 * math.pi / period
    wd = w * math.sqrt(1.0 - zeta * zeta)
    W = 2.0 * math.pi / T
    C = -0.5 * w * w / (w * w - W * W + 2j * zeta * w * W)  # x_p = 0.5 + Re(C e^{iWt})
    A = -(0.5 + C.real)
    B = (zeta * w * A - (1j * W * C).real) / wd

    def pulse(t):
        e = np.exp(-zeta * w * t)
        x = 0.5 + (C * np.exp(1j * W * t)).real + e * (A * np.cos(wd * t) + B * np.sin(wd * t))
        v = ((1j * W * C) * np.exp(1j * W * t)).real + e * (
            (-zeta * w * A + wd * B) * np.cos(wd * t) + (-zeta * w * B - wd * A) * np.sin(wd * t))
        return x, v

    x_in, _ = pulse(np.linspace(0.0, T, 401 + int(400 * T / period)))
    x1, v1 = pulse(np.array([T]))
    tau = np.linspace(0.0, 6.0 * period, 2401)
    x_after = np.exp(-zeta * w * tau) * (x1 * np.cos(wd * tau) + (v1 + zeta * w * x1) / wd * np.sin(wd * tau))
    return float(max(np.max(np.abs(x_in)), np.max(np.abs(x_after))))


def brute_force(period: float, lo: float, hi: float, zeta: float = DAMPING) -> tuple[float, float]:
    durations = np.geomspace(lo, hi, 800)  # at most 0.6 % apart
    peaks = np.array([oscillator_peak(T, period, zeta) for T in durations])
    return float(durations[peaks.argmax()]), float(peaks.max())


class Oscillators:
    """Evaluator: each (profile, axis) combination is an oscillator of its own (period, damping
    ratio), scaled by the profile's amplitude; the open loop; counts the evaluations."""

    def __init__(self, oscillators: dict):
        self.oscillators, self.calls = oscillators, 0

    def __call__(self, candidates):
        self.calls += len(candidates)
        out = []
        for c in candidates:
            period, zeta = self.oscillators[(c.combo.profile.name, c.combo.axis)]
            peak = c.combo.profile.amplitude * oscillator_peak(c.duration, period, zeta)
            out.append({"stress_increase_Pa": peak, "altitude_deviation_m": peak})
        return out


def test_closed_form_oscillator_matches_a_time_integration():
    from scipy.integrate import solve_ivp

    w = 2.0 * math.pi / PERIOD
    for T in (8.0, 22.0, 90.0):
        def rhs(t, y):
            g = 0.5 * (1.0 - math.cos(2.0 * math.pi * t / T)) if t <= T else 0.0
            return [y[1], w * w * (g - y[0]) - 2.0 * DAMPING * w * y[1]]

        sol = solve_ivp(rhs, (0.0, T + 6.0 * PERIOD), [0.0, 0.0], rtol=1e-10, atol=1e-12, max_step=0.05)
        assert oscillator_peak(T) == pytest.approx(np.max(np.abs(sol.y[0])), rel=1e-4)


def test_search_finds_the_resonant_duration_of_an_oscillator():
    lo, hi = 0.5 * PERIOD, 8.0 * PERIOD
    T_star, peak_star = brute_force(PERIOD, lo, hi)
    assert 0.9 * PERIOD < T_star < 1.2 * PERIOD  # the 1-cos pulse resonates near the period
    space = worst.SearchSpace((lo, hi), (worst.Profile("band", 1.0),), axes=("x",), coarse=6, refine=1,
                              max_evaluations=10, xtol=0.005)
    evaluate = Oscillators({("band", "x"): (PERIOD, DAMPING)})
    modes = [{"mode": 1, "label": "axial", "period_s": PERIOD, "damping_ratio": DAMPING}]
    result = worst.search(space, evaluate, modes)
    found = result.worst["stress/open"]
    assert found["gust_duration_s"] == pytest.approx(T_star, rel=0.02)
    assert found["value"] == pytest.approx(peak_star, rel=1e-3)
    assert found["value"] >= max(r["stress_increase_Pa"] for r in result.rows() if r["stage"] == "coarse")
    assert found["placement"]["nearest_mode"]["mode"] == 1
    assert found["placement"]["duration_over_period"] == pytest.approx(T_star / PERIOD, rel=0.02)
    assert evaluate.calls <= 6 + 2 * 10  # coarse grid + one refinement per objective


def test_search_picks_the_combination_that_resonates_hardest():
    """Two profiles and two axes, each an oscillator of its own period and damping: the worst
    is the combination with the largest amplitude x dynamic factor, at its own resonance."""
    oscillators = {("jet", "x"): (40.0, 0.30), ("jet", "y"): (90.0, 0.15),
                   ("top", "x"): (15.0, 0.02), ("top", "y"): (25.0, 0.10)}
    profiles = (worst.Profile("jet", 1.0, (10e3, 14e3), 1e3), worst.Profile("top", 1.0, (18e3, 22e3), 1e3))
    space = worst.SearchSpace((5.0, 400.0), profiles, axes=("x", "y"), coarse=10, refine=2,
                              max_evaluations=12, xtol=0.005)
    result = worst.search(space, Oscillators(oscillators))
    found = result.worst["stress/open"]
    truth = {key: brute_force(p, 5.0, 400.0, z) for key, (p, z) in oscillators.items()}
    best = max(truth, key=lambda k: truth[k][1])
    assert best == ("top", "x")  # the lightest damping gives the largest dynamic factor
    assert (found["profile"], found["axis"]) == best
    assert found["gust_duration_s"] == pytest.approx(truth[best][0], rel=0.02)
    assert found["value"] == pytest.approx(truth[best][1], rel=1e-3)


def test_search_follows_a_maximum_beyond_the_range():
    """An oscillator whose resonance (~300 s) lies above the searched range (5-200 s): the
    grid is extended past its upper end until the maximum is inside, and the worst found is
    the brute-force maximum over the extended range, not the range's end."""
    space = worst.SearchSpace((5.0, 200.0), (worst.Profile("p", 1.0),), axes=("x",), coarse=8,
                              refine=1, max_evaluations=12, xtol=0.005)
    result = worst.search(space, Oscillators({("p", "x"): (300.0, 0.05)}))
    found = result.worst["stress/open"]
    lo, hi = found["searched_durations_s"]
    assert lo == 5.0 and hi > 300.0 and found["at_bound"] is None
    T_star, peak_star = brute_force(300.0, 5.0, hi, 0.05)
    assert found["gust_duration_s"] == pytest.approx(T_star, rel=0.02) and T_star > 200.0
    assert found["value"] == pytest.approx(peak_star, rel=1e-3)
    assert any(r["stage"] == "extend" for r in result.rows())


def test_a_response_still_growing_at_the_last_extension_is_flagged_at_the_bound():
    """A quasi-static rise (the peak grows with T without end): exactly ``extend`` points are
    added beyond the range, each the grid ratio further, and the worst is flagged at the bound;
    with ``extend = 0`` the range is kept."""
    def evaluate(candidates):
        return [{"stress_increase_Pa": 1.0 - math.exp(-c.duration / 1e3), "altitude_deviation_m": 1.0}
                for c in candidates]

    for extend in (0, 2):
        space = worst.SearchSpace((10.0, 100.0), (worst.Profile("p", 1.0),), axes=("x",), coarse=5,
                                  refine=1, max_evaluations=6, extend=extend)
        result = worst.search(space, evaluate)
        found = result.worst["stress/open"]
        assert found["at_bound"] == "upper"
        assert found["searched_durations_s"][1] == pytest.approx(100.0 * space.ratio() ** extend)
        assert found["gust_duration_s"] == pytest.approx(found["searched_durations_s"][1])
        assert sum(r["stage"] == "extend" for r in result.rows()) == extend  # the flat altitude adds none


def test_failed_evaluations_are_kept_but_never_the_worst():
    def evaluate(candidates):
        return [{"stress_increase_Pa": math.nan, "altitude_deviation_m": math.nan, "status": "failed"}
                if c.duration > 50 else {"stress_increase_Pa": c.duration, "altitude_deviation_m": 1.0}
                for c in candidates]

    space = worst.SearchSpace((10.0, 100.0), (worst.Profile("p", 1.0),), axes=("x",), coarse=5, refine=1,
                              max_evaluations=6)
    result = worst.search(space, evaluate)
    assert any(r["status"] == "failed" for r in result.rows())
    assert result.worst["stress/open"]["gust_duration_s"] <= 50


def test_relevant_modes_run_from_the_longest_to_the_first_axial():
    table = [{"mode": 1, "label": "rigid", "period_s": 1e16, "damping_ratio": 0.0},
             {"mode": 2, "label": "in-plane", "period_s": 1650.0, "damping_ratio": 1.0},  # overdamped
             {"mode": 3, "label": "out-of-plane", "period_s": 383.5, "damping_ratio": 0.30},
             {"mode": 4, "label": "in-plane", "period_s": 47.0, "damping_ratio": 0.26},
             {"mode": 5, "label": "axial", "period_s": 22.2, "damping_ratio": 0.037},
             {"mode": 6, "label": "in-plane", "period_s": 19.2, "damping_ratio": 0.1},
             {"mode": 7, "label": "rigid", "period_s": math.inf, "damping_ratio": 0.0}]
    relevant = worst.relevant_modes(table)
    assert [m["mode"] for m in relevant] == [3, 4, 5]
    assert worst.duration_range(relevant) == (pytest.approx(11.1), pytest.approx(767.0))


def test_gust_overrides_carry_the_profile_axis_loop_and_run_length():
    c = worst.Candidate(worst.Combo(worst.Profile("jet", 10.0, (1e4, 1.4e4), 1e3), "y", "closed"), 22.0)
    over = worst.gust_overrides(c, start=60.0, after=700.0, has_control=True)
    assert over == {"environment.gusts": [{"shape": "one-minus-cosine", "axis": "y", "amplitude": 10.0,
                                           "start": 60.0, "duration": 22.0, "altitude": [1e4, 1.4e4],
                                           "taper": 1e3}],
                    "simulation.duration": 782.0, "control.enabled": True}
    assert "control.enabled" not in worst.gust_overrides(c, 60.0, 700.0, has_control=False)


@pytest.mark.parametrize("argv, words", [
    (["--axes", "z"], ["--axes = 'z'", "allowed are x, y"]),
    (["--loops", "closed"], ["--loops = 'closed'", "allowed are open"]),
    (["--profile", "jet=14000:10000:1000:10"], ["--profile", "NAME=LO:HI:TAPER:AMPLITUDE"]),
    (["--durations", "5:1"], ["--durations = '5:1'", "0 < LO < HI"]),
    (["--coarse", "2"], ["--coarse = 2", "at least 3"]),
    (["--set", "tether.elements=0"], ["tether.elements = 0", ">= 1 and <= 4000"]),
])
def test_bad_search_exits_2_before_any_run(tmp_path, capsys, argv, words):
    from tetherdyn.cli import main

    out = tmp_path / "out"
    assert main(["worst-case", "hanging-chain", "--out", str(out), *argv]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and all(w in err for w in words), err
    assert not out.exists()
