"""MoorPy's fully suspended catenary cases, solved by tetherdyn's steady state.

Inputs (x, z, L, EA, w) of the suspended cases 3-9 of ``tests/test_catenary.py`` in the
NREL/MoorPy repository (their seabed is never touched), plus the mirror image of case 5
(heights and the net weight reversed: a heavy line hanging in a deep U from two supports
at different heights, whose end forces are those of case 5 with the vertical components
reversed). MoorPy's expected end forces are not used: for case 7 they come from its
straight-spring fallback and leave the line's weight (1,113 N) unbalanced. The reference
is the exact elastic catenary, solved below by nested bracketing (``elastic_catenary``).

tetherdyn's line: base (end A) at the origin, top pinned at (x, 0, z), no wind, a constant
fluid density that makes the net weight w per unstretched metre (buoyant when w < 0).
Its end forces are the forces the line exerts on the supports, MoorPy's convention:
(fAH, fAV) = (F_A,x, F_A,z), (fBH, fBV) = (F_B,x, F_B,z).

The lumped model is second order in 1/N: its end forces approach the catenary's as
C / N^2. Measured (docs/steady-state.md section 4), the relative error of the end forces
falls by 16.0 from N = 50 to 200 and from 200 to 800 on every case whose error at N = 800
stands above the round-off of its element forces (observed order 2.000; case 3, EA =
7.5e12 N, is round-off limited at N = 800), and Richardson extrapolation from N = 200 and
800 lands within 5e-10 of the exact solution. The tolerance at N is ERROR_CONSTANT / N^2,
three times the largest observed C (0.33, case 9), plus the round-off eps k |r| of the
element forces (k = EA N / L).
"""
from __future__ import annotations

import functools
import math

import numpy as np
import pytest
from scipy import optimize

from tetherdyn.analysis.steady_report import steady_state
from tetherdyn.scenarios.schema.scenario import Scenario

G = 9.80665
# (x, z, L, EA, w) of MoorPy's tests/test_catenary.py, cases 3-9
CASES = {
    "3": (400.0, 200.0, 500.0, 7.51e12, 200.0),
    "4": (89.9, 59.2, 130.0, 7.51e8, 881.05),
    "5": (37.96888656874307, 20.49078283711694, 100.0, 7.51e8, -881.0549577007893),
    "6": (246.22420940032947, 263.55766330843164, 360.63566262396927 - 0.01, 7.0e8, 3.08735),
    "7": (246.22420940032947, 263.55766330843164, 360.63566262396927, 7.0e8, 3.08735),
    "8": (246.22420940032947, 263.55766330843164, 360.63566262396927 + 0.01, 7.0e8, 3.08735),
    "9": (119.3237383002058, 52.49668849178113, 130.36140355177318, 7.0e8, 34.91060469991227),
}
CASES["5-mirror"] = (CASES["5"][0], -CASES["5"][1], CASES["5"][2], CASES["5"][3], -CASES["5"][4])
ELEMENTS = (50, 200, 800)
ERROR_CONSTANT = 1.0  # relative end-force error allowed at N: ERROR_CONSTANT / N^2 (+ round-off)


# --------------------------------------------------------------------------- the reference
def _profile_end(h: float, v_a: float, w: float, ea: float, length: float) -> tuple[float, float]:
    """(x, z) of end B of the elastic catenary with horizontal tension h > 0 and vertical
    tension v_a at A (positive: the line leaves A upwards), net weight w per unstretched
    metre (any sign): x = h L/EA + (h/w)(asinh b - asinh a), z = w L^2/(2 EA) + v_a L/EA
    + (h/w)(sqrt(1 + b^2) - sqrt(1 + a^2)), a = v_a/h, b = (v_a + w L)/h, with the
    differences written without cancellation."""
    a, b = v_a / h, (v_a + w * length) / h
    ra, rb = math.hypot(1.0, a), math.hypot(1.0, b)
    # asinh b - asinh a = asinh(b ra - a rb); b ra - a rb = (b - a)(b + a) / (b ra + a rb)
    d = (b - a) * (b + a) / (b * ra + a * rb) if a * b > 0.0 else b * ra - a * rb
    span = h * length / ea + (length / (b - a)) * math.asinh(d)
    rise = w * length**2 / (2 * ea) + v_a * length / ea + length * (a + b) / (ra + rb)
    return span, rise


def elastic_catenary(x: float, z: float, length: float, ea: float, w: float) -> dict:
    """End forces of the suspended elastic catenary from A = (0, 0) to B = (x, z), x > 0.

    z(B) rises monotonically with v_a (for either sign of w), so v_a(h) is bracketed and
    found by Brent's method for each h; x(B) along that curve rises with h, found the same
    way on log h. Returns fAH, fAV, fBH, fBV: the forces of the line on A and B.
    """
    scale = abs(w) * length

    def v_a_of(h):
        lo, hi = -4.0 * scale - 1e4 * h, 4.0 * scale + 1e4 * h
        return optimize.brentq(lambda v: _profile_end(h, v, w, ea, length)[1] - z, lo, hi,
                               xtol=1e-300, rtol=4 * np.finfo(float).eps, maxiter=500)

    def span_error(log_h):
        h = math.exp(log_h)
        return _profile_end(h, v_a_of(h), w, ea, length)[0] - x

    log_h = optimize.brentq(span_error, math.log(1e-9 * scale), math.log(1e9 * scale),
                            xtol=1e-15, rtol=4 * np.finfo(float).eps, maxiter=500)
    h = math.exp(log_h)
    v_a = v_a_of(h)
    return {"fAH": h, "fAV": v_a, "fBH": -h, "fBV": -(v_a + w * length)}


def test_reference_catenary_closes_on_its_ends_and_balances_the_weight():
    """Each reference solution reaches B within 1e-12 of the span and balances its weight:
    fAV + fBV = -w L exactly, fAH = -fBH."""
    for x, z, length, ea, w in CASES.values():
        f = elastic_catenary(x, z, length, ea, w)
        end = _profile_end(f["fAH"], f["fAV"], w, ea, length)
        assert abs(end[0] - x) < 1e-12 * length and abs(end[1] - z) < 1e-12 * length
        assert f["fAV"] + f["fBV"] == pytest.approx(-w * length, rel=1e-12)
    five, mirror = elastic_catenary(*CASES["5"]), elastic_catenary(*CASES["5-mirror"])
    for key, sign in (("fAH", 1.0), ("fAV", -1.0), ("fBH", 1.0), ("fBV", -1.0)):
        assert mirror[key] == pytest.approx(sign * five[key], rel=1e-12)


def test_reference_reproduces_moorpys_trusted_cases():
    """MoorPy's expected values of case 4 and 9 (rtol 1e-5 there) -- independent numbers."""
    moorpy = {"4": (31373.229006023103, -26650.341270116318, -31373.229006023103, -87886.15872988368),
              "9": (72694.145, 29715.173, -72694.145, -34266.168)}
    for name, expected in moorpy.items():
        f = elastic_catenary(*CASES[name])
        np.testing.assert_allclose([f["fAH"], f["fAV"], f["fBH"], f["fBV"]], expected, rtol=2e-5)


def test_moorpys_case_7_values_leave_the_weight_unbalanced():
    """The suite's case 7 expects (fAH, fAV, fBH, fBV) = (56804.6, 60803.4, -56804.6,
    -60803.4): fAV + fBV = 0 where the supports must carry the weight w L = 1113.4 N. The
    exact catenary carries it, and its forces differ from those by 2-4 %."""
    x, z, length, ea, w = CASES["7"]
    moorpy = np.array([56804.6, 60803.4, -56804.6, -60803.4])
    assert abs(moorpy[1] + moorpy[3] + w * length) == pytest.approx(1113.4, abs=0.1)
    f = elastic_catenary(x, z, length, ea, w)
    exact = np.array([f["fAH"], f["fAV"], f["fBH"], f["fBV"]])
    assert exact[1] + exact[3] == pytest.approx(-w * length, rel=1e-12)
    assert np.all(np.abs(exact / moorpy - 1.0) > 0.015)


# --------------------------------------------------------------------------- tetherdyn
def catenary_scenario(x, z, length, ea, w, elements: int) -> Scenario:
    """A line of net weight w [N/m] (buoyant for w < 0) and axial rigidity EA between a base
    at the origin and a top pinned at (x, 0, z), no wind; 1 m^2 cross-section in a fluid
    of constant density."""
    fluid = 2.0 * max(0.0, -w / G) + 1.0  # kg/m^3: dense enough to float a buoyant line
    mass = w / G + fluid  # kg/m of the 1 m^2 line
    return Scenario.model_validate({
        "name": "moorpy-catenary",
        "environment": {"atmosphere": "constant", "air_density": fluid, "gravity": G,
                        "wind": {"profile": "uniform", "speed": 0.0}},
        "tether": {"length": length, "elements": elements, "outer_diameter": math.sqrt(4.0 / math.pi),
                   "wall_density": mass, "youngs_modulus": ea, "drag_coefficient": 0.0,
                   "buoyancy": True},
        "top": {"kind": "pinned", "position": [x, 0.0, z]},
    })


@functools.lru_cache(maxsize=None)
def tetherdyn_end_forces(name: str, elements: int):
    """(report, end forces (fAH, fAV, fBH, fBV), exact ones, round-off of the end forces
    relative to their size: eps k |r| of the stiffest element, k = EA N / L)."""
    case = CASES.get(name) or OWN[name]
    sc = catenary_scenario(*case, elements)
    rep = steady_state(sc)
    exact = elastic_catenary(*case)
    got = np.array([rep.base_force[0], rep.base_force[2], rep.top_force[0], rep.top_force[2]])
    want = np.array([exact[k] for k in ("fAH", "fAV", "fBH", "fBV")])
    size = float(np.max(np.abs(want)))
    k = case[3] * elements / case[2]
    round_off = np.finfo(float).eps * k * math.hypot(case[0], case[1]) / size
    return rep, got, want, round_off


def relative_error(got, want) -> float:
    return float(np.max(np.abs(got - want)) / np.max(np.abs(want)))


# U-shaped and buoyant lines of our own: (x, z, L, EA, w)
OWN = {
    "deep-U": (60.0, 0.0, 150.0, 1.0e9, 500.0),  # ends level, 2.5 x the span: a deep U
    "stiff-U": (300.0, -40.0, 420.0, 1.0e13, 150.0),  # B below A, dips below both ends
    "buoyant-arch": (80.0, 0.0, 110.0, 5.0e8, -60.0),  # floats up between level supports
    "buoyant-riser": (30.0, 120.0, 140.0, 2.0e9, -25.0),  # bulges above its chord
}
FAST = [(name, n) for name in CASES for n in (50, 200)] + [("4", 800)]
SLOW = [(name, 800) for name in CASES if name != "4"]


@pytest.mark.parametrize("name, elements",
                         FAST + [pytest.param(*c, marks=pytest.mark.slow) for c in SLOW])
def test_moorpy_case_converges_from_the_default_start(name, elements):
    """Converged, no warnings, end forces within the discretisation tolerance of the exact
    catenary, the weight carried by the supports."""
    rep, got, want, round_off = tetherdyn_end_forces(name, elements)
    assert rep.converged, rep.message
    assert rep.warnings == []
    assert relative_error(got, want) < ERROR_CONSTANT / elements**2 + round_off, (got, want)
    # the supports carry the weight, within the nodes' residual imbalances
    w, length = CASES[name][4], CASES[name][2]
    imbalance = elements * max(1e-10, round_off) * np.max(np.abs(want))
    assert got[1] + got[3] == pytest.approx(-w * length, abs=imbalance)


@pytest.mark.parametrize("name", list(CASES))
def test_observed_order_is_two(name):
    """The error falls by 4^2 from N = 50 to N = 200 (observed order 2.00 +- 0.02)."""
    errors = [relative_error(*tetherdyn_end_forces(name, n)[1:3]) for n in (50, 200)]
    assert math.log(errors[0] / errors[1]) / math.log(4.0) == pytest.approx(2.0, abs=0.02)


@pytest.mark.slow
@pytest.mark.parametrize("name", list(CASES))
def test_richardson_extrapolation_lands_on_the_catenary(name):
    """N = 200 and 800: order 2 again where the N = 800 error stands above the round-off
    (all but case 3, EA = 7.5e12), and (16 F_800 - F_200) / 15 within 1e-9 of the exact
    end forces plus the round-off."""
    (_, f200, want, _), (_, f800, _, round_off) = (tetherdyn_end_forces(name, n) for n in (200, 800))
    e200, e800 = relative_error(f200, want), relative_error(f800, want)
    if e800 > 10.0 * round_off:
        assert math.log(e200 / e800) / math.log(4.0) == pytest.approx(2.0, abs=0.02)
    assert relative_error((16.0 * f800 - f200) / 15.0, want) < 1e-9 + 2.0 * round_off


@pytest.mark.parametrize("name", list(OWN))
def test_own_u_shaped_and_buoyant_lines(name):
    """Seabed-free U-shapes and buoyant lines: converged from the default start at N = 40
    and 160, within the discretisation tolerance, order 2; level ends share the weight
    equally (symmetry); a buoyant line pulls its supports up."""
    x, z, length, ea, w = OWN[name]
    errors = []
    for n in (40, 160):
        rep, got, want, round_off = tetherdyn_end_forces(name, n)
        assert rep.converged and rep.warnings == [], rep.message
        errors.append(relative_error(got, want))
        assert errors[-1] < ERROR_CONSTANT / n**2 + round_off
    assert math.log(errors[0] / errors[1]) / math.log(4.0) == pytest.approx(2.0, abs=0.05)
    if z == 0.0:
        assert got[1] == pytest.approx(got[3], rel=1e-9) and got[1] == pytest.approx(-0.5 * w * length, rel=1e-9)  # noqa: E501
    if w < 0.0:
        assert got[1] > 0.0 and got[3] > 0.0
        assert np.max(rep.positions[:, 2] - rep.positions[:, 0] * z / x) > 0.0  # above the chord
    else:
        assert rep.positions[:, 2].min() < min(0.0, z)  # dips below both ends
