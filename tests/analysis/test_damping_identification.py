"""Damping identification (eqs. 3.4-3.7) on analytic free decays, with and without noise,
and the `tetherdyn identify-damping` command."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from tetherdyn.analysis.damping import (
    analyse_decay,
    axial_damping_from_sample_mass,
    damping_ratio,
    identify_damping,
    logarithmic_decrement,
    read_decay_csv,
)
from tetherdyn.cli import main
from tetherdyn.errors import ScenarioError


def sdof_decay(zeta, omega_n, duration, samples_per_cycle=30, offset=0.0, phase=0.3, amplitude=1.0,
               noise=0.0, seed=0):
    """Free decay of a damped oscillator, x = offset + A exp(-zeta wn t) cos(wd t + phase)."""
    wd = omega_n * math.sqrt(1.0 - zeta**2)
    t = np.arange(0.0, duration, 2.0 * math.pi / omega_n / samples_per_cycle)
    x = offset + amplitude * np.exp(-zeta * omega_n * t) * np.cos(wd * t + phase)
    return t, x + noise * amplitude * np.random.default_rng(seed).normal(size=t.size)


def test_equations_3_4_and_3_5():
    assert logarithmic_decrement(2.0, 1.0, 1.0) == pytest.approx(math.log(2.0))
    assert logarithmic_decrement(8.0, 1.0, 3.0) == pytest.approx(math.log(2.0))
    # zeta = 1 / sqrt(1 + (2 pi / Lambda)^2); Lambda = 2 pi gives 1/sqrt(2)
    assert damping_ratio(2.0 * math.pi) == pytest.approx(1.0 / math.sqrt(2.0))
    zeta = 0.03
    lam = 2.0 * math.pi * zeta / math.sqrt(1.0 - zeta**2)  # exact decrement of a damped oscillator
    assert damping_ratio(lam) == pytest.approx(zeta, rel=1e-12)


@pytest.mark.parametrize("zeta", [0.001, 0.02, 0.1, 0.3])
def test_noise_free_decay_gives_zeta_and_frequency_exactly(zeta):
    wn = 2.0 * math.pi * 0.7
    t, x = sdof_decay(zeta, wn, duration=min(40.0 / 0.7, 10.0 / (zeta * wn)), offset=0.37,
                      phase=1.1, amplitude=0.02)
    d = analyse_decay(t, x)
    assert d.damping_ratio == pytest.approx(zeta, rel=1e-7)
    assert d.natural_frequency == pytest.approx(wn, rel=1e-9)
    # every pair of crests gives eq. 3.4 as written (two crests n periods apart)
    n = d.amplitudes.size - 1
    assert logarithmic_decrement(d.amplitudes[0], d.amplitudes[-1], 0.5 * n) == pytest.approx(
        d.log_decrement, rel=1e-7)


def test_noisy_decays_scatter_as_their_standard_error_says():
    """Over 40 records with 2 % noise, zeta errors are unbiased and scatter like the
    reported standard error (its calibration within a factor 1.5)."""
    zeta, wn = 0.02, 2.0 * math.pi * 1.3
    errors, reported = [], []
    for seed in range(40):
        t, x = sdof_decay(zeta, wn, duration=30 / 1.3, noise=0.02, seed=seed)
        d = analyse_decay(t, x)
        errors.append(d.damping_ratio - zeta)
        reported.append(d.damping_ratio_error)
    errors, reported = np.array(errors), np.array(reported)
    spread = errors.std(ddof=1)
    assert abs(errors.mean()) < 3 * spread / math.sqrt(errors.size)
    assert 1 / 1.5 < spread / reported.mean() < 1.5
    assert np.all(np.abs(errors) < 4 * reported + 1e-6)


def test_identified_coefficients_for_a_massless_sample_with_an_end_mass():
    """Spring k_s = EA/L_s with a mass m and dashpot A_s: BA = A_s L_s by both routes."""
    ea, ls, m, a_s = 2.0e6, 5.0, 40.0, 300.0
    k = ea / ls
    wn, zeta = math.sqrt(k / m), a_s / (2.0 * math.sqrt(k * m))
    t, x = sdof_decay(zeta, wn, duration=25 * 2 * math.pi / wn, amplitude=1e-3)
    found = identify_damping(t, x, axial_rigidity=ea, sample_length=ls, sample_mass=m,
                             elements=20, tether_length=100.0)
    assert found.axial_damping == pytest.approx(a_s * ls, rel=1e-7)
    assert found.axial_damping_eq36 == pytest.approx(a_s * ls, rel=1e-7)
    assert found.sample_damping == pytest.approx(a_s, rel=1e-7)
    assert found.effective_mass == pytest.approx(m, rel=1e-7)
    assert found.element_damping == pytest.approx(a_s * ls / (100.0 / 20), rel=1e-7)
    summary = found.summary()
    assert summary["element_damping_N_s_m"] == found.element_damping
    json.dumps(summary)


def test_eq_3_6_is_the_models_own_rule():
    """BA from a damping ratio by eq. 3.6 is what tetherdyn.model.parameters would compute."""
    zeta, ea, ls, m = 0.05, 1.0e5, 10.0, 3.0
    assert axial_damping_from_sample_mass(zeta, ea, ls, m) == pytest.approx(
        2.0 * zeta * math.sqrt(ea / ls * m) * ls)


@pytest.mark.parametrize("bad, message", [
    (lambda t, x: (t[:10], x[:10]), "at least 16"),
    (lambda t, x: (t[::-1], x), "increase"),
    (lambda t, x: (t, np.where(t > 1, np.nan, x)), "non-finite"),
    (lambda t, x: (t, 1e-3 * np.random.default_rng(1).normal(size=t.size)), "noise"),
])
def test_records_that_cannot_be_analysed_say_why(bad, message):
    t, x = sdof_decay(0.02, 2 * math.pi, duration=20.0)
    with pytest.raises(ValueError, match=message):
        analyse_decay(*bad(t, x))


def test_inputs_are_checked():
    t, x = sdof_decay(0.02, 2 * math.pi, duration=20.0)
    with pytest.raises(ValueError, match="axial_rigidity"):
        identify_damping(t, x, axial_rigidity=-1.0, sample_length=1.0)
    with pytest.raises(ValueError, match="both"):
        identify_damping(t, x, axial_rigidity=1.0, sample_length=1.0, elements=10)


def _write_record(path, header=True, zeta=0.02):
    t, x = sdof_decay(zeta, 2 * math.pi * 2.0, duration=15.0, amplitude=1e-3)
    lines = (["time_s,displacement_m"] if header else []) + [f"{a:.9g},{b:.9g}" for a, b in zip(t, x)]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return t, x


def test_read_decay_csv_with_and_without_header(tmp_path):
    t, x = _write_record(tmp_path / "a.csv", header=True)
    ta, xa = read_decay_csv(tmp_path / "a.csv")
    _write_record(tmp_path / "b.csv", header=False)
    tb, xb = read_decay_csv(tmp_path / "b.csv")
    np.testing.assert_allclose(ta, t, rtol=1e-8)
    np.testing.assert_allclose(xb, xa)
    assert tb.size == t.size


def test_read_decay_csv_errors_name_the_file(tmp_path):
    with pytest.raises(ScenarioError, match="not found"):
        read_decay_csv(tmp_path / "missing.csv")
    one = tmp_path / "one.csv"
    one.write_text("1\n2\n3\n", encoding="utf-8")
    with pytest.raises(ScenarioError, match="two columns"):
        read_decay_csv(one)
    bad = tmp_path / "bad.csv"
    bad.write_text("time_s,x\n0,1\n0.1,oops\n", encoding="utf-8")
    with pytest.raises(ScenarioError, match="line 3"):
        read_decay_csv(bad)


def test_identify_damping_cli(tmp_path, capsys):
    record = tmp_path / "decay.csv"
    _write_record(record, zeta=0.02)
    plot = tmp_path / "decay.png"
    code = main(["identify-damping", str(record), "--axial-rigidity", "1e6", "--sample-length", "2",
                 "--elements", "10", "--length", "50", "--plot", str(plot), "--json"])
    assert code == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["damping_ratio"] == pytest.approx(0.02, rel=1e-6)
    wn = 2 * math.pi * 2.0
    assert doc["axial_damping_BA_N_s"] == pytest.approx(2 * 0.02 * 1e6 / wn, rel=1e-6)
    assert doc["element_damping_N_s_m"] == pytest.approx(doc["axial_damping_BA_N_s"] / 5.0)
    assert plot.stat().st_size > 1000
    assert main(["identify-damping", str(record), "--axial-rigidity", "1e6",
                 "--sample-length", "2"]) == 0
    out = capsys.readouterr().out
    assert "damping ratio (eq. 3.5)" in out and "axial_damping =" in out


def test_identify_damping_cli_bad_input_exits_2(tmp_path, capsys):
    assert main(["identify-damping", str(tmp_path / "none.csv"), "--axial-rigidity", "1",
                 "--sample-length", "1"]) == 2
    assert "not found" in capsys.readouterr().err
    record = tmp_path / "decay.csv"
    _write_record(record)
    assert main(["identify-damping", str(record), "--axial-rigidity", "0",
                 "--sample-length", "1"]) == 2
    assert "axial_rigidity" in capsys.readouterr().err
    assert main(["identify-damping", str(record), "--sample-length", "1"]) == 2  # EA is required
