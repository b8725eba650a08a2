"""USSA-1976 atmosphere: reference values, layer continuity, offsets, constant kind."""
import math

import ambiance
import numpy as np
import pytest

from tetherdyn.environment import ATM_CONSTANT, ATM_USSA1976, Atmosphere, air_density, ussa1976
from tetherdyn.model.environment import atmosphere_of
from tetherdyn.scenarios.schema.environment import Environment

R0 = 6356766.0


def test_against_ambiance_0_to_30_km():
    # ambiance implements ICAO 1993, numerically the USSA-1976 below 32 km.
    z = np.linspace(0.0, 30000.0, 301)
    ref = ambiance.Atmosphere(z)
    atm = Atmosphere()
    np.testing.assert_allclose(atm.temperature(z), ref.temperature, rtol=1e-5)
    np.testing.assert_allclose(atm.pressure(z), ref.pressure, rtol=1e-5)
    np.testing.assert_allclose(atm.density(z), ref.density, rtol=1e-5)
    np.testing.assert_allclose(atm.dynamic_viscosity(z), ref.dynamic_viscosity, rtol=1e-5)
    np.testing.assert_allclose(atm.speed_of_sound(z), ref.speed_of_sound, rtol=1e-5)


def test_against_ambiance_below_sea_level_and_to_80_km():
    z = np.concatenate([np.linspace(-5000.0, 0.0, 11), np.linspace(30000.0, 80000.0, 51)])
    ref = ambiance.Atmosphere(z)
    atm = Atmosphere()
    np.testing.assert_allclose(atm.temperature(z), ref.temperature, rtol=1e-5)
    np.testing.assert_allclose(atm.pressure(z), ref.pressure, rtol=2e-5)
    np.testing.assert_allclose(atm.density(z), ref.density, rtol=2e-5)


# US Standard Atmosphere 1976 point table, geometric altitude: z [km], T [K], p [Pa], rho [kg/m^3],
# as printed; each value must agree to half a unit in its last printed digit or to the
# 5e-6 relative spread of the implementations the table was computed with.
POINTS = [
    ("0", "288.150", "101325", "1.22500"),
    ("5", "255.676", "54048.3", "0.73643"),
    ("10", "223.252", "26499.9", "0.41351"),
    ("11", "216.774", "22700.0", "0.36480"),
    ("12", "216.650", "19399.5", "0.31194"),
    ("15", "216.650", "12111.8", "0.19476"),
    ("18", "216.650", "7565.2", "0.12165"),
    ("20", "216.650", "5529.3", "0.088910"),
    ("22", "218.574", "4047.5", "0.064510"),
    ("25", "221.552", "2549.2", "0.040084"),
    ("30", "226.509", "1197.0", "0.018410"),
]


def _printed(text):
    """The value of a printed number and half a unit of its last digit."""
    decimals = len(text.split(".")[1]) if "." in text else 0
    return float(text), 0.5 * 10.0**-decimals * (1 + 1e-9)


@pytest.mark.parametrize("z_km, t_ref, p_ref, rho_ref", POINTS)
def test_point_table(z_km, t_ref, p_ref, rho_ref):
    computed = ussa1976(float(z_km) * 1000.0, 0.0)
    for value, printed in zip(computed, (t_ref, p_ref, rho_ref)):
        ref, half_unit = _printed(printed)
        assert abs(value - ref) <= max(half_unit, 5e-6 * ref), (z_km, value, printed)


def test_20_km_is_geometric_not_geopotential():
    rho = Atmosphere().density(20000.0)
    assert rho == pytest.approx(0.088910, rel=1e-5)
    # 0.08803 kg/m^3 is the value at 20 km geopotential (20.063 km geometric).
    assert abs(rho - 0.08803) > 5e-4
    z_geometric = R0 * 20000.0 / (R0 - 20000.0)
    assert Atmosphere().density(z_geometric) == pytest.approx(0.088035, rel=2e-5)


def test_20_km_derived_quantities():
    atm = Atmosphere()
    assert atm.dynamic_viscosity(20000.0) == pytest.approx(1.4216e-5, rel=5e-5)
    assert atm.dynamic_viscosity(0.0) == pytest.approx(1.7894e-5, rel=5e-5)
    assert atm.speed_of_sound(20000.0) == pytest.approx(295.07, abs=0.01)
    assert atm.gas_density("helium", 20000.0) == pytest.approx(0.012286, rel=5e-5)
    assert atm.gas_density("hydrogen", 20000.0) == pytest.approx(0.006188, rel=1e-4)
    net_lift = atm.density(20000.0) - atm.gas_density("helium", 20000.0)
    assert net_lift == pytest.approx(0.07662, rel=1e-4)
    with pytest.raises(ValueError, match="argon"):
        atm.gas_density("argon", 0.0)


def test_isothermal_scale_height():
    # In 11-20 km, p falls by e over R T / g0 = 6342 m of geopotential altitude.
    atm = Atmosphere()
    h1, h2 = 12000.0, 18000.0
    z1, z2 = (R0 * h / (R0 - h) for h in (h1, h2))
    scale = (h2 - h1) / math.log(atm.pressure(z1) / atm.pressure(z2))
    assert scale == pytest.approx(6342.0, abs=1.0)


@pytest.mark.parametrize("h_base", [11000.0, 20000.0, 32000.0, 47000.0, 51000.0, 71000.0])
def test_continuous_at_layer_boundaries(h_base):
    z_b = R0 * h_base / (R0 - h_base)
    below = np.array(ussa1976(z_b - 1e-6, 0.0))
    above = np.array(ussa1976(z_b + 1e-6, 0.0))
    np.testing.assert_allclose(below, above, rtol=1e-9)


def test_top_of_standard_86_km():
    t, p, rho = ussa1976(86000.0, 0.0)
    assert p == pytest.approx(0.37338, rel=1e-4)
    assert rho == pytest.approx(6.958e-6, rel=1e-3)
    assert t == pytest.approx(186.946, abs=0.01)  # molecular-scale temperature


def test_temperature_offset_keeps_pressure():
    z = np.array([0.0, 8000.0, 20000.0, 35000.0])
    std, warm = Atmosphere(), Atmosphere(temperature_offset=15.0)
    np.testing.assert_allclose(warm.temperature(z), std.temperature(z) + 15.0, rtol=1e-14)
    np.testing.assert_allclose(warm.pressure(z), std.pressure(z), rtol=1e-14)
    expected = std.pressure(z) / (287.053 * (std.temperature(z) + 15.0))
    np.testing.assert_allclose(warm.density(z), expected, rtol=2e-6)
    assert warm.density(20000.0) < std.density(20000.0)


def test_constant_kind():
    atm = atmosphere_of(Environment(atmosphere="constant", air_density=1.1))
    z = np.array([-100.0, 0.0, 5000.0, 20000.0])
    np.testing.assert_array_equal(atm.density(z), 1.1)
    np.testing.assert_array_equal(atm.temperature(z), 288.15)
    np.testing.assert_array_equal(atm.pressure(z), 101325.0)
    assert atm.params[0] == ATM_CONSTANT
    assert air_density(20000.0, atm.params) == 1.1


def test_from_environment_and_kernel_agree():
    atm = atmosphere_of(Environment(temperature_offset=-10.0))
    assert atm.params.dtype == np.float64 and atm.params.shape == (3,)
    assert atm.params[0] == ATM_USSA1976 and atm.params[2] == -10.0
    z = np.linspace(-5000.0, 40000.0, 37)
    kernel = [air_density(zi, atm.params) for zi in z]
    np.testing.assert_array_equal(atm.density(z), kernel)
    np.testing.assert_array_equal(atm.density(z), [ussa1976(zi, -10.0)[2] for zi in z])


def test_shapes():
    atm = Atmosphere()
    assert np.ndim(atm.density(1000.0)) == 0
    assert isinstance(float(atm.density(1000.0)), float)
    assert atm.density(np.zeros((2, 3))).shape == (2, 3)


@pytest.mark.parametrize("dT", [0.0, 15.0])
def test_density_gradient_against_central_differences(dT):
    """air_density_and_gradient: the density is air_density's (the same bits), the gradient
    that of central differences of it inside each layer (h = 1 m, error ~ rho''' h^2)."""
    from tetherdyn.environment.atmosphere import air_density_and_gradient

    atm = np.array([ATM_USSA1976, 0.0, dT])
    for z in (-200.0, 500.0, 5000.0, 15000.0, 25000.0, 40000.0, 60000.0, 75000.0):
        rho, drho = air_density_and_gradient(z, atm)
        assert rho == air_density(z, atm)
        fd = (air_density(z + 1.0, atm) - air_density(z - 1.0, atm)) / 2.0
        assert drho == pytest.approx(fd, rel=1e-7)
    assert air_density_and_gradient(3000.0, np.array([ATM_CONSTANT, 1.1, 0.0])) == (1.1, 0.0)
