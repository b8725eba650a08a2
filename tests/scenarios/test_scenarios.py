"""Scenario files: the built-ins load and round-trip; bad input gives a ScenarioError that
names the dotted key, the value and what is allowed."""
from __future__ import annotations

import sys
from pathlib import Path

import pytest

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

from tetherdyn.errors import ScenarioError, TetherdynError
from tetherdyn.scenarios import (
    builtin_dir,
    builtin_text,
    list_builtin,
    load_scenario,
    loads_scenario,
    parse_override,
    scenario_to_toml,
)
from tetherdyn.scenarios.schema.scenario import Scenario

BUILTINS = ["aerostat", "hanging-chain", "lab-balloon", "vhatb"]  # hand-written, fully commented
ALL_BUILTINS = [name for name, _ in list_builtin()]

# A small valid scenario written out in full, to break one thing at a time.
MINIMAL = """\
name = "mini"

[tether]
length = 10.0
outer_diameter = 0.01
wall_density = 1000.0
youngs_modulus = 1.0e9

[balloon]
diameter = 2.0
envelope_mass = 0.5
"""


def write(tmp_path: Path, text: str, name: str = "case.toml") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def problems_of(excinfo) -> str:
    err = excinfo.value
    assert isinstance(err, ScenarioError) and isinstance(err, TetherdynError)
    assert err.problems, "a ScenarioError from validation lists its problems"
    return "\n".join(err.problems)


# --------------------------------------------------------------------------- built-ins
def test_list_builtin_has_the_four_with_descriptions():
    items = dict(list_builtin())
    assert set(BUILTINS) <= set(items)
    assert all(isinstance(d, str) and d for d in items.values())


@pytest.mark.parametrize("name", ALL_BUILTINS)
def test_builtin_loads(name):
    s = load_scenario(name)
    assert isinstance(s, Scenario)
    assert s.name == name
    assert s.source_dir == builtin_dir()
    assert s.toml_text == builtin_text(name)
    assert "#" in s.toml_text  # shipped with comments


@pytest.mark.parametrize("name", BUILTINS)
def test_builtin_every_value_is_commented(name):
    for lineno, line in enumerate(builtin_text(name).splitlines(), 1):
        stripped = line.strip()
        if not stripped or stripped.startswith("#") or stripped.startswith("["):
            continue
        assert "#" in stripped, f"{name}.toml line {lineno} has no comment: {line!r}"


@pytest.mark.parametrize("name", ALL_BUILTINS)
def test_round_trip_through_toml(name):
    s = load_scenario(name)
    text = scenario_to_toml(s)
    tomllib.loads(text)  # valid TOML
    back = loads_scenario(text, source_dir=s.source_dir)
    assert back.model_dump() == s.model_dump()
    assert back.source_dir == s.source_dir
    # and through a file on disk (a second pass gives the same text)
    assert scenario_to_toml(back) == text


def test_round_trip_after_overrides(tmp_path):
    s = load_scenario("vhatb", {"simulation.duration": 60.0, "tether.elements": 10})
    path = write(tmp_path, scenario_to_toml(s))
    back = load_scenario(path)
    assert back.model_dump() == s.model_dump()
    assert back.source_dir == tmp_path.resolve()
    # the overridden scenario's own text reproduces it too
    assert loads_scenario(s.toml_text).model_dump() == s.model_dump()


def test_scenario_to_toml_omits_none():
    s = load_scenario("hanging-chain")
    assert s.balloon is None and s.tether.strength is None
    data = tomllib.loads(scenario_to_toml(s))
    assert "balloon" not in data
    assert "strength" not in data["tether"]


def test_builtin_values_as_specified():
    chain = load_scenario("hanging-chain")
    t = chain.tether
    mu = t.wall_density * 3.141592653589793 * t.outer_diameter**2 / 4
    area = 3.141592653589793 * t.outer_diameter**2 / 4
    assert mu == pytest.approx(0.05, rel=1e-3)
    strain = mu * chain.environment.gravity * t.length / (t.youngs_modulus * area)
    assert strain == pytest.approx(1e-4, rel=0.01)
    assert chain.top.kind.value == "pinned" and chain.base.kind.value == "free"

    v = load_scenario("vhatb")
    # below the ~21.4 km still-air limit of the VHATB default set; the exact value is the
    # target-altitude solver's, checked in tests/solvers/test_steady.py
    assert 20000.0 < v.tether.length < 21400.0
    assert v.balloon.diameter == 315.0
    assert v.environment.wind.profile == "table"
    assert v.environment.wind.file == "wind/vhatb-design.csv"
    (gust,) = v.environment.gusts
    assert gust.axis.value == "y" and gust.altitude == [10000.0, 14000.0]


def test_load_from_path_sets_source_dir_and_text(tmp_path):
    path = write(tmp_path, MINIMAL)
    s = load_scenario(path)
    assert s.source_dir == tmp_path.resolve()
    assert s.toml_text == MINIMAL
    assert load_scenario(str(path)).model_dump() == s.model_dump()


def test_builtin_text_unknown_name():
    with pytest.raises(ScenarioError) as excinfo:
        builtin_text("nope")
    assert "vhatb" in str(excinfo.value)


# --------------------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    "edit, expected",
    [
        # unknown key, top level: the allowed keys are listed
        (("name = \"mini\"", "name = \"mini\"\ncolour = \"red\""),
         ["colour", "unknown key", "tether", "simulation"]),
        # unknown key, nested
        (("length = 10.0", "length = 10.0\ncolour = \"red\""),
         ["tether.colour", "unknown key", "outer_diameter", "wall_density"]),
        # wrong type
        (("length = 10.0", "length = \"long\""), ["tether.length", "'long'", "must be a number"]),
        # out of range
        (("length = 10.0", "length = 10.0\nelements = 0"), ["tether.elements = 0", "must be >= 1"]),
        (("length = 10.0", "length = -3.0"), ["tether.length = -3.0", "must be >= 0.001 and <= 100000"]),
        # bad enum: the allowed values are listed
        (("name = \"mini\"", "name = \"mini\"\n[environment]\natmosphere = \"mars\""),
         ["environment.atmosphere = 'mars'", "'ussa1976'", "'constant'"]),
        (("length = 10.0", "length = 10.0\nmodel = \"elastic\""),
         ["tether.model = 'elastic'", "'extensible'", "'inextensible'"]),
        # inner diameter not below the outer one
        (("length = 10.0", "length = 10.0\ninner_diameter = 0.02"),
         ["tether.inner_diameter = 0.02", "outer_diameter = 0.01"]),
        # prescribed base without motion
        (("name = \"mini\"", "name = \"mini\"\n[base]\nkind = \"prescribed\""),
         ["base.kind = 'prescribed'", "[base.motion]"]),
        # balloon table missing for a balloon top
        (("[balloon]\ndiameter = 2.0\nenvelope_mass = 0.5\n", ""), ["top.kind = 'balloon'", "[balloon]"]),
        # wrong wind profile (a discriminated table)
        (("name = \"mini\"", "name = \"mini\"\n[environment.wind]\nprofile = \"gale\""),
         ["environment.wind.profile = 'gale'", "'uniform'", "'power'", "'table'"]),
        # missing required key in a wind branch
        (("name = \"mini\"", "name = \"mini\"\n[environment.wind]\nprofile = \"power\""),
         ["environment.wind.reference_speed", "missing", "profile = 'power'"]),
        # vector of the wrong length
        (("name = \"mini\"", "name = \"mini\"\n[base]\nposition = [0.0, 0.0]"),
         ["base.position = [0.0, 0.0]", "exactly 3"]),
        # list entries are named by index
        (("name = \"mini\"", "name = \"mini\"\n[[environment.gusts]]\namplitude = 1.0\nshape = \"square\""),
         ["environment.gusts[0].shape = 'square'", "'one-minus-cosine'"]),
        # not a table
        (("[tether]\n", "tether = 5\n[tetherx]\n"), ["tether = 5", "must be a table"]),
    ],
)
def test_bad_input_names_key_value_and_allowed(tmp_path, edit, expected):
    old, new = edit
    assert old in MINIMAL
    path = write(tmp_path, MINIMAL.replace(old, new, 1))
    with pytest.raises(ScenarioError) as excinfo:
        load_scenario(path)
    text = problems_of(excinfo)
    for piece in expected:
        assert piece in text, f"{piece!r} not in:\n{text}"
    assert str(path) in str(excinfo.value)  # the headline names the file


def test_several_problems_are_all_reported(tmp_path):
    bad = MINIMAL.replace("length = 10.0", "length = -1.0\nelements = 0\ncolour = 1")
    with pytest.raises(ScenarioError) as excinfo:
        load_scenario(write(tmp_path, bad))
    assert len(excinfo.value.problems) == 3


def test_toml_syntax_error_names_file_and_line(tmp_path):
    bad = MINIMAL.replace("wall_density = 1000.0", "wall_density = = 1000.0")
    lineno = bad.splitlines().index("wall_density = = 1000.0") + 1
    path = write(tmp_path, bad)
    with pytest.raises(ScenarioError) as excinfo:
        load_scenario(path)
    msg = str(excinfo.value)
    assert str(path) in msg and f"line {lineno}" in msg and "syntax" in msg


def test_missing_file_names_path_and_builtins(tmp_path):
    path = tmp_path / "nowhere.toml"
    with pytest.raises(ScenarioError) as excinfo:
        load_scenario(path)
    msg = str(excinfo.value)
    assert str(path) in msg and "not found" in msg
    for name in BUILTINS:
        assert name in msg


def test_directory_is_not_a_scenario(tmp_path):
    with pytest.raises(ScenarioError, match="directory"):
        load_scenario(tmp_path)


# --------------------------------------------------------------------------- overrides
def test_overrides_apply():
    s = load_scenario(
        "vhatb",
        {
            "simulation.duration": 60.0,
            "tether.elements": 10,
            "environment.gusts[0].amplitude": 5.0,
            "environment.gusts.0.start": 10.0,
            "base.position": [1.0, 0.0, 0.0],
        },
    )
    assert s.simulation.duration == 60.0
    assert s.tether.elements == 10
    assert s.environment.gusts[0].amplitude == 5.0
    assert s.environment.gusts[0].start == 10.0
    assert s.base.position == [1.0, 0.0, 0.0]
    assert load_scenario("vhatb").simulation.duration == 1800.0  # the built-in is untouched


def test_override_can_create_a_table():
    s = load_scenario("lab-balloon", {"environment.temperature_offset": 10.0})
    assert s.environment.temperature_offset == 10.0


@pytest.mark.parametrize(
    "overrides, expected",
    [
        ({"tether.colour": "red"}, ["tether.colour", "unknown key", "outer_diameter"]),
        ({"colour": 1}, ["colour", "unknown key"]),
        ({"simulation.durationn": 60.0}, ["simulation.durationn", "unknown key", "duration"]),
        ({"tether.elements": 0}, ["tether.elements = 0", ">= 1"]),
        ({"tether.length.x": 1.0}, ["tether.length.x", "not a table"]),
        ({"environment.gusts[4].amplitude": 1.0}, ["environment.gusts[4].amplitude", "out of range"]),
        ({"tether..length": 1.0}, ["tether..length", "not a dotted key"]),
    ],
)
def test_bad_overrides_fail(overrides, expected):
    with pytest.raises(ScenarioError) as excinfo:
        load_scenario("vhatb", overrides)
    text = problems_of(excinfo)
    for piece in expected:
        assert piece in text, f"{piece!r} not in:\n{text}"


@pytest.mark.parametrize(
    "item, key, value",
    [
        ("tether.elements=10", "tether.elements", 10),
        ("simulation.duration = 60", "simulation.duration", 60),
        ("tether.bending=false", "tether.bending", False),
        ("base.position=[0, 1, 2.5]", "base.position", [0, 1, 2.5]),
        ("simulation.initial=vertical", "simulation.initial", "vertical"),
        ('name="my run"', "name", "my run"),
    ],
)
def test_parse_override(item, key, value):
    assert parse_override(item) == (key, value)


def test_parse_override_needs_equals():
    with pytest.raises(ScenarioError, match="KEY=VALUE"):
        parse_override("tether.elements")


# --------------------------------------------------------------------------- names, strict numbers, rounds
@pytest.mark.parametrize("name", ["../../escaped", "/tmp/abs", "", "a\x00b", ".hidden", "a/b", "x" * 101])
def test_unsafe_names_are_refused(name):
    with pytest.raises(ScenarioError) as info:
        load_scenario("lab-balloon", {"name": name})
    assert "name = " in problems_of(info) and "file stem" in problems_of(info)


@pytest.mark.parametrize("key, value, expected", [
    ("tether.length", float("inf"), "must be a finite number, >= 0.001 and <= 100000"),
    ("environment.wind.speed", float("inf"), "must be a finite number, >= 0 and <= 340"),
    ("tether.length", 1e308, "must be >= 0.001 and <= 100000"),
    ("simulation.duration", float("inf"), "must be a finite number"),
    ("simulation.duration", 1e12, "<= 1e+07"),
    ("simulation.atol_position", 1e-300, ">= 1e-15"),
    ("tether.length", True, "tether.length = true: must be a number"),
    ("tether.elements", True, "tether.elements = true: must be an integer"),
    ("tether.length", "2.0", "tether.length = '2.0': must be a number"),
    ("environment.gravity", 1e308, "environment.gravity = 1e+308: must be >= 0.001 and <= 100"),
    ("environment.gusts", [{"amplitude": float("nan")}], "environment.gusts[0].amplitude = nan"),
    ("base.position", [0.0, 0.0, float("inf")], "base.position[2] = inf"),
    ("tether.buoyancy", 1, "tether.buoyancy = 1: must be true or false"),
])
def test_values_outside_the_physics_are_refused(key, value, expected):
    with pytest.raises(ScenarioError) as info:
        load_scenario("lab-balloon", {key: value})
    assert expected in problems_of(info)


def test_too_many_stored_samples_are_refused():
    with pytest.raises(ScenarioError) as info:
        load_scenario("lab-balloon", {"simulation.duration": 1e7, "simulation.output_interval": 1e-3})
    assert "output_interval" in problems_of(info) and "at most" in problems_of(info)


def test_field_and_cross_field_errors_arrive_together():
    """One validation reports the bad field, the table's cross-field check on its good fields
    and the scenario-level check: no rounds."""
    with pytest.raises(ScenarioError) as info:
        load_scenario("lab-balloon", {"tether.length": -1.0, "tether.inner_diameter": 1.0,
                                      "top.kind": "pinned"})
    text = problems_of(info)
    assert "tether.length = -1.0" in text
    assert "tether.inner_diameter = 1.0 must be smaller than outer_diameter" in text
    assert "top.kind = 'pinned' needs position" in text
    assert "[balloon] is given but top.kind = 'pinned'" in text


def test_deep_toml_nesting_is_a_scenario_error(tmp_path):
    deep = "a = " + "[" * 50_000 + "]" * 50_000 + "\n"
    with pytest.raises(ScenarioError, match="nested"):
        load_scenario(write(tmp_path, MINIMAL + deep))
    with pytest.raises(ScenarioError, match="nested"):
        parse_override("tether.length=" + "[" * 50_000 + "]" * 50_000)


def test_syntax_errors_do_not_echo_the_file(tmp_path):
    with pytest.raises(ScenarioError) as info:
        load_scenario(write(tmp_path, "root:x:0:0:s3cr3t\n"))
    assert "s3cr3t" not in str(info.value) and "line 1" in str(info.value)


@pytest.mark.parametrize("call, kind, expected", [
    (lambda: load_scenario(42), TypeError, "source must be"),
    (lambda: load_scenario("lab-balloon", "tether.length=3"), TypeError, "overrides must be a mapping"),
    (lambda: load_scenario("lab-balloon", {3: 1.0}), ScenarioError, "override key must be a string"),
    (lambda: load_scenario("lab-balloon", {"tether..length": 1.0}), ScenarioError, "not a dotted key"),
    (lambda: load_scenario("a\x00b"), ScenarioError, "NUL"),
    (lambda: loads_scenario(b"name = 'x'"), TypeError, "text must be a str"),
    (lambda: __import__("tetherdyn.analysis.steady_report", fromlist=["steady_state"]).steady_state(42),
     TypeError, "source must be"),
    (lambda: __import__("tetherdyn.solvers.linearize", fromlist=["linearize"]).linearize([1, 2]), TypeError,
     "source must be"),
    (lambda: __import__("tetherdyn").simulate(42), TypeError, "source must be"),
])
def test_api_misuse_gives_clear_errors(call, kind, expected):
    with pytest.raises(kind, match=expected):
        call()
