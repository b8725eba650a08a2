"""Continuous turbulence (environment.turbulence): realised spectra, coherence and variance
against the MIL-F-8785C models within their statistical confidence; the altitude laws against
the fact sheet's table; the closed-form Cholesky factor; reproducibility by seed; the
interpolation kernels' derivatives against central differences."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import integrate, signal, stats

from conftest import assert_close, central
from tetherdyn.environment import turbulence as tb
from tetherdyn.environment.wind import WindField
from tetherdyn.scenarios.loader import load_scenario
from tetherdyn.scenarios.schema.environment import Turbulence

FT = 0.3048


def _spec(**kw) -> Turbulence:
    return Turbulence(**{"ramp": 0.0, **kw})


def _field(spec, z, speed, duration, direction=0.0):
    wind = np.column_stack([speed * np.cos(direction) * np.ones(len(z)),
                            speed * np.sin(direction) * np.ones(len(z))])
    return tb.generate(spec, np.asarray(z, float), wind, duration)


def _target_psd(model, component, f, sigma, scale, speed):
    """The fact sheet's spectra (MIL-F-8785C form), written out here independently."""
    om = 2 * math.pi * f / speed
    if model == "dryden":
        x = (scale * om) ** 2
        phi = (sigma**2 * 2 * scale / math.pi / (1 + x) if component == 0 else
               sigma**2 * scale / math.pi * (1 + 3 * x) / (1 + x) ** 2)
    else:
        x = (1.339 * scale * om) ** 2
        phi = (sigma**2 * 2 * scale / math.pi / (1 + x) ** (5 / 6) if component == 0 else
               sigma**2 * scale / math.pi * (1 + 8 / 3 * x) / (1 + x) ** (11 / 6))
    return 2 * math.pi / speed * phi


@pytest.mark.parametrize("model", ["von_karman", "dryden"])
@pytest.mark.parametrize("component", [0, 1, 2])
def test_spatial_spectra_integrate_to_the_variance(model, component):
    """int Phi dOmega = sigma^2; to 2e-5 for von Karman, whose MIL constant 1.339 rounds the
    exact (2 / pi) int_0^inf (1 + x^2)^(-5/6) dx = sqrt(pi) Gamma(1/3) / (pi Gamma(5/6))
    = 1.33899."""
    val, _ = integrate.quad(lambda om: tb.spatial_psd(model, component, om, 2.0, 500.0),
                            0, np.inf, limit=400)
    assert abs(val / 4.0 - 1.0) < (2e-5 if model == "von_karman" else 1e-9)


def test_intensity_law_against_the_fact_sheet_table():
    """MIL-F-8785C Fig. 7 values interpolated in SI by the fact sheet (sec. 5.2), and the
    low-altitude law worked by hand at 100 ft with W_20 = 45 kt."""
    sig, scale = tb.intensity_and_scale(_spec(), [5000.0, 12000.0, 15000.0, 20000.0])
    assert np.allclose(sig[:, 0], [6.65, 4.76, 4.22, 2.38], atol=0.006)
    assert np.all(sig[:, 0] == sig[:, 2]) and np.all(scale == 2500 * FT)
    mod, _ = tb.intensity_and_scale(_spec(probability_of_exceedance=1e-3), [12000.0, 20000.0])
    assert np.allclose(mod[:, 0], [1.42, 0.0], atol=0.006)
    dry = tb.intensity_and_scale(_spec(model="dryden"), [12000.0])[1]
    assert np.allclose(dry, 533.4, atol=0.05)
    sig, scale = tb.intensity_and_scale(_spec(), [100 * FT])
    sw = 0.1 * 45 * 0.514444
    base = 0.177 + 0.000823 * 100
    assert np.allclose(sig[0], [sw / base**0.4, sw / base**0.4, sw])
    assert np.allclose(scale[0], np.array([100 / base**1.2, 100 / base**1.2, 100]) * FT)
    # continuous through the blend between 1000 and 2000 ft
    z = np.linspace(900, 2100, 241) * FT
    sig, scale = tb.intensity_and_scale(_spec(), z)
    assert np.max(np.abs(np.diff(sig, axis=0))) < 0.05 and np.max(np.abs(np.diff(scale, axis=0))) < 10


@pytest.mark.parametrize("model", ["von_karman", "dryden"])
def test_realised_psd_within_the_chi_square_band(model):
    """Welch estimates (Hann, 50 % overlap) of the three components at 12 km against the
    target; each bin inside the chi-square band of its equivalent degrees of freedom (Welch
    1967: nu = 2K / (1 + 2 c^2), c = 0.167 for Hann at 50 %) at a Bonferroni-corrected 1e-3."""
    spec = _spec(model=model, seed=4)
    speed = 30.0
    fld = _field(spec, [11990.0, 12000.0, 12010.0], speed, 20000.0)
    dt = fld.times[1]
    nper = 2048
    sigma, scale = tb.intensity_and_scale(spec, [12000.0])
    for c in range(3):
        x = fld.values[:-1, 1, c] if c != 1 else fld.values[:-1, 1, 1]
        f, pxx = signal.welch(x, fs=1 / dt, nperseg=nper)
        segments = (x.size - nper // 2) // (nper // 2)
        nu = 2 * segments / (1 + 2 * 0.167**2)
        keep = (f > 4 / (nper * dt)) & (f < spec.cutoff_frequency - 4 / (nper * dt))
        ratio = pxx[keep] / _target_psd(model, c, f[keep], sigma[0, c], scale[0, c], speed)
        alpha = 1e-3 / keep.sum()
        lo, hi = stats.chi2.ppf([alpha / 2, 1 - alpha / 2], nu) / nu
        assert lo < ratio.min() and ratio.max() < hi, (c, ratio.min(), ratio.max(), lo, hi)
        assert abs(ratio.mean() - 1) < 0.05


@pytest.mark.parametrize("kind", ["davenport", "iec"])
def test_coherence_between_two_altitudes(kind):
    """Magnitude-squared coherence (Welch) of u at two altitudes 20 m apart against coh^2 of
    the model, within 4 standard errors (Bendat and Piersol: sqrt(2) (1 - g^2) / (|g| sqrt n))
    plus the estimator's bias (1 - g^2)^2 / n."""
    spec = _spec(coherence=kind, seed=9)
    speed, dz = 12.0, 20.0
    fld = _field(spec, [12000.0, 12000.0 + dz], speed, 40000.0)
    dt = fld.times[1]
    nper = 2048
    f, msc = signal.coherence(fld.values[:-1, 0, 0], fld.values[:-1, 1, 0], fs=1 / dt,
                              nperseg=nper)
    n = 2 * fld.values.shape[0] // nper - 1
    if kind == "davenport":
        g = np.exp(-10.0 * f * dz / speed)
    else:
        g = np.exp(-12 * np.sqrt((f * dz / speed) ** 2 + (0.12 * dz / 340.2) ** 2))
    keep = (f > 0.003) & (g**2 > 0.05)
    assert keep.sum() > 10
    err = np.sqrt(2) * (1 - g[keep] ** 2) / (g[keep] * np.sqrt(n))
    bias = (1 - g[keep] ** 2) ** 2 / n
    assert np.all(np.abs(msc[keep] - g[keep] ** 2) < 4 * err * g[keep] ** 2 + bias)
    assert abs(np.mean(msc[keep] - g[keep] ** 2)) < 0.03
    # the model's matrix form agrees with the closed forms for a uniform wind
    coh = tb.coherence(spec, f[keep], np.array([0.0, dz]), np.full(2, speed))[:, 0, 1]
    assert np.allclose(coh, g[keep])


def test_closed_form_cholesky_factor_equals_numpy():
    """The recursion the generator applies is the Cholesky factor of the coherence matrix,
    here for a wind that changes with altitude (the decay coordinate s = int a dz)."""
    spec = _spec()
    z = np.linspace(0.0, 3000.0, 9)
    speed = np.linspace(5.0, 40.0, 9)
    f = np.array([0.003, 0.05, 0.4])
    coh = tb.coherence(spec, f, z, speed)
    s = tb._decay_coordinate(spec, f[:, None], z, speed)
    rho = np.exp(-np.diff(s, axis=1))
    chol = tb.correlate(np.broadcast_to(np.eye(9), (3, 9, 9)).copy(), rho)  # rows: altitudes
    for k in range(3):
        assert np.allclose(chol[k] @ chol[k].T, coh[k], atol=1e-12)
        assert np.allclose(chol[k], np.linalg.cholesky(coh[k]), atol=1e-12)


def test_variance_by_altitude_against_the_intensity_law():
    """Realised variance of each component against the variance the law puts below the
    cut-off (int_0^fc S df by quadrature, and at least 95 % of sigma^2 above the boundary
    layer; the cut-off loses the rest), within 4 standard errors of the synthesis (sqrt(sum (S_k df)^2))."""
    spec = _spec(seed=2)
    speed = 20.0
    z = np.array([60.0, 450.0, 5000.0, 12000.0, 20000.0])
    sigma, scale = tb.intensity_and_scale(spec, z)
    for zi, sig, sca in zip(z, sigma, scale):
        fld = _field(spec, [zi, zi + 1.0], speed, 30000.0)
        var = fld.values[:-1, 0].var(axis=0)
        period = fld.times[-1]
        fk = np.arange(1, int(spec.cutoff_frequency * period) + 1) / period
        for c in range(3):
            sk = _target_psd(spec.model, c, fk, sig[c], sca[c], speed) / period
            below, _ = integrate.quad(lambda f: _target_psd(spec.model, c, f, sig[c], sca[c], speed),
                                      0, spec.cutoff_frequency, limit=400)
            assert abs(sk.sum() / below - 1) < 0.01
            if zi > 1000:
                assert below > 0.95 * sig[c] ** 2
            assert abs(var[c] - below) < 4 * np.sqrt(np.sum(sk**2)), (zi, c, var[c], below)


def test_components_rotate_with_the_mean_wind_direction():
    spec = _spec(seed=5)
    a = _field(spec, [1000.0, 2000.0], 10.0, 600.0, 0.0).values
    b = _field(spec, [1000.0, 2000.0], 10.0, 600.0, math.pi / 2).values
    assert np.allclose(b[..., 0], -a[..., 1]) and np.allclose(b[..., 1], a[..., 0])
    only_w = _field(_spec(seed=5, components=["w"]), [1000.0, 2000.0], 10.0, 600.0).values
    assert np.all(only_w[..., :2] == 0.0) and np.array_equal(only_w[..., 2], a[..., 2])


def test_reproducible_by_seed_and_seeds_differ():
    z = [100.0, 5000.0, 12000.0]
    a = _field(_spec(seed=7), z, 15.0, 300.0).values
    b = _field(_spec(seed=7), z, 15.0, 300.0).values
    c = _field(_spec(seed=8), z, 15.0, 300.0).values
    assert np.array_equal(a, b)
    assert np.corrcoef(a[:, 1, 0], c[:, 1, 0])[0, 1] < 0.5
    # the seed is a plain scenario key
    sc = load_scenario("vhatb", {"environment.turbulence.seed": 12})
    assert sc.environment.turbulence.seed == 12


def test_ramp_and_admittance():
    spec = Turbulence(seed=1, ramp=30.0)
    fld = _field(spec, [19000.0, 20000.0], 5.0, 600.0)
    assert np.all(fld.values[0] == 0.0) and np.any(fld.values[fld.times > 30.0] != 0.0)
    wind = np.full((2, 2), [5.0, 0.0])
    top = tb.generate(spec, np.array([19000.0, 20000.0]), wind, 600.0, top_diameter=315.0)
    assert np.array_equal(top.values[:, 0], fld.values[:, 0])  # only the top row
    # the admittance: 1 at f -> 0, (2 f sqrt(A) / U)^(-4/3) far above
    assert tb.admittance(1e-9, 315.0, 5.0) == pytest.approx(1.0)
    x = 2 * 1.0 * math.sqrt(math.pi) * 157.5 / 5.0
    assert tb.admittance(1.0, 315.0, 5.0) == pytest.approx(1 / (1 + x ** (4 / 3)))
    # the balloon's wind acceleration (what its fluid inertia feels) is cut most
    assert np.diff(top.values[:, 1], axis=0).std() < 0.2 * np.diff(fld.values[:, 1], axis=0).std()


def test_interpolation_kernels_and_their_derivatives():
    """The spline passes through the samples at the grid points and is held beyond the grid;
    shear, time rate and the rate's shear against central differences, off the knots and
    on them (the spline and its rate are continuously differentiable in time)."""
    fld = _field(_spec(seed=3), np.linspace(0.0, 600.0, 7), 8.0, 40.0)
    g, c, v = fld.grid, fld.coefficients, fld.values
    for k in (0, 5, len(fld.times) - 1):
        for i in (0, 3, 6):
            assert np.allclose(tb.turbulence_xyz(fld.altitudes[i], fld.times[k], g, c), v[k, i],
                               rtol=1e-12, atol=1e-12)
    assert np.allclose(tb.turbulence_xyz(-50.0, 1e9, g, c), v[-1, 0], rtol=1e-12, atol=1e-12)
    assert tb.turbulence_shear_xyz(700.0, 3.0, g, c, False) == (0.0, 0.0, 0.0)
    for z, t in ((37.0, 3.11), (333.3, 17.07), (590.0, 38.3), (130.0, fld.times[9])):
        ref = central(lambda x: np.array(tb.turbulence_xyz(x[0], t, g, c)), np.array([z]), 1e-3)
        assert_close(tb.turbulence_shear_xyz(z, t, g, c, False), ref[:, 0], 1e-6)
        ref = central(lambda x: np.array(tb.turbulence_xyz(z, x[0], g, c)), np.array([t]), 1e-5)
        assert_close(tb.turbulence_rate_xyz(z, t, g, c), ref[:, 0], 1e-6)
        ref = central(lambda x: np.array(tb.turbulence_rate_xyz(x[0], t, g, c)), np.array([z]), 1e-3)
        assert_close(tb.turbulence_shear_xyz(z, t, g, c, True), ref[:, 0], 1e-6)


def test_spline_rate_is_continuous_at_the_knots():
    """Left and right limits of the time rate agree at every knot (linear interpolation
    would jump there by the change of slope), and the rate's integral over an interval is
    the change of the field over it."""
    fld = _field(_spec(seed=4), np.linspace(0.0, 600.0, 4), 8.0, 40.0)
    g, c = fld.grid, fld.coefficients
    dt = fld.times[1] - fld.times[0]
    eps = 1e-9 * dt
    jumps, slopes = [], []
    for tk in fld.times[1:-1]:
        left = np.array(tb.turbulence_rate_xyz(250.0, tk - eps, g, c))
        right = np.array(tb.turbulence_rate_xyz(250.0, tk + eps, g, c))
        jumps.append(np.abs(right - left).max())
        slopes.append(np.abs(right).max())
    assert max(jumps) < 1e-6 * max(slopes)
    ts = np.linspace(1.3, 23.7, 20001)
    rate = np.array([tb.turbulence_rate_xyz(250.0, t, g, c) for t in ts])
    change = (np.array(tb.turbulence_xyz(250.0, ts[-1], g, c))
              - np.array(tb.turbulence_xyz(250.0, ts[0], g, c)))
    assert_close(np.trapezoid(rate, ts, axis=0), change, 1e-5)


def test_wind_field_adds_turbulence_and_drops_it_for_steady_states():
    base = WindField(np.array([0.0, 1.0, 0, 0, 0, 0]), np.array([[0.0, 10.0, 0.0]]),
                     np.zeros((0, 8)))
    turb = base.with_turbulence(_spec(seed=1), np.linspace(0, 1000, 11), 100.0)
    z, t = np.full(5, 430.0), np.linspace(1, 90, 5)
    extra = np.array([tb.turbulence_xyz(zi, ti, turb.turbulence_grid, turb.turbulence_coefficients)
                      for zi, ti in zip(z, t)])
    assert np.allclose(turb.velocity(z, t), base.velocity(z, t) + extra)
    assert turb.without_gusts().turbulence is None


@pytest.mark.parametrize("turbulent", [False, True])
def test_winds_along_the_tether_are_the_point_winds(turbulent):
    """The element loops' wind (winds_along, at nodes and midpoints) is air_wind_xyz at each
    point, bit for bit: a tabulated profile with a turn, a gust and (or not) turbulence."""
    from tetherdyn.environment.wind import air_wind_xyz, winds_along  # noqa: PLC0415
    from tetherdyn.physics.records import Air  # noqa: PLC0415

    table = np.array([[0.0, 2.0, 0.0], [400.0, 9.0, 0.3], [1000.0, 12.0, 0.5]])
    gust = np.array([[0.0, 1.0, 3.0, 5.0, 40.0, 100.0, 600.0, 50.0]])
    field = WindField(np.array([0.0, 1.0, 0, 0, 0, 0]), table, gust)  # tabulated
    z = np.linspace(0.0, 1000.0, 12)
    if turbulent:
        field = field.with_turbulence(_spec(seed=4), z, 100.0)
    air = Air(np.array([1.0, 1.2, 0.0]), field.spec, field.table, field.gusts,
              field.turbulence_grid, field.turbulence_coefficients)
    r = np.column_stack([np.linspace(0, 50, 12), np.zeros(12), z])
    t = 21.3
    nodes, mids = np.zeros((12, 3)), np.zeros((11, 3))
    winds_along(r, t, air, False, nodes)
    winds_along(r, t, air, True, mids)
    assert np.array_equal(nodes, [air_wind_xyz(zi, t, air) for zi in z])
    assert np.array_equal(mids, [air_wind_xyz(0.5 * (z[j] + z[j + 1]), t, air) for j in range(11)])
    assert np.ptp(nodes[:, 1]) > 0.5  # the turn is there
    assert (np.ptp(nodes - [air_wind_xyz(zi, t, air._replace(turbulence=np.zeros((0, 0, 3))))
                            for zi in z]) > 0.01) == turbulent


def test_analytic_jacobian_with_turbulence_equals_central_differences():
    """The integrator's banded Jacobian of a moving balloon-tether state in generated
    turbulence (tether shear and balloon fluid inertia included) against central differences
    of the right-hand side."""
    from numerics.test_jacobian import assert_analytic_matches_differences, perturbed  # noqa: PLC0415
    from scenario_factory import tethered_balloon  # noqa: PLC0415
    from tetherdyn.model.build import build_model  # noqa: PLC0415
    from tetherdyn.numerics.jacobian import (  # noqa: PLC0415
        acceleration_jacobian_analytic,
        analytic_jacobian_work,
    )
    from tetherdyn.solvers.steady import solve_steady  # noqa: PLC0415

    sc = tethered_balloon(
        environment={"atmosphere": "ussa1976", "wind": {"profile": "uniform", "speed": 4.0}},
        tether={"drag_coefficient": 1.2, "tangential_drag_coefficient": 0.02,
                "axial_damping": 5.0e4, "bending": True, "outer_diameter": 0.02},
        balloon={"drag_coefficient": 0.4, "added_mass_coefficient": 0.0})
    model = build_model(sc)
    st = solve_steady(model)
    r, _ = model.nodes(0.0, st.state)
    spec = _spec(seed=3, cutoff_frequency=2.0, intensity_scale=5.0)
    model.wind_field = model.wind_field.with_turbulence(spec, r[:, 2], 20.0)
    y = perturbed(model, st.state)
    t = 3.01
    reach, kb, work = assert_analytic_matches_differences(model, y, t)
    # and the turbulence is really there: the shear it adds changes the Jacobian
    plain = analytic_jacobian_work(model.n_nodes, model.n_dof, reach, kb)
    acceleration_jacobian_analytic(t, y, model.kernel_args(model.wind_field.without_gusts()),
                                   model.dof, reach, kb, plain)
    assert np.max(np.abs(plain[-2] - work[-2])) > 1e-6 * np.max(np.abs(work[-2]))


@pytest.mark.parametrize("key, value, message", [
    ("probability_of_exceedance", 3e-3, "allowed are 0.2, 0.1, 0.01, 0.001, 0.0001, 1e-05, 1e-06"),
    ("probability_of_exceedance", 1e-4, "give wind_speed_20ft"),
    ("components", ["u", "u"], "each of u, v, w at most once"),
    ("cutoff_frequency", 0.0, "cutoff_frequency"),
    ("model", "kaimal", "von_karman"),
])
def test_bad_turbulence_input_names_the_key(key, value, message):
    from tetherdyn.errors import ScenarioError

    with pytest.raises(ScenarioError, match="environment.turbulence") as err:
        load_scenario("vhatb", {f"environment.turbulence.{key}": value})
    assert message in str(err.value)
