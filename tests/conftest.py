"""Shared fixtures: winds (uniform, veering table, power law, with a tapered gust, with turbulence), the
two atmospheres, the small scenarios of ``scenario_factory``, and a central-difference helper
for the derivative-block tests.

The folders mirror the packages of ``src/tetherdyn`` (physics, environment, scenarios, model,
numerics, io, solvers, control, analysis, energy, plotting, validation, study, cli). Tests that
take more than about 20 s are marked ``@pytest.mark.slow``: ``make test`` leaves them out
(``addopts = "-m 'not slow'"`` in pyproject.toml), ``make test-slow`` runs them.
"""
# ruff: noqa: E402 (the BLAS setting must come before NumPy loads)
from __future__ import annotations

import math
import os

# One BLAS thread per test process, as the CLI sets it (tetherdyn.cli.BLAS_THREADS): with the
# suite's two workers on two cores, OpenBLAS threads waiting on each other made a 300 x 300
# eigen-decomposition 30x slower. Set before NumPy loads; an explicit setting wins.
for _name in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_name, "1")

import numpy as np
import pytest

from scenario_factory import hanging_chain, tethered_balloon
from tetherdyn.environment.atmosphere import Atmosphere
from tetherdyn.environment.turbulence import TurbulenceField, spline_field
from tetherdyn.environment.wind import WIND_POWER, WindField, read_wind_csv, resolve_wind_table
from tetherdyn.physics.records import Air


def _gust(axis: int, taper: float) -> list[float]:
    # one-minus-cosine, amplitude 3 m/s, 0..20 s, band 60..120 m with cosine tapers
    return [0.0, float(axis), 3.0, 0.0, 20.0, 60.0, 120.0, taper]


def _turbulence() -> TurbulenceField:
    """A random field on 7 altitudes (0..150 m) and 11 times (0..10 s): what the kernels
    interpolate, without the statistics of a generated one."""
    z = np.linspace(0.0, 150.0, 7)
    t = np.linspace(0.0, 10.0, 11)
    coefficients = np.random.default_rng(11).normal(0.0, 1.5, (t.size + 2, z.size, 3))
    return spline_field(z, t, coefficients)


def _winds() -> dict[str, WindField]:
    veering = read_wind_csv(resolve_wind_table("vhatb-veering"))
    small = veering.copy()
    small[:, 0] *= 150.0 / veering[-1, 0]  # the same profile squeezed onto 0..150 m
    power = np.array([WIND_POWER, 1.0, 6.0, 10.0, 1.0 / 7.0, math.radians(30.0)])
    table_spec = np.array([0.0, 1.3, 0, 0, 0, 0])
    return {
        "uniform": WindField(table_spec, np.array([[0.0, 5.0, 0.4]]), np.zeros((0, 8))),
        "veering-table": WindField(table_spec, small, np.zeros((0, 8))),
        "power-law": WindField(power, np.zeros((0, 3)), np.zeros((0, 8))),
        "table+gust": WindField(table_spec, small, np.array([_gust(1, 25.0), _gust(0, 0.0)])),
        "power+gust": WindField(power, np.zeros((0, 3)), np.array([_gust(0, 40.0)])),
        "table+gust+turbulence": WindField(table_spec, small, np.array([_gust(1, 25.0)]),
                                           _turbulence()),
    }


WINDS = _winds()


@pytest.fixture(params=sorted(WINDS))
def wind(request) -> WindField:
    return WINDS[request.param]


@pytest.fixture(params=["ussa1976", "constant"])
def atmosphere(request) -> Atmosphere:
    return Atmosphere(request.param)


@pytest.fixture
def balloon_scenario():
    """``tethered_balloon(**changes)``: a 100 m tether under a 6 m balloon in still air."""
    return tethered_balloon


@pytest.fixture
def chain_scenario():
    """``hanging_chain(**changes)``: the small hanging-chain scenario."""
    return hanging_chain


def air_record(atmosphere: Atmosphere, wind: WindField) -> Air:
    """The kernels' record of an atmosphere and a wind."""
    return Air(atmosphere.params, wind.spec, wind.table, wind.gusts, wind.turbulence_grid,
               wind.turbulence_coefficients)


def central(fun, x: np.ndarray, step: float) -> np.ndarray:
    """d fun / d x by central differences: shape fun(x).shape + x.shape."""
    x = np.asarray(x, float)
    f0 = np.asarray(fun(x))
    out = np.zeros(f0.shape + x.shape)
    for idx in np.ndindex(x.shape):
        xp, xm = x.copy(), x.copy()
        xp[idx] += step
        xm[idx] -= step
        out[(...,) + idx] = (np.asarray(fun(xp)) - np.asarray(fun(xm))) / (2.0 * step)
    return out


def assert_close(mine, reference, rel: float = 1e-6) -> None:
    """|mine - reference| below ``rel`` of the reference's largest entry (which must not be 0)."""
    scale = np.max(np.abs(reference))
    assert scale > 0.0
    err = np.max(np.abs(np.asarray(mine) - reference))
    assert err <= rel * scale, (err, scale)
