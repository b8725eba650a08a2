"""Wind: steady profiles, gust shapes and bands, kernels vs vectorised methods, CSV tables."""
import math

import numpy as np
import pytest

from tetherdyn.environment import (
    WIND_POWER,
    WIND_TABLE,
    builtin_wind_tables,
    steady_wind,
    wind_acceleration,
    wind_velocity,
)
from tetherdyn.model.environment import wind_field_of
from tetherdyn.scenarios.schema.environment import Environment, Gust, PowerLawWind, TableWind, UniformWind

# the synthetic design-wind stand-in of the VHATB default set (km, m/s), extended to 30 km with 12 m/s.
DESIGN_KM = np.array([0, 2, 6, 10, 12, 14, 16, 18, 20, 22, 25, 30], dtype=float)
DESIGN_SPEED = np.array([10, 12, 25, 45, 50, 40, 25, 12, 5, 6, 10, 12], dtype=float)


def table_field(file, **env):
    table = TableWind(profile="table", file=file)
    return wind_field_of(Environment(wind=table, **env))


def gust_field(**gust):
    return wind_field_of(Environment(gusts=[Gust(**gust)]))


def write_csv(tmp_path, text, name="w.csv"):
    path = tmp_path / name
    path.write_text(text)
    return path


# --------------------------------------------------------------------------- steady profiles
def test_design_table_at_and_between_knots():
    wind = table_field("vhatb-design")
    np.testing.assert_allclose(wind.table[:, 0], DESIGN_KM * 1000.0)
    np.testing.assert_allclose(wind.steady(DESIGN_KM * 1000.0)[:, 0], DESIGN_SPEED, rtol=1e-14)
    z = np.linspace(0.0, 30000.0, 577)
    u = wind.steady(z)
    np.testing.assert_allclose(u[:, 0], np.interp(z, DESIGN_KM * 1000.0, DESIGN_SPEED), rtol=1e-12)
    np.testing.assert_array_equal(u[:, 1:], 0.0)
    assert wind.steady(11000.0)[0, 0] == pytest.approx(47.5)
    assert wind.steady(19500.0)[0, 0] == pytest.approx(6.75)


def test_table_constant_beyond_ends():
    wind = table_field("wind/vhatb-design.csv")
    np.testing.assert_allclose(wind.steady([-500.0, -1e4])[:, 0], 10.0)
    np.testing.assert_allclose(wind.steady([30000.0, 45000.0, 1e6])[:, 0], 12.0)


def test_veering_table_direction_and_speed():
    veer, design = table_field("vhatb-veering"), table_field("vhatb-design")
    z = np.linspace(-1000.0, 35000.0, 721)
    u = veer.steady(z)
    speed = np.hypot(u[:, 0], u[:, 1])
    np.testing.assert_allclose(speed, design.steady(z)[:, 0], rtol=1e-12)
    direction = np.degrees(np.arctan2(u[:, 1], u[:, 0]))
    np.testing.assert_allclose(direction[z <= 10000.0], 60.0, atol=1e-12)
    np.testing.assert_allclose(direction[z >= 20000.0], 0.0, atol=1e-12)
    between = direction[(z >= 10000.0) & (z <= 20000.0)]
    assert np.all(np.diff(between) <= 1e-12)
    assert veer.steady(15000.0)[0] == pytest.approx(
        [32.5 * math.cos(math.radians(30.0)), 32.5 * math.sin(math.radians(30.0)), 0.0]
    )


def test_uniform_wind_direction():
    wind = wind_field_of(
        Environment(wind=UniformWind(profile="uniform", speed=8.0, direction_deg=30.0))
    )
    assert wind.spec[0] == WIND_TABLE and wind.table.shape == (1, 3)
    expected = [[8 * math.sqrt(3) / 2, 4.0, 0.0]] * 3
    np.testing.assert_allclose(wind.steady([-10.0, 0.0, 20000.0]), expected)


def test_power_law():
    wind = wind_field_of(
        Environment(wind=PowerLawWind(profile="power", reference_speed=12.0,
                                      reference_altitude=50.0, exponent=0.2, direction_deg=-90.0))
    )
    assert wind.spec[0] == WIND_POWER
    z = np.array([-5.0, 0.0, 1.0, 50.0, 400.0, 8000.0])
    expected = np.where(z > 0, 12.0 * (np.maximum(z, 1e-300) / 50.0) ** 0.2, 0.0)
    u = wind.steady(z)
    np.testing.assert_allclose(u[:, 1], -expected, rtol=1e-14)
    np.testing.assert_allclose(u[:, 0], 0.0, atol=1e-12)
    np.testing.assert_array_equal(u[:, 2], 0.0)
    assert u[3, 1] == pytest.approx(-12.0)


def test_scale_multiplies_steady_part_only():
    env = dict(gusts=[Gust(shape="step", amplitude=3.0, start=0.0, duration=1.0)])
    base = table_field("vhatb-design", **env)
    scaled_env = table_field("vhatb-design", wind_scale=0.5, **env)
    z = np.array([0.0, 12000.0, 20000.0])
    np.testing.assert_allclose(scaled_env.steady(z), 0.5 * base.steady(z))
    np.testing.assert_allclose(scaled_env.velocity(z, 10.0)[:, 0], 0.5 * base.steady(z)[:, 0] + 3.0)
    twice = base.scaled(2.0)
    np.testing.assert_allclose(twice.velocity(z, 10.0)[:, 0], 2.0 * base.steady(z)[:, 0] + 3.0)
    np.testing.assert_allclose(twice.scaled(0.25).steady(z), 0.5 * base.steady(z))
    assert base.spec[1] == 1.0  # copies, not views


def test_without_gusts():
    wind = table_field("vhatb-design", gusts=[Gust(amplitude=5.0, start=0.0, duration=10.0)])
    calm = wind.without_gusts()
    assert calm.gusts.shape == (0, 8) and wind.gusts.shape == (1, 8)
    np.testing.assert_array_equal(calm.velocity([100.0], 5.0), wind.steady([100.0]))
    np.testing.assert_array_equal(calm.acceleration([100.0], 5.0), 0.0)


def test_rotation_symmetry(tmp_path):
    veer = table_field("vhatb-veering")
    rows = ["altitude_m,speed_m_s,direction_deg"]
    rows += [f"{a},{s},{math.degrees(d) + 90.0}" for a, s, d in veer.table]
    turned_env = Environment(
        wind=TableWind(profile="table", file="turned.csv"),
        gusts=[Gust(axis="y", amplitude=4.0, start=1.0, duration=20.0)],
    )
    write_csv(tmp_path, "\n".join(rows) + "\n", "turned.csv")
    turned = wind_field_of(turned_env, base_dir=tmp_path)
    plain = wind_field_of(
        Environment(wind=TableWind(profile="table", file="vhatb-veering"),
                    gusts=[Gust(axis="x", amplitude=4.0, start=1.0, duration=20.0)])
    )
    z, t = np.linspace(0.0, 30000.0, 121), 7.0
    rot = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # +90 deg about z
    np.testing.assert_allclose(turned.velocity(z, t), plain.velocity(z, t) @ rot.T, atol=1e-12)
    np.testing.assert_allclose(turned.acceleration(z, t), plain.acceleration(z, t) @ rot.T,
                               atol=1e-15)


# --------------------------------------------------------------------------- gusts
A, T0, D = 6.0, 10.0, 40.0


def gust_x(shape, t):
    return gust_field(shape=shape, amplitude=A, start=T0, duration=D).velocity([500.0], t)[:, 0]


def test_one_minus_cosine_shape():
    t = np.array([0.0, T0, T0 + D / 4, T0 + D / 2, T0 + 3 * D / 4, T0 + D, T0 + D + 1.0, 1e4])
    expected = [0, 0, A / 2, A, A / 2, 0, 0, 0]
    np.testing.assert_allclose(gust_x("one-minus-cosine", t), expected, atol=1e-12)


def test_step_shape():
    t = np.array([0.0, T0, T0 + D / 2, T0 + D, T0 + D + 1.0, 1e4])
    np.testing.assert_allclose(gust_x("step", t), [0, 0, A / 2, A, A, A], atol=1e-12)
    s = 0.25
    assert gust_x("step", T0 + s * D)[0] == pytest.approx(A / 2 * (1 - math.cos(math.pi * s)))


def test_ramp_shape():
    t = np.array([0.0, T0, T0 + D / 4, T0 + D / 2, T0 + D, T0 + D + 1.0, 1e4])
    np.testing.assert_allclose(gust_x("ramp", t), [0, 0, A / 4, A / 2, A, A, A], atol=1e-12)


@pytest.mark.parametrize("axis, k", [("x", 0), ("y", 1), ("z", 2)])
def test_gust_axis(axis, k):
    wind = gust_field(axis=axis, amplitude=-2.0, start=0.0, duration=10.0)
    u = wind.velocity([0.0, 1e3, 2e4], 5.0)
    expected = np.zeros((3, 3))
    expected[:, k] = -2.0  # no band: every altitude
    np.testing.assert_allclose(u, expected, atol=1e-14)


def test_sharp_band():
    wind = gust_field(shape="step", amplitude=A, start=0.0, duration=1.0, altitude=[1000.0, 2000.0])
    z = np.array([999.999, 1000.0, 1500.0, 2000.0, 2000.001])
    np.testing.assert_allclose(wind.velocity(z, 5.0)[:, 0], [0, A, A, A, 0])


def test_tapered_band_values_and_continuity():
    lo, hi, taper = 1000.0, 2000.0, 200.0
    wind = gust_field(shape="step", amplitude=A, start=0.0, duration=1.0,
                      altitude=[lo, hi], taper=taper)
    z = np.array([lo - taper - 1, lo - taper, lo - taper / 2, lo, 1500.0, hi, hi + taper / 4,
                  hi + taper, hi + 1e4])
    factor = [0, 0, 0.5, 1, 1, 1, 0.5 * (1 + math.cos(math.pi / 4)), 0, 0]
    np.testing.assert_allclose(wind.velocity(z, 5.0)[:, 0], A * np.array(factor), atol=1e-12)
    fine = np.linspace(lo - 2 * taper, hi + 2 * taper, 20001)
    u = wind.velocity(fine, 5.0)[:, 0]
    step = fine[1] - fine[0]
    # a cosine taper's slope is at most pi A / (2 taper)
    assert np.max(np.abs(np.diff(u))) <= math.pi * A / (2 * taper) * step * (1 + 1e-9)


def test_acceleration_matches_finite_difference():
    gusts = [
        Gust(shape="one-minus-cosine", axis="x", amplitude=5.0, start=3.0, duration=20.0,
             altitude=[500.0, 3000.0], taper=300.0),
        Gust(shape="step", axis="y", amplitude=-2.0, start=1.0, duration=15.0),
        Gust(shape="ramp", axis="z", amplitude=1.5, start=0.0, duration=30.0, altitude=[0.0, 1e4]),
    ]
    wind = wind_field_of(
        Environment(wind=TableWind(profile="table", file="vhatb-veering"), gusts=gusts)
    )
    out = np.empty(3)
    up, down = np.empty(3), np.empty(3)
    h = 1e-4
    for z in (300.0, 600.0, 2000.0, 3100.0, 15000.0):
        for t in (0.5, 2.0, 5.0, 8.0, 12.5, 17.0, 22.0, 29.0, 40.0):
            wind_acceleration(z, t, wind.gusts, out)
            wind_velocity(z, t + h, wind.spec, wind.table, wind.gusts, up)
            wind_velocity(z, t - h, wind.spec, wind.table, wind.gusts, down)
            np.testing.assert_allclose(out, (up - down) / (2 * h), rtol=1e-6, atol=1e-8)
    wind_acceleration(2000.0, 8.0, wind.gusts, out)
    assert np.all(out != 0.0)  # every gust is active there: the test exercises all three


def test_vectorised_methods_equal_kernels():
    gusts = [Gust(amplitude=4.0, start=2.0, duration=10.0, altitude=[1e3, 5e3], taper=500.0),
             Gust(shape="ramp", axis="y", amplitude=1.0, start=0.0, duration=8.0)]
    wind = wind_field_of(
        Environment(wind=TableWind(profile="table", file="vhatb-veering"), gusts=gusts,
                    wind_scale=1.3)
    )
    rng = np.random.default_rng(1)
    z, t = rng.uniform(-500.0, 31000.0, 50), rng.uniform(0.0, 15.0, 50)
    vel, acc, steady = wind.velocity(z, t), wind.acceleration(z, t), wind.steady(z)
    out = np.empty(3)
    for k in range(z.size):
        wind_velocity(z[k], t[k], wind.spec, wind.table, wind.gusts, out)
        np.testing.assert_array_equal(vel[k], out)
        wind_acceleration(z[k], t[k], wind.gusts, out)
        np.testing.assert_array_equal(acc[k], out)
        steady_wind(z[k], wind.spec, wind.table, out)
        np.testing.assert_array_equal(steady[k], out)
    assert wind.velocity(z[:3], 4.0).shape == (3, 3)
    assert wind.velocity(1000.0, t[:4]).shape == (4, 3)


# --------------------------------------------------------------------------- CSV tables
def test_builtin_tables_listed():
    assert {"vhatb-design", "vhatb-veering"} <= set(builtin_wind_tables())


def test_csv_relative_to_base_dir_optional_direction_and_comments(tmp_path):
    write_csv(tmp_path, "# a comment\naltitude_m, speed_m_s\n\n0,1\n  # another\n100,3\n")
    env = Environment(wind=TableWind(profile="table", file="w.csv"))
    wind = wind_field_of(env, base_dir=tmp_path)
    np.testing.assert_allclose(wind.table, [[0, 1, 0], [100, 3, 0]])
    np.testing.assert_allclose(wind.steady([50.0])[0], [2.0, 0.0, 0.0])


def test_csv_relative_to_current_directory_and_overriding_builtin(tmp_path, monkeypatch):
    write_csv(tmp_path, "altitude_m,speed_m_s,direction_deg\n0,7,90\n", "vhatb-design.csv")
    monkeypatch.chdir(tmp_path)
    local = table_field("vhatb-design.csv")  # a file that exists wins over the built-in
    np.testing.assert_allclose(local.steady([0.0])[0], [0.0, 7.0, 0.0], atol=1e-14)
    assert table_field("vhatb-veering").table.shape[0] == 17  # built-in still found


def test_missing_file():
    with pytest.raises(FileNotFoundError, match="no-such-profile"):
        table_field("no-such-profile")


@pytest.mark.parametrize(
    "text, message",
    [
        ("altitude_m,direction_deg\n0,1\n", "missing.*speed_m_s"),
        ("altitude_m,speed_m_s,dir\n0,1,0\n", "unknown.*dir"),
        ("altitude_m,speed_m_s\n", "no data rows"),
        ("altitude_m,speed_m_s\n0,1\n200,2\n100,3\n", "line 4.*strictly increasing"),
        ("altitude_m,speed_m_s\n0,1\n0,2\n", "line 3.*strictly increasing"),
        ("altitude_m,speed_m_s\n0,1\n10,-2\n", "line 3.*negative speed"),
        ("altitude_m,speed_m_s\n0,fast\n", "line 2.*not a number"),
        ("altitude_m,speed_m_s\n0,1,5\n", "line 2.*3 values for 2 columns"),
        ("altitude_m,speed_m_s\n0,nan\n", "non-finite"),
        ("# only a comment\n", "empty"),
    ],
)
def test_csv_errors(tmp_path, text, message):
    write_csv(tmp_path, text, "bad.csv")
    env = Environment(wind=TableWind(profile="table", file="bad.csv"))
    with pytest.raises(ValueError, match=message) as error:
        wind_field_of(env, base_dir=tmp_path)
    assert "bad.csv" in str(error.value)
