"""Sweep definitions without running anything: --vary parsing, grid, Latin hypercube,
expansion over seeds and loops, CSV lists, and the checks that refuse bad input first."""
from __future__ import annotations

import numpy as np
import pytest

from tetherdyn.cli import main
from tetherdyn.errors import ScenarioError
from tetherdyn.sweep import design, spec


def test_vary_reads_lists_ranges_and_arrays_like_set():
    v = spec.parse_vary("environment.gusts[0].duration=20,60.5,120")
    assert v.key == "environment.gusts[0].duration" and v.values == (20, 60.5, 120) and v.bounds is None
    assert spec.parse_vary("base.position=[0, 0, 0],[1.5, 0, 0]").values == ([0, 0, 0], [1.5, 0, 0])
    assert spec.parse_vary("control.enabled=false,true").values == (False, True)
    assert spec.parse_vary("simulation.initial=steady,vertical").values == ("steady", "vertical")
    r = spec.parse_vary("tether.drag_coefficient=0.8:1.6")
    assert r.bounds == (0.8, 1.6) and not r.integer
    assert spec.parse_vary("tether.elements=5:20").integer
    for bad in ("tether.elements", "=1,2", "tether.elements=", "x=3:1", "x=a:b", "x=1,,2"):
        with pytest.raises(ScenarioError):
            spec.parse_vary(bad)


def test_grid_is_every_combination_last_factor_fastest():
    points = design.grid([spec.parse_vary("a=1,2"), spec.parse_vary("b=x,y,z")])
    assert points == [{"a": a, "b": b} for a in (1, 2) for b in ("x", "y", "z")]
    with pytest.raises(ScenarioError, match="needs --lhs"):
        design.grid([spec.parse_vary("a=0:1")])


def test_latin_hypercube_puts_one_point_in_every_stratum_of_every_factor():
    factors = [spec.parse_vary("a=0.0:10.0"), spec.parse_vary("b=-1.0:1.0"), spec.parse_vary("c=100.0:200.0")]
    n = 17
    points = design.latin_hypercube(factors, n, seed=3)
    assert len(points) == n
    for f in factors:
        lo, hi = f.bounds
        x = np.array([p[f.key] for p in points])
        assert np.all((x >= lo) & (x <= hi))
        strata = np.floor((x - lo) / (hi - lo) * n).astype(int)
        assert sorted(strata) == list(range(n))  # each of the n strata exactly once
    assert design.latin_hypercube(factors, n, seed=3) == points  # reproducible by seed
    assert design.latin_hypercube(factors, n, seed=4) != points
    ints = design.latin_hypercube([spec.parse_vary("tether.elements=4:40")], 9, seed=0)
    assert all(isinstance(p["tether.elements"], int) and 4 <= p["tether.elements"] <= 40 for p in ints)
    with pytest.raises(ScenarioError, match="range"):
        design.latin_hypercube([spec.parse_vary("a=1,2")], 3, 0)


def test_expand_over_loops_and_refuse_a_key_varied_twice():
    points = design.expand([{"a": 1}, {"a": 2}], open_and_closed=True)
    assert points == [{"a": 1, "control.enabled": False}, {"a": 1, "control.enabled": True},
                      {"a": 2, "control.enabled": False}, {"a": 2, "control.enabled": True}]
    assert design.expand([{}], seeds=3) == [{spec.SEED_KEY: s} for s in range(3)]
    with pytest.raises(ScenarioError, match="varied twice"):
        design.expand([{"control.enabled": True}], open_and_closed=True)
    with pytest.raises(ScenarioError, match="--seeds"):
        design.expand([{}], seeds=0)


def test_list_file_reads_one_run_per_row(tmp_path):
    path = tmp_path / "runs.csv"
    path.write_text("tether.elements,environment.gusts[0].duration\n6,0.5\n8,\n", encoding="utf-8")
    assert spec.read_list(path) == [{"tether.elements": 6, "environment.gusts[0].duration": 0.5},
                                    {"tether.elements": 8}]
    path.write_text("tether.elements\n", encoding="utf-8")
    with pytest.raises(ScenarioError, match="at least one row"):
        spec.read_list(path)


def test_resolve_reports_every_bad_key_and_value_before_running():
    points = [{"tether.elements": 0}, {"tether.elements": 6, "tether.colour": "red"}, {"tether.elements": 6}]
    with pytest.raises(ScenarioError) as info:
        spec.resolve(spec.SweepSpec("hanging-chain", points))
    text = str(info.value) + "\n".join(info.value.problems)
    assert "2 of 3 runs" in text
    assert "tether.elements = 0: must be >= 1 and <= 4000" in text
    assert "tether.colour: unknown key of [tether] (allowed:" in text


def test_run_id_is_the_scenario_not_its_spelling():
    a, b, c = spec.resolve(spec.SweepSpec("hanging-chain", [{"tether.elements": 6}, {"tether.elements": 6},
                                                            {"tether.elements": 7}]))
    assert a.run_id == b.run_id != c.run_id


@pytest.mark.parametrize("argv, words", [
    (["--vary", "tether.elements=0,5"], ["tether.elements = 0", ">= 1 and <= 4000"]),
    (["--vary", "tether.colour=1,2"], ["tether.colour: unknown key", "allowed:"]),
    (["--vary", "environment.gusts[3].duration=1,2"], ["index 3 is out of range"]),
    (["--vary", "tether.elements=4:8"], ["needs --lhs"]),
    (["--open-and-closed"], ["[control] needs base.kind = 'ship'"]),
    ([], ["nothing to sweep"]),
])
def test_bad_sweep_exits_2_before_any_run(tmp_path, capsys, argv, words):
    out = tmp_path / "out"
    assert main(["sweep", "hanging-chain", "--out", str(out), *argv]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and all(w in err for w in words), err
    assert not out.exists()


def test_seeds_set_the_turbulence_seed_of_every_point():
    """--seeds N: each point once per seed 0..N-1 under environment.turbulence.seed, and the
    scenarios it makes validate (the key exists in the schema)."""
    from tetherdyn.scenarios.loader import load_scenario

    runs = design.expand([{"tether.elements": 4}], seeds=3)
    assert [r[spec.SEED_KEY] for r in runs] == [0, 1, 2]
    assert load_scenario("hanging-chain", runs[2]).environment.turbulence.seed == 2
