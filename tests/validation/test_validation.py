"""Validation against theory: every fast case passes; the framework reports what it should;
`tetherdyn validate` prints, writes JSON, the Markdown table and the plots."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from tetherdyn.cli import main
from tetherdyn.validation import (
    CaseResult,
    CaseUnavailable,
    Check,
    ValidationCase,
    cases,
    run_case,
    run_cases,
)
from tetherdyn.validation import chain as chain_cases
from tetherdyn.validation.report import BEGIN, END, update_markdown

FAST = [name for name, case in cases().items() if case.fast]
SLOW = [name for name, case in cases().items() if not case.fast]


@pytest.mark.parametrize("name", FAST)
def test_fast_case_passes(name):
    (result,) = run_cases([name])
    assert result.available, result.message
    assert result.checks, result.message
    failed = [c.as_dict() for c in result.checks if not c.passed]
    assert not failed, failed


@pytest.mark.slow
@pytest.mark.parametrize("name", SLOW)
def test_slow_case_passes(name):
    (result,) = run_cases([name])
    assert result.passed, (result.message, [c.as_dict() for c in result.checks if not c.passed])


def test_every_family_registers_cases_and_the_convergence_study_is_slow():
    registry = cases()
    assert {c.family for c in registry.values()} >= {
        "chain", "waves", "balloon_modes", "beams", "damping", "catenary"}
    assert not registry["chain-convergence"].fast
    assert all(c.plot for c in registry.values())


def test_hanging_chain_case_detects_a_one_percent_gravity_error(monkeypatch):
    """The tolerances are tight enough to matter: a model in 1 % stronger gravity fails the
    first-mode check (f2, f3 carry the larger discretisation error of N = 40)."""
    original = chain_cases.chain_scenario

    def heavier(kind, elements):
        sc = original(kind, elements)
        env = sc.environment.model_copy(update={"gravity": 1.01 * sc.environment.gravity})
        return sc.model_copy(update={"environment": env})

    monkeypatch.setattr(chain_cases, "chain_scenario", heavier)
    result = run_case(cases()["chain-extensible"])
    (f1,) = [c for c in result.checks if c.quantity.startswith("f1")]
    assert not f1.passed and not result.passed
    assert f1.error == pytest.approx(math.sqrt(1.01) - 1, abs=3e-4)


def test_stretch_factor_is_the_rayleigh_quotient_of_the_first_order_strain_term():
    """I_n from the Bessel integrals equals the same ratio by quadrature in s."""
    from scipy import integrate, special

    zero = special.jn_zeros(0, 1)[0]
    s = np.linspace(1e-9, 1.0, 200001)
    slope = np.gradient(special.j0(zero * np.sqrt(s)), s)
    ratio = integrate.trapezoid(s**2 * slope**2, s) / integrate.trapezoid(s * slope**2, s)
    assert chain_cases.stretch_factor(zero) == pytest.approx(ratio, rel=1e-4)


def test_check_error_tolerance_and_status():
    ok = Check("f1", 2.0, 2.01, 0.006, "Hz")
    bad = Check("f2", 2.0, 2.02, 0.006, "Hz")
    absolute = Check("shape", 0.0, -0.003, 0.002, "", relative=False)
    assert ok.error == pytest.approx(0.005) and ok.passed
    assert not bad.passed
    assert absolute.error == pytest.approx(-0.003) and not absolute.passed
    assert CaseResult("a", "a", [ok]).passed
    assert not CaseResult("b", "b", [ok, bad]).passed
    assert not CaseResult("c", "c", []).passed  # no checks is no pass


def test_unavailable_and_broken_cases_are_reported_not_raised():
    def missing():
        raise CaseUnavailable("the part is not written yet")

    def broken():
        raise RuntimeError("no equilibrium")

    gone = run_case(ValidationCase("missing", "m", "test", missing))
    assert not gone.available and gone.status == "not available"
    assert "not written" in gone.message
    failed = run_case(ValidationCase("broken", "b", "test", broken))
    assert failed.status == "FAILED" and "no equilibrium" in failed.message


def test_validate_cli_json_plots_and_markdown(tmp_path, capsys):
    page = tmp_path / "validation.md"
    page.write_text(f"# results\n\n{BEGIN}\nold\n{END}\n\ntail\n", encoding="utf-8")
    plots = tmp_path / "plots"
    code = main(["validate", "--case", "waves-string", "--case", "balloon-light", "--json",
                 "--plots", str(plots), "--markdown", str(page)])
    assert code == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["passed"] and doc["counts"]["passed"] == 2
    names = [c["name"] for c in doc["cases"]]
    assert names == ["waves-string", "balloon-light"]
    row = doc["cases"][0]["checks"][0]
    assert set(row) >= {"quantity", "theory", "model", "error", "tolerance", "passed", "basis"}
    assert (plots / "waves-string.png").stat().st_size > 1000
    text = page.read_text(encoding="utf-8")
    assert "old" not in text and text.endswith("tail\n")
    assert "| `waves-string` | f1 [Hz] |" in text
    assert "](plots/waves-string.png)" in text


def test_validate_cli_text_and_list(capsys):
    assert main(["validate", "--case", "waves-string"]) == 0
    out = capsys.readouterr().out
    assert "waves-string" in out and "tolerance" in out and "1 passed, 0 failed" in out
    assert main(["validate", "--list"]) == 0
    listed = capsys.readouterr().out.split()
    assert "chain-convergence" in listed and "slow" in listed


def test_validate_cli_rejects_unknown_case_and_page_without_markers(tmp_path, capsys):
    assert main(["validate", "--case", "no-such-case"]) == 2
    err = capsys.readouterr().err
    assert "no-such-case" in err and "waves-string" in err
    page = tmp_path / "page.md"
    page.write_text("no markers\n", encoding="utf-8")
    assert main(["validate", "--case", "waves-string", "--markdown", str(page)]) == 2
    assert BEGIN in capsys.readouterr().err
    assert main(["validate", "--case", "waves-string", "--markdown", str(tmp_path / "none.md")]) == 2


def test_markdown_update_keeps_the_rest_of_the_page(tmp_path):
    page = tmp_path / "p.md"
    page.write_text(f"head\n{BEGIN}\n{END}\nfoot\n", encoding="utf-8")
    result = CaseResult("demo", "demo case", [Check("x |y|", 1.0, 1.0, 0.1)])
    update_markdown(page, [result])
    text = page.read_text(encoding="utf-8")
    assert text.startswith("head\n") and text.endswith("foot\n")
    assert "x \\|y\\|" in text  # a pipe in a quantity does not break the table
