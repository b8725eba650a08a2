"""Case 5: damping identification (thesis eqs. 3.4-3.7), :mod:`tetherdyn.analysis.damping`.

- Analytic decays x = x0 + A exp(-zeta omega_n t) cos(omega_d t + phi) with Gaussian noise:
  the identified zeta must lie within 4 standard errors of the decrement fit (the noise's
  own scatter) plus the method's error on noise-free records (1e-6 of zeta: the fit is exact there).
- The model's own axial free vibration: a balloon on a light tether with a given BA, started
  in its first vertical mode. For a Kelvin-Voigt tether every mode has
  zeta_n = BA omega_n / (2 EA) exactly, so BA = 2 zeta EA / omega_n must come back, and
  with it c_j = BA N / L. Eq. 3.6 with the balloon's mass as the sample mass is off by the
  tether's share of the mode's mass, about mu L / (6 M): that row's tolerance.
"""
from __future__ import annotations

import math

import numpy as np

from tetherdyn.analysis.damping import analyse_decay, identify_damping
from tetherdyn.solvers.simulate import simulate
from tetherdyn.validation import CaseResult, Check, register
from tetherdyn.validation.balloon_modes import LENGTH, LIGHT, balloon_constants, balloon_scenario
from tetherdyn.validation.common import SAFETY, equilibrium
from tetherdyn.validation.modal import axis_modes

METHOD_BIAS = 1e-6  # relative: the crest fit is exact on noise-free exponential decays
STANDARD_ERRORS = 4.0
# (damping ratio, noise rms / amplitude) of the analytic records
ANALYTIC = ((0.005, 0.01), (0.02, 0.01), (0.08, 0.01), (0.02, 0.0))
ANALYTIC_FREQUENCY = 1.3  # Hz
ANALYTIC_SEED = 20240605
MODEL_ELEMENTS = 4  # few, heavy nodes: the explicit integrator takes long steps
MODEL_DAMPING_RATIO = 0.02  # of the first vertical mode, sets BA
MODEL_AMPLITUDE = 1e-3  # m at the balloon, ~1 % of the static stretch
MODEL_PERIODS = 25


def analytic_decay(zeta: float, noise: float, rng: np.random.Generator):
    """(t [s], x [m]) of a noisy analytic free decay at ANALYTIC_FREQUENCY, 30 samples a cycle,
    long enough for the amplitude to fall to ~2 % (at most 40 cycles)."""
    wn = 2.0 * math.pi * ANALYTIC_FREQUENCY
    wd = wn * math.sqrt(1.0 - zeta**2)
    cycles = min(40.0, 4.0 / (2.0 * math.pi * zeta))
    t = np.arange(0.0, cycles / ANALYTIC_FREQUENCY, 1.0 / (30.0 * ANALYTIC_FREQUENCY))
    amplitude = 2.0e-3
    x = 0.05 + amplitude * np.exp(-zeta * wn * t) * np.cos(wd * t + 0.7)
    return t, x + noise * amplitude * rng.normal(size=t.size)


@register("damping-analytic", "damping identification on analytic decays with noise",
          plot="decay")
def analytic() -> CaseResult:
    rng = np.random.default_rng(ANALYTIC_SEED)
    checks, records = [], []
    for zeta, noise in ANALYTIC:
        t, x = analytic_decay(zeta, noise, rng)
        decay = analyse_decay(t, x)
        tol = (STANDARD_ERRORS * decay.damping_ratio_error) / zeta + METHOD_BIAS
        checks.append(Check(f"zeta = {zeta:g}, noise {noise:.0%}", zeta, decay.damping_ratio, tol, "", True,
                            f"{STANDARD_ERRORS:g} standard errors of the decrement fit + method bias "
                            f"{METHOD_BIAS:g}"))
        records.append((f"zeta = {zeta:g}, noise {noise:.0%}", t, x, decay))
    return CaseResult("", "", checks, data={"records": records[:3]})


@register("damping-model", "damping identification on the model's own axial free vibration",
          plot="decay")
def model_decay() -> CaseResult:
    c = balloon_constants(LIGHT)
    tether = {**LIGHT, "elements": MODEL_ELEMENTS}
    # BA giving the first vertical mode the damping ratio MODEL_DAMPING_RATIO
    model, st = equilibrium(balloon_scenario(tether))
    first = axis_modes(model, st.q, "z", 1)
    ba = 2.0 * MODEL_DAMPING_RATIO * c["EA"] / first.omega[0]
    period = 2.0 * math.pi / first.omega[0]
    sc = balloon_scenario({**tether, "axial_damping": ba}, solver="dop853", rtol=1e-10,
                          atol_position=1e-13, output_interval=period / 40.0,
                          duration=MODEL_PERIODS * period)
    model, st = equilibrium(sc)
    r = st.positions.copy()
    r[:, 2] += MODEL_AMPLITUDE * first.shapes[0]  # pure first vertical mode
    ds = simulate(sc, model=model, y0=model.pack(r)).dataset
    t = ds["time"].values
    z = ds["position"].values[:, -1, 2]
    found = identify_damping(t, z, axial_rigidity=c["EA"], sample_length=LENGTH,
                             sample_mass=c["M"], elements=MODEL_ELEMENTS, tether_length=LENGTH)
    tol = STANDARD_ERRORS * found.decay.damping_ratio_error / found.decay.damping_ratio + METHOD_BIAS
    basis = f"{STANDARD_ERRORS:g} standard errors of the decrement fit + method bias {METHOD_BIAS:g}"
    mass_ratio = c["mu"] * LENGTH / c["M"]
    checks = [
        Check("damping ratio of mode 1", MODEL_DAMPING_RATIO, found.decay.damping_ratio, tol, "",
              True, basis),
        Check("BA = 2 zeta EA / omega_n", ba, found.axial_damping, tol, "N s", True, basis),
        Check(f"element dashpot c_j (N = {MODEL_ELEMENTS})", float(model.c[0]),
              float(found.element_damping), tol, "N s/m", True, basis),
        Check("BA by eq. 3.6 with m_s = balloon M", ba, float(found.axial_damping_eq36),
              SAFETY * mass_ratio / 6.0 + tol, "N s", True,
              f"{SAFETY:g} x tether mass/(6 M) (eq. 3.6 assumes a massless sample) + the above"),
    ]
    return CaseResult("", "", checks, data={"records": [("model: balloon height", t, z, found.decay)]})
