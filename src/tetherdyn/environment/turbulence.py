"""Continuous turbulence along the tether: von Karman or Dryden spectra, altitude laws of
MIL-F-8785C / MIL-HDBK-1797, coherence between altitudes, frozen in the mean wind.

The field is generated once per run, before integrating, on a grid of altitudes (uniform,
spanning the nodes' initial altitudes, as many points as nodes) and times (step
``1 / (8 f_c)`` over the run), and evaluated in the kernels by interpolation, linear in
altitude and a cubic B-spline in time through the samples, so the right-hand side pays eight
table look-ups per element for it. The spline keeps the wind twice and its time rate (the
balloon's fluid inertia) once continuously differentiable: linear interpolation in time
would make the rate jump at every sample, and the integrator would have to stop its steps
at each of them (on ``vhatb``, every 0.25 s).

Model (``[environment.turbulence]``, :class:`~tetherdyn.scenarios.schema.environment.Turbulence`):

* components u along the local mean wind, v across it (horizontal), w vertical;
* intensities sigma and scales L by altitude h: the low-altitude law below 1000 ft
  (L_w = h, L_u = L_v = h / (0.177 + 0.000823 h)^1.2, sigma_w = 0.1 W_20,
  sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4, h and L in ft, h >= 10 ft),
  the medium/high-altitude law above 2000 ft (L = 1750 ft Dryden, 2500 ft von Karman;
  sigma_u = sigma_v = sigma_w from the probability-of-exceedance table of MIL-F-8785C
  Fig. 7, held beyond its 80,000 ft end), and linear blending in between (MIL-F-8785C
  sec. 3.7.2; MIL-HDBK-1797 app. B; the same laws as JSBSim's FGWinds and MathWorks'
  turbulence blocks);
* spatial spectra Phi(Omega) in the MIL-F-8785C form (one-sided, int Phi dOmega = sigma^2):
  Dryden Phi_u = sigma^2 (2L/pi) / (1 + (L Omega)^2),
  Phi_v,w = sigma^2 (L/pi) (1 + 3 (L Omega)^2) / (1 + (L Omega)^2)^2; von Karman
  Phi_u = sigma^2 (2L/pi) / (1 + (a L Omega)^2)^(5/6),
  Phi_v,w = sigma^2 (L/pi) (1 + 8/3 (a L Omega)^2) / (1 + (a L Omega)^2)^(11/6), a = 1.339;
* Taylor's frozen turbulence: the field is convected past a point at the local mean wind
  speed U(z) (at least :data:`MIN_CONVECTION_SPEED`), so the one-sided temporal spectrum
  is S(f) = (2 pi / U) Phi(2 pi f / U) [m^2/s^2/Hz]; cut off above ``cutoff_frequency``;
* coherence between altitudes (root coherence of the Fourier amplitudes, per component)
  coh(f, z_i, z_j) = exp(-int_{z_i}^{z_j} a(f, z) dz) with the local decay rate
  a = C f / U(z) (Davenport 1961, C = ``coherence_decay``) or
  a = 12 sqrt((f / U(z))^2 + (0.12 / L_c)^2) (IEC 61400-1 ed. 3 exponential model,
  L_c = ``coherence_length``); for a uniform U these are the textbook forms
  exp(-C f dz / U) and exp(-12 sqrt((f dz / U)^2 + (0.12 dz / L_c)^2)). The components
  are mutually uncorrelated. The phase lag of the along-wind offset between altitudes and
  the nodes' motion about their initial positions are not carried into the field.

Synthesis: the spectral method of Shinozuka and Veers (Veers 1988, SAND88-0152): at each
frequency f_k = k / T below the cut-off, Fourier amplitudes sqrt(S_k df) (a + i b) with a,
b standard normal, correlated across altitudes by the Cholesky factor of the coherence
matrix, then one inverse FFT per altitude and component. The coherence above is an
exponential kernel in the coordinate s(z) = int a dz, whose Cholesky factor is known in
closed form (a first-order recursion Y_i = rho_i Y_(i-1) + sqrt(1 - rho_i^2) xi_i,
rho_i = exp(-(s_i - s_(i-1))); tests check it against numpy's Cholesky); this keeps the
generation O(frequencies x altitudes) and the matrix positive definite for any U(z).
A cosine ramp over ``ramp`` seconds brings the field in from zero, so that the run starts
from the steady state without a jump in the wind.

The balloon (a sphere of diameter D, hundreds of metres) does not feel eddies much smaller
than itself, whereas its node sees the point wind at its centre, whose acceleration (the
balloon's fluid-inertia force rho V (1 + Ca) dw/dt) the spectrum's f^(1/3) tail of
(2 pi f)^2 S(f) makes grow with the cut-off. With ``balloon_admittance`` the top row of the
grid (the balloon's altitude) is therefore filtered by the aerodynamic admittance
|chi(f)|^2 = 1 / (1 + (2 f sqrt(A) / U)^(4/3))^2, A = pi D^2 / 4 (Vickery 1965, as given by
J. D. Holmes, Wind Loading of Structures, 3rd ed. 2015, sec. 5.3.1, for a bluff plate; used
here for the sphere) [R]; the upper half of the top tether element shares that row.

Why not a library: pyconturb 2.7.4 (the brief's first candidate) loops in Python over
every frequency up to Nyquist with a dense coherence matrix, scales the spectra to one
coherence wind speed ``u_ref`` for all points, uses random phases only and the global NumPy
seed, and needs pandas and h5py; on this geometry (51 points x 3 components, 1200 s at
0.5 s) it took 286 s, against a budget of tens of milliseconds per run. hipersim generates
Mann-model boxes: a homogeneous field on a uniform 3-D grid, which cannot carry intensities
and length scales that change with altitude nor the Dryden form, and a 20 km box at the
node spacing is far larger than the line the tether needs.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

FT = 0.3048  # m per ft
KNOT = 0.514444  # m/s per knot
VON_KARMAN_A = 1.339  # the von Karman scale factor of MIL-F-8785C
MIN_CONVECTION_SPEED = 1.0  # m/s: Taylor's hypothesis needs a mean wind; calmer air uses this
SAMPLES_PER_CUTOFF_PERIOD = 8  # time step of the grid: 1 / (8 f_c)
LOW_ALTITUDE = 1000.0 * FT  # m: the low-altitude law holds below this
HIGH_ALTITUDE = 2000.0 * FT  # m: the medium/high-altitude law holds above this
MIN_HEIGHT = 10.0 * FT  # m: the low-altitude law is used no closer to the surface

# MIL-F-8785C Fig. 7: sigma_u = sigma_v = sigma_w [ft/s] of the medium/high-altitude model by
# altitude [ft] and probability of exceedance, as tabulated in JSBSim's FGWinds.cpp
# (MIL-HDBK-1797 Fig. 266 is the same chart).
HIGH_ALTITUDE_FT = np.array([500.0, 1750.0, 3750.0, 7500.0, 15000.0, 25000.0, 35000.0,
                             45000.0, 55000.0, 65000.0, 75000.0, 80000.0])
HIGH_ALTITUDE_SIGMA_FT_S = {
    2e-1: [3.2, 2.2, 1.5, 0, 0, 0, 0, 0, 0, 0, 0, 0],
    1e-1: [4.2, 3.6, 3.3, 1.6, 0, 0, 0, 0, 0, 0, 0, 0],
    1e-2: [6.6, 6.9, 7.4, 6.7, 4.6, 2.7, 0.4, 0, 0, 0, 0, 0],
    1e-3: [8.6, 9.6, 10.6, 10.1, 8.0, 6.6, 5.0, 4.2, 2.7, 0, 0, 0],
    1e-4: [11.8, 13.0, 16.0, 15.1, 11.6, 9.7, 8.1, 8.2, 7.9, 4.9, 3.2, 2.1],
    1e-5: [15.6, 17.6, 23.0, 23.6, 22.1, 20.0, 16.0, 15.1, 12.1, 7.9, 6.2, 5.1],
    1e-6: [18.7, 21.5, 28.4, 30.2, 30.7, 31.0, 25.2, 23.1, 17.5, 10.7, 8.4, 7.2],
}
# Wind speed at 20 ft [kt] of the low-altitude model: light, moderate, severe
# (MIL-F-8785C sec. 3.7.2.3; MIL-HDBK-1797 Fig. 262).
W20_KT = {1e-2: 15.0, 1e-3: 30.0, 1e-5: 45.0}
HIGH_ALTITUDE_SCALE_FT = {"dryden": 1750.0, "von_karman": 2500.0}


# --------------------------------------------------------------------------- altitude laws
def high_altitude_sigma(probability: float, z) -> np.ndarray:
    """sigma [m/s] of the medium/high-altitude model at altitudes ``z`` [m] (MIL-F-8785C
    Fig. 7, linear in altitude, held beyond the table)."""
    row = np.asarray(HIGH_ALTITUDE_SIGMA_FT_S[probability], float) * FT
    return np.interp(np.asarray(z, float) / FT, HIGH_ALTITUDE_FT, row)


def _low_altitude(z, w20: float) -> tuple[np.ndarray, np.ndarray]:
    """(sigma, L) [m/s, m], shape (n, 3) for u, v, w, of the low-altitude law at ``z`` [m]."""
    h = np.maximum(np.asarray(z, float), MIN_HEIGHT) / FT
    base = 0.177 + 0.000823 * h
    sigma_w = 0.1 * w20
    sigma = np.column_stack([sigma_w / base**0.4, sigma_w / base**0.4, np.full_like(h, sigma_w)])
    scale = np.column_stack([h / base**1.2, h / base**1.2, h]) * FT
    return sigma, scale


def intensity_and_scale(spec, z) -> tuple[np.ndarray, np.ndarray]:
    """sigma [m/s] and L [m] of u, v, w at altitudes ``z`` [m], shape (n, 3) each, for the
    ``[environment.turbulence]`` table ``spec`` (its ``intensity_scale`` applied)."""
    z = np.atleast_1d(np.asarray(z, float))
    w20 = spec.w20()
    sig_hi = high_altitude_sigma(spec.table_probability, z)
    sigma_hi = np.repeat(sig_hi[:, None], 3, axis=1)
    scale_hi = np.full((z.size, 3), HIGH_ALTITUDE_SCALE_FT[spec.model] * FT)
    sigma_lo, scale_lo = _low_altitude(np.minimum(z, LOW_ALTITUDE), w20)
    # between 1000 and 2000 ft: linear between the low-altitude values at 1000 ft and the
    # high-altitude values at 2000 ft
    sig_2000 = high_altitude_sigma(spec.table_probability, HIGH_ALTITUDE)
    frac = np.clip((z - LOW_ALTITUDE) / (HIGH_ALTITUDE - LOW_ALTITUDE), 0.0, 1.0)[:, None]
    sigma_mid = (1.0 - frac) * sigma_lo + frac * sig_2000
    scale_mid = (1.0 - frac) * scale_lo + frac * scale_hi
    low = (z <= LOW_ALTITUDE)[:, None]
    high = (z >= HIGH_ALTITUDE)[:, None]
    sigma = np.where(low, sigma_lo, np.where(high, sigma_hi, sigma_mid))
    scale = np.where(low, scale_lo, np.where(high, scale_hi, scale_mid))
    return sigma * spec.intensity_scale, scale


# --------------------------------------------------------------------------- spectra
def spatial_psd(model: str, component: int, omega, sigma, scale) -> np.ndarray:
    """One-sided spatial PSD Phi(Omega) [m^3/s^2] (MIL-F-8785C form; ``component`` 0 = u,
    1 = v, 2 = w; ``omega`` [rad/m], ``sigma`` [m/s], ``scale`` L [m], broadcast)."""
    omega, sigma, scale = np.broadcast_arrays(*(np.asarray(a, float) for a in (omega, sigma, scale)))
    if model == "dryden":
        x2 = (scale * omega) ** 2
        if component == 0:
            return sigma**2 * (2.0 * scale / math.pi) / (1.0 + x2)
        return sigma**2 * (scale / math.pi) * (1.0 + 3.0 * x2) / (1.0 + x2) ** 2
    x2 = (VON_KARMAN_A * scale * omega) ** 2
    if component == 0:
        return sigma**2 * (2.0 * scale / math.pi) / (1.0 + x2) ** (5.0 / 6.0)
    return sigma**2 * (scale / math.pi) * (1.0 + 8.0 / 3.0 * x2) / (1.0 + x2) ** (11.0 / 6.0)


def temporal_psd(model: str, component: int, f, sigma, scale, speed) -> np.ndarray:
    """One-sided PSD in time S(f) = (2 pi / U) Phi(2 pi f / U) [m^2/s^2/Hz] at frequency
    ``f`` [Hz] seen by a fixed point in the mean wind ``speed`` U [m/s] (Taylor)."""
    u = np.maximum(np.asarray(speed, float), MIN_CONVECTION_SPEED)
    return 2.0 * math.pi / u * spatial_psd(model, component, 2.0 * math.pi * np.asarray(f) / u,
                                           sigma, scale)


def coherence_decay_rate(spec, f, speed) -> np.ndarray:
    """Local decay rate a(f, z) [1/m] of the coherence, coh = exp(-int a dz), at frequencies
    ``f`` [Hz] (shape (k, 1)) and mean wind speeds ``speed`` [m/s] (shape (n,))."""
    u = np.maximum(np.asarray(speed, float), MIN_CONVECTION_SPEED)
    f = np.asarray(f, float)
    if spec.coherence == "iec":
        return 12.0 * np.sqrt((f / u) ** 2 + (0.12 / spec.coherence_length) ** 2)
    return spec.coherence_decay * f / u


def coherence(spec, f, z, speed) -> np.ndarray:
    """Coherence matrices coh(f_k, z_i, z_j), shape (k, n, n), of the model at altitudes
    ``z`` [m] (increasing) with mean wind ``speed`` [m/s] there (for tests and plots)."""
    s = _decay_coordinate(spec, np.atleast_1d(f)[:, None], np.asarray(z, float), speed)
    return np.exp(-np.abs(s[:, :, None] - s[:, None, :]))


def _decay_coordinate(spec, f, z, speed) -> np.ndarray:
    """s(f, z_i) = int_{z_0}^{z_i} a(f, z) dz (trapezoidal), shape (k, n)."""
    a = coherence_decay_rate(spec, f, speed)
    steps = 0.5 * (a[:, 1:] + a[:, :-1]) * np.diff(z)[None, :]
    return np.concatenate([np.zeros((a.shape[0], 1)), np.cumsum(steps, axis=1)], axis=1)


# --------------------------------------------------------------------------- generation
class TurbulenceField(NamedTuple):
    """A generated field on its grid: ``values[t_k, z_i, axis]`` [m/s] in x, y, z at the
    uniform altitudes ``altitudes`` [m] and times ``times`` [s]; ``grid`` the kernels'
    encoding ``[z_0, 1/dz, n_z, t_0, 1/dt, n_t]``; ``coefficients[k + 1, z_i, axis]`` the
    cubic B-spline coefficients in time (k = -1 .. n_t, one beyond each end) whose spline
    passes through ``values`` (:func:`spline_field`): what the kernels interpolate."""

    altitudes: np.ndarray
    times: np.ndarray
    values: np.ndarray
    grid: np.ndarray
    coefficients: np.ndarray


@njit(cache=True)
def _spline_values(c, out):
    """out[k] = (c[k] + 4 c[k + 1] + c[k + 2]) / 6: the spline's values at its knots."""
    for k in range(out.shape[0]):
        for i in range(out.shape[1]):
            for a in range(3):
                out[k, i, a] = (c[k, i, a] + 4.0 * c[k + 1, i, a] + c[k + 2, i, a]) / 6.0


def spline_field(altitudes: np.ndarray, times: np.ndarray,
                 coefficients: np.ndarray) -> TurbulenceField:
    """The field of the cubic B-spline in time with ``coefficients`` (n_t + 2, n_z, 3) on
    the uniform ``times`` (n_t) and ``altitudes`` (n_z): its values at the knots are
    (c_(k-1) + 4 c_k + c_(k+1)) / 6."""
    values = np.empty((coefficients.shape[0] - 2,) + coefficients.shape[1:])
    _spline_values(coefficients, values)
    grid = np.array([altitudes[0], 1.0 / (altitudes[1] - altitudes[0]), altitudes.size,
                     times[0], 1.0 / (times[1] - times[0]), times.size])
    return TurbulenceField(altitudes.copy(), times, values, grid, coefficients)


def grid_altitudes(node_altitudes) -> np.ndarray:
    """Uniform altitudes [m] spanning ``node_altitudes``, as many as there are nodes (>= 2)."""
    z = np.asarray(node_altitudes, float)
    lo, hi = float(z.min()), float(z.max())
    if hi - lo < 1.0:
        hi = lo + 1.0
    return np.linspace(lo, hi, max(z.size, 2))


def time_grid(duration: float, cutoff: float) -> tuple[int, float]:
    """(number of intervals M, step dt [s]) of the time grid over ``duration`` [s]: an even M
    with dt close to 1 / (8 ``cutoff``) and M dt = duration."""
    m = max(2 * math.ceil(0.5 * duration * SAMPLES_PER_CUTOFF_PERIOD * cutoff), 8)
    return m, duration / m


def admittance(f, diameter: float, speed: float) -> np.ndarray:
    """Aerodynamic admittance |chi(f)| [-] of a body of frontal area pi D^2 / 4 in the mean
    wind ``speed`` [m/s] (Vickery 1965; see the module docstring)."""
    side = math.sqrt(math.pi) * 0.5 * diameter
    return 1.0 / (1.0 + (2.0 * np.asarray(f) * side / max(speed, MIN_CONVECTION_SPEED)) ** (4.0 / 3.0))


def correlate(xi: np.ndarray, rho: np.ndarray) -> np.ndarray:
    """L xi for the Cholesky factor L of the exponential-kernel coherence: ``xi`` independent
    unit amplitudes (k, n, ...) over n altitudes, ``rho`` (k, n - 1) the coherence of each
    pair of neighbours; Y_0 = xi_0, Y_i = rho_i Y_(i-1) + sqrt(1 - rho_i^2) xi_i."""
    y = np.empty_like(xi)
    y[:, 0] = xi[:, 0]
    extra = (slice(None),) + (None,) * (xi.ndim - 2)
    for i in range(1, xi.shape[1]):
        r = rho[:, i - 1][extra]
        y[:, i] = r * y[:, i - 1] + np.sqrt(1.0 - r * r) * xi[:, i]
    return y


@njit(cache=True)
def _assemble(xyz, ramp, out):
    """out[k + 1, i, a] = ramp[k + 1] xyz[a, i, k mod m] for k = -1 .. m + 1 (the periodic
    record's spline coefficients one beyond each end): the kernels' layout, one time slab
    contiguous."""
    m = xyz.shape[2]
    for k in range(-1, m + 2):
        km = k % m
        r = ramp[k + 1]
        for i in range(xyz.shape[1]):
            for a in range(3):
                out[k + 1, i, a] = r * xyz[a, i, km]


def generate(spec, altitudes: np.ndarray, mean_wind_xy: np.ndarray,
             duration: float, top_diameter: float = 0.0) -> TurbulenceField:
    """Generate the field of ``spec`` (``[environment.turbulence]``) over ``duration`` [s] at
    the uniform ``altitudes`` [m], where the steady wind is ``mean_wind_xy`` [m/s] (n, 2)
    (its speed convects the field, its direction orients u and v); ``top_diameter`` [m] > 0
    filters the top row by the admittance of a body of that size (the balloon)."""
    z = np.asarray(altitudes, float)
    m, dt = time_grid(duration, spec.cutoff_frequency)
    period = m * dt
    n_freq = int(math.floor(spec.cutoff_frequency * period + 1e-9))
    n_freq = min(n_freq, m // 2 - 1)
    f = np.arange(1, n_freq + 1) / period
    speed = np.hypot(mean_wind_xy[:, 0], mean_wind_xy[:, 1])
    sigma, scale = intensity_and_scale(spec, z)
    psd = np.stack([temporal_psd(spec.model, c, f[:, None], sigma[None, :, c],
                                 scale[None, :, c], speed[None, :]) for c in range(3)], axis=2)
    rng = np.random.default_rng(spec.seed)
    ab = rng.standard_normal((n_freq, z.size, 3, 2))
    xi = ab[..., 0] - 1j * ab[..., 1]  # a - i b
    rho = np.exp(-np.diff(_decay_coordinate(spec, f[:, None], z, speed), axis=1))
    y = correlate(xi, rho)
    amp = np.sqrt(psd / period) * y * (0.5 * m)  # (k, n, 3): u, v, w
    amp *= np.array([c in spec.components for c in ("u", "v", "w")], float)
    if top_diameter > 0.0:
        amp[:, -1] *= admittance(f, top_diameter, speed[-1])[:, None]
    # x, y, z in the spectrum (a rotation per altitude commutes with the transform), laid out
    # (axis, altitude, frequency) so that the inverse FFT runs along contiguous memory
    direction = np.arctan2(mean_wind_xy[:, 1], mean_wind_xy[:, 0])
    c, s_ = np.cos(direction), np.sin(direction)
    spectrum = np.zeros((3, z.size, m // 2 + 1), complex)
    spectrum[0, :, 1:n_freq + 1] = (amp[..., 0] * c - amp[..., 1] * s_).T
    spectrum[1, :, 1:n_freq + 1] = (amp[..., 0] * s_ + amp[..., 1] * c).T
    spectrum[2, :, 1:n_freq + 1] = amp[..., 2].T
    # the periodic interpolating cubic spline: (c_(n-1) + 4 c_n + c_(n+1)) / 6 = x_n, i.e.
    # C_k (2 + cos(2 pi k / m)) / 3 = X_k for the transforms of c and x
    spectrum[..., 1:n_freq + 1] *= 3.0 / (2.0 + np.cos(2.0 * math.pi * np.arange(1, n_freq + 1) / m))
    coef = np.fft.irfft(spectrum, n=m, axis=-1)  # c_n = sum_k Re(C_k e^(i w_k t_n))
    times = np.arange(m + 1) * dt
    # the ramp multiplies the coefficient c_n by its value at t_(n-1), so that c_-1 = c_0 = c_1
    # = 0 under a ramp: the field and its rate start from 0
    ramp = np.ones(m + 3)
    if spec.ramp > 0.0:
        ramp = 0.5 * (1.0 - np.cos(math.pi * np.clip((np.arange(-2, m + 1) * dt) / spec.ramp,
                                                     0.0, 1.0)))
    coefficients = np.empty((m + 3, z.size, 3))
    _assemble(coef, ramp, coefficients)
    return spline_field(z, times, coefficients)


# --------------------------------------------------------------------------- kernels
NO_GRID = np.zeros(6)  # the kernels' encoding of "no turbulence" (with an empty coefficient array)
NO_COEFFICIENTS = np.zeros((0, 0, 3))


@njit(cache=True, inline="always")
def _cell(x, x0, inv_h, n):
    """(index i, fraction in [0, 1], inside) of ``x`` on the uniform grid x0 + i h, i < n;
    outside the grid the end value is held (fraction 0 or 1, inside False)."""
    s = (x - x0) * inv_h
    if s <= 0.0:
        return 0, 0.0, False
    if s >= n - 1:
        return n - 2, 1.0, False
    i = int(s)
    return i, s - i, True


@njit(cache=True, inline="always")
def _bspline(s):
    """The four cubic B-spline weights of the coefficients k - 1 .. k + 2 at the fraction
    ``s`` in [0, 1] of the knot interval k (they sum to 1)."""
    r = 1.0 - s
    s2 = s * s
    s3 = s2 * s
    return (r * r * r / 6.0, (3.0 * s3 - 6.0 * s2 + 4.0) / 6.0,
            (-3.0 * s3 + 3.0 * s2 + 3.0 * s + 1.0) / 6.0, s3 / 6.0)


@njit(cache=True, inline="always")
def _bspline_slope(s):
    """d/ds of the weights of :func:`_bspline`."""
    r = 1.0 - s
    return -0.5 * r * r, 1.5 * s * s - 2.0 * s, -1.5 * s * s + s + 0.5, 0.5 * s * s


@njit(cache=True, inline="always")
def _spline_sum(coefficients, k, i, fz, b0, b1, b2, b3, a):
    """Component ``a`` of sum_j b_j c_(k-1+j), linear in altitude between rows i, i + 1
    (``fz`` the fraction; -1 for the difference row i + 1 minus row i)."""
    lo = (b0 * coefficients[k, i, a] + b1 * coefficients[k + 1, i, a]
          + b2 * coefficients[k + 2, i, a] + b3 * coefficients[k + 3, i, a])
    hi = (b0 * coefficients[k, i + 1, a] + b1 * coefficients[k + 1, i + 1, a]
          + b2 * coefficients[k + 2, i + 1, a] + b3 * coefficients[k + 3, i + 1, a])
    if fz < 0.0:
        return hi - lo
    return lo + fz * (hi - lo)


@njit(cache=True, inline="always")
def turbulence_xyz(z, t, grid, coefficients):
    """Turbulent wind (x, y, z) [m/s] at altitude ``z`` [m] and time ``t`` [s]: linear in
    altitude, the cubic B-spline in time of ``coefficients`` on the grid ``grid``
    (:class:`TurbulenceField`); held beyond the grid's ends."""
    i, fz, _ = _cell(z, grid[0], grid[1], int(grid[2]))
    k, ft, _ = _cell(t, grid[3], grid[4], int(grid[5]))
    b0, b1, b2, b3 = _bspline(ft)
    return (_spline_sum(coefficients, k, i, fz, b0, b1, b2, b3, 0),
            _spline_sum(coefficients, k, i, fz, b0, b1, b2, b3, 1),
            _spline_sum(coefficients, k, i, fz, b0, b1, b2, b3, 2))


@njit(cache=True, inline="always")
def turbulence_rate_xyz(z, t, grid, coefficients):
    """d/dt at fixed z [m/s^2] of :func:`turbulence_xyz` (0 beyond the time grid)."""
    i, fz, _ = _cell(z, grid[0], grid[1], int(grid[2]))
    k, ft, inside = _cell(t, grid[3], grid[4], int(grid[5]))
    if not inside:
        return 0.0, 0.0, 0.0
    g = grid[4]
    b0, b1, b2, b3 = _bspline_slope(ft)
    return (g * _spline_sum(coefficients, k, i, fz, b0, b1, b2, b3, 0),
            g * _spline_sum(coefficients, k, i, fz, b0, b1, b2, b3, 1),
            g * _spline_sum(coefficients, k, i, fz, b0, b1, b2, b3, 2))


@njit(cache=True, inline="always")
def turbulence_shear_xyz(z, t, grid, coefficients, rate):
    """d/dz at fixed t [1/s] of :func:`turbulence_xyz` (``rate`` False) or of
    :func:`turbulence_rate_xyz` (True) [1/s^2]; 0 beyond the altitude grid."""
    i, _, inside = _cell(z, grid[0], grid[1], int(grid[2]))
    if not inside:
        return 0.0, 0.0, 0.0
    k, ft, t_inside = _cell(t, grid[3], grid[4], int(grid[5]))
    g = grid[1]
    if rate:
        if not t_inside:
            return 0.0, 0.0, 0.0
        g *= grid[4]
        b0, b1, b2, b3 = _bspline_slope(ft)
    else:
        b0, b1, b2, b3 = _bspline(ft)
    return (g * _spline_sum(coefficients, k, i, -1.0, b0, b1, b2, b3, 0),
            g * _spline_sum(coefficients, k, i, -1.0, b0, b1, b2, b3, 1),
            g * _spline_sum(coefficients, k, i, -1.0, b0, b1, b2, b3, 2))
