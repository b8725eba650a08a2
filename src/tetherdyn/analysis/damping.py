"""Axial damping of a tether from a measured free decay (thesis eqs. 3.4-3.7).

A sample of the tether (length ``L_s``, axial rigidity ``EA``) is set into free axial
vibration and its displacement ``x(t)`` recorded. From the record:

- the extrema are found and refined by a local least-squares fit of a damped sinusoid over
  half a period (noise averaging); the fit is repeated with the period and decay rate the
  previous pass found, so that for an exponentially decaying record it is exact;
- the logarithmic decrement per period (eq. 3.4, ``Lambda = ln(x(t) / x(t + nT)) / n``) is
  minus twice the slope of ``ln`` of the crest amplitudes (measured from the local mean
  level, so the record's offset does not matter) against the half-cycle index: a weighted
  least-squares fit over all crests above the noise, which for two crests is eq. 3.4 as
  written;
- the damping ratio is ``zeta = Lambda / sqrt(4 pi^2 + Lambda^2)`` (eq. 3.5);
- the material coefficient ``BA`` [N s] follows from ``zeta``. For a Kelvin-Voigt material the
  damping operator is ``BA/EA`` times the stiffness operator, so every mode of any sample has
  ``zeta_n = BA omega_n / (2 EA)``: ``BA = 2 zeta EA / omega_n`` with the measured natural
  frequency ``omega_n = omega_d / sqrt(1 - zeta^2)`` (docs/validation.md, case 5). With a given
  sample mass ``m_s`` eq. 3.6 gives the sample's dashpot ``A_s = 2 zeta sqrt(k_s m_s)``,
  ``k_s = EA / L_s``, and ``BA = A_s L_s`` (eq. 3.7); that is the same number only when the
  sample is a massless spring carrying ``m_s`` (``m_s = k_s / omega_n^2``), so both are reported;
- the element dashpot of a model with N elements of a tether of length L is
  ``c_j = BA / l_j``, ``l_j = L / N`` (eq. 3.7).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.signal import find_peaks

from tetherdyn.errors import ScenarioError
from tetherdyn.model.parameters import sample_damping_coefficient

MIN_EXTREMA = 3  # usable extrema needed for a decrement
NOISE_MARGIN = 10.0  # crests whose fitted envelope is below this x the noise rms are not used
WINDOW = 0.25  # half-width of the local damped-sinusoid fit around an extremum, in periods
MAX_PASSES = 30  # crest fits: spectral period and no decay first, then the fitted ones until fixed


@dataclass(frozen=True)
class DecayAnalysis:
    """What a free-decay record gives: extrema, period, decrement, damping ratio."""

    extremum_times: np.ndarray  # s, times of the extrema used
    extremum_values: np.ndarray  # record units, values at those extrema
    half_cycle: np.ndarray  # -, index of each extremum in half periods from the first
    amplitudes: np.ndarray  # record units, envelope (distance from the local mean) at each extremum
    damped_period: float  # s, T_d
    log_decrement: float  # -, per period (eq. 3.4)
    log_decrement_error: float  # -, standard error of the fit
    damping_ratio: float  # -, eq. 3.5
    noise: float  # record units, rms scatter of the samples about the local parabolas

    @property
    def damped_frequency(self) -> float:
        """omega_d = 2 pi / T_d [rad/s]."""
        return 2.0 * math.pi / self.damped_period

    @property
    def natural_frequency(self) -> float:
        """omega_n = omega_d / sqrt(1 - zeta^2) [rad/s]."""
        return self.damped_frequency / math.sqrt(1.0 - self.damping_ratio**2)

    @property
    def damping_ratio_error(self) -> float:
        """Standard error of zeta [-] propagated from that of the decrement."""
        lam = self.log_decrement
        return self.log_decrement_error * 4.0 * math.pi**2 / (4.0 * math.pi**2 + lam**2) ** 1.5


@dataclass(frozen=True)
class DampingIdentification:
    """The decay analysis turned into the model's damping coefficients (SI units)."""

    decay: DecayAnalysis
    axial_rigidity: float  # EA [N]
    sample_length: float  # L_s [m]
    axial_damping: float  # BA [N s] = 2 zeta EA / omega_n (measured frequency)
    sample_mass: float | None = None  # m_s [kg], when given
    axial_damping_eq36: float | None = None  # BA [N s] from eq. 3.6 with m_s, when given
    elements: int | None = None  # N of the model
    tether_length: float | None = None  # L [m] of the model

    @property
    def sample_stiffness(self) -> float:
        """k_s = EA / L_s [N/m] (eq. 3.3 for the sample)."""
        return self.axial_rigidity / self.sample_length

    @property
    def sample_damping(self) -> float:
        """A_s = BA / L_s [N s/m], the sample's equivalent dashpot (eqs. 3.6-3.7)."""
        return self.axial_damping / self.sample_length

    @property
    def effective_mass(self) -> float:
        """k_s / omega_n^2 [kg]: the end mass of a massless sample with the measured frequency."""
        return self.sample_stiffness / self.decay.natural_frequency**2

    @property
    def element_length(self) -> float | None:
        """l_j = L / N [m] of the model, when N and L are given."""
        if self.elements is None or self.tether_length is None:
            return None
        return self.tether_length / self.elements

    @property
    def element_damping(self) -> float | None:
        """c_j = BA / l_j [N s/m], eq. 3.7, when N and L are given."""
        el = self.element_length
        return None if el is None else self.axial_damping / el

    def summary(self) -> dict:
        """Flat JSON-friendly dict of the inputs and results (SI units)."""
        d = self.decay
        return {
            "extrema_used": int(d.extremum_times.size), "damped_period_s": d.damped_period,
            "damped_frequency_rad_s": d.damped_frequency,
            "natural_frequency_rad_s": d.natural_frequency, "log_decrement": d.log_decrement,
            "log_decrement_std_error": d.log_decrement_error, "damping_ratio": d.damping_ratio,
            "damping_ratio_std_error": d.damping_ratio_error, "noise_rms": d.noise,
            "axial_rigidity_N": self.axial_rigidity, "sample_length_m": self.sample_length,
            "sample_stiffness_N_m": self.sample_stiffness,
            "effective_mass_kg": self.effective_mass,
            "sample_damping_N_s_m": self.sample_damping, "axial_damping_BA_N_s": self.axial_damping,
            "sample_mass_kg": self.sample_mass, "axial_damping_BA_eq36_N_s": self.axial_damping_eq36,
            "elements": self.elements, "tether_length_m": self.tether_length,
            "element_length_m": self.element_length, "element_damping_N_s_m": self.element_damping,
        }


# --------------------------------------------------------------------------- formulas
def logarithmic_decrement(first_peak: float, later_peak: float, periods: float) -> float:
    """Lambda = ln(x(t) / x(t + nT)) / n (eq. 3.4), from two peak amplitudes n periods apart."""
    return math.log(first_peak / later_peak) / periods


def damping_ratio(log_decrement: float) -> float:
    """zeta = Lambda / sqrt(4 pi^2 + Lambda^2) (eq. 3.5), i.e. 1 / sqrt(1 + (2 pi / Lambda)^2)."""
    return log_decrement / math.sqrt(4.0 * math.pi**2 + log_decrement**2)


def axial_damping_from_frequency(zeta: float, axial_rigidity: float, natural_frequency: float) -> float:
    """BA = 2 zeta EA / omega_n [N s]: exact for every mode of a Kelvin-Voigt tether."""
    return 2.0 * zeta * axial_rigidity / natural_frequency


def axial_damping_from_sample_mass(zeta: float, axial_rigidity: float, sample_length: float,
                                   sample_mass: float) -> float:
    """BA [N s] by eqs. 3.6-3.7 for a sample of length L_s carrying m_s: the model's own rule
    (:func:`tetherdyn.model.parameters.sample_damping_coefficient`), so the two cannot drift apart."""
    return sample_damping_coefficient(zeta, axial_rigidity, sample_length, sample_mass, 0.0)


# --------------------------------------------------------------------------- record analysis
def analyse_decay(time: np.ndarray, displacement: np.ndarray) -> DecayAnalysis:
    """Extrema, period, logarithmic decrement and damping ratio of a free-decay record.

    ``time`` [s] must increase strictly with a near-constant step; ``displacement`` in any
    unit. The record should hold at least three cycles above the noise. Raises ValueError
    with the reason when it cannot be analysed.
    """
    t = np.asarray(time, float)
    x = np.asarray(displacement, float)
    if t.ndim != 1 or t.shape != x.shape or t.size < 16:
        raise ValueError(f"need two equal 1-D columns of at least 16 samples, got {t.shape} and {x.shape}")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(x))):
        raise ValueError("the record holds non-finite values")
    if np.any(np.diff(t) <= 0.0):
        raise ValueError("time must increase strictly")
    step = float(np.median(np.diff(t)))
    period, rate = _dominant_period(x - np.median(x), step), 0.0
    level = None  # ln of the fitted envelope at t = 0 (envelope = exp(level - rate t))
    for _ in range(MAX_PASSES):  # refit the crests with the last period and decay rate
        previous = (period, rate)
        times, values, envelopes, noise = _crests(t, x, period, rate, step)
        if times.size <= MIN_EXTREMA:
            raise ValueError(f"found {times.size} extrema; need at least {MIN_EXTREMA + 1} "
                             "(record at least two cycles of a single decaying oscillation)")
        half = np.round((times - times[0]) / (0.5 * period)).astype(int)
        if level is None:  # the first fit ignores the decay: its misfit is no noise level
            expected, keep = envelopes, np.ones(times.size, bool)
        else:  # select and weight by the fitted envelope: the noisy one would bias both
            expected = np.exp(level - rate * times)
            keep = expected > NOISE_MARGIN * noise
        used = _run(keep, half)
        if used.stop - used.start <= MIN_EXTREMA:
            raise ValueError(f"only {used.stop - used.start} crests stand {NOISE_MARGIN:g}x above "
                             f"the noise (rms {noise:.3g}); need {MIN_EXTREMA + 1}")
        m = half[used].astype(float)
        slope, slope_error, (m_mean, y_mean) = _weighted_line(m, np.log(envelopes[used]),
                                                             expected[used] ** 2)
        period = 2.0 * float(np.polyfit(m, times[used], 1)[0])
        rate = -2.0 * slope / period  # sigma = zeta omega_n = Lambda / T_d [1/s]
        level = y_mean - slope * m_mean + rate * times[0]
        if abs(period - previous[0]) <= 1e-13 * period and abs(rate - previous[1]) <= 1e-12 * abs(rate):
            break
    lam = -2.0 * slope
    return DecayAnalysis(extremum_times=times[used], extremum_values=values[used],
                         half_cycle=half[used] - half[used.start], amplitudes=envelopes[used],
                         damped_period=period, log_decrement=lam,
                         log_decrement_error=2.0 * slope_error, damping_ratio=damping_ratio(lam),
                         noise=noise)


def _run(keep: np.ndarray, half: np.ndarray) -> slice:
    """The first unbroken run of kept crests, one half cycle apart (a gap or a crest lost in
    the noise ends it)."""
    first = int(np.argmax(keep)) if keep.any() else keep.size
    last = first + 1 if first < keep.size else first
    while last < keep.size and keep[last] and half[last] - half[last - 1] == 1:
        last += 1
    return slice(first, last)


def identify_damping(time: np.ndarray, displacement: np.ndarray, *, axial_rigidity: float,
                     sample_length: float, sample_mass: float | None = None,
                     elements: int | None = None, tether_length: float | None = None
                     ) -> DampingIdentification:
    """Analyse a free axial decay of a sample and give BA, A_s and (with N, L) c_j.

    ``axial_rigidity`` EA [N] and ``sample_length`` L_s [m] of the sample; optional
    ``sample_mass`` m_s [kg] for eq. 3.6; optional ``elements`` N and ``tether_length`` L [m]
    of the model for the element coefficient c_j = BA N / L.
    """
    for name, value in (("axial_rigidity", axial_rigidity), ("sample_length", sample_length),
                        ("sample_mass", sample_mass), ("tether_length", tether_length)):
        if value is not None and not (math.isfinite(value) and value > 0.0):
            raise ValueError(f"{name} = {value!r}: must be a positive number")
    if elements is not None and elements < 1:
        raise ValueError(f"elements = {elements}: must be >= 1")
    if (elements is None) != (tether_length is None):
        raise ValueError("give both elements (N) and tether_length (L) for c_j, or neither")
    decay = analyse_decay(time, displacement)
    zeta = decay.damping_ratio
    ba = axial_damping_from_frequency(zeta, axial_rigidity, decay.natural_frequency)
    ba36 = None if sample_mass is None else axial_damping_from_sample_mass(
        zeta, axial_rigidity, sample_length, sample_mass)
    return DampingIdentification(decay=decay, axial_rigidity=axial_rigidity,
                                 sample_length=sample_length, axial_damping=ba,
                                 sample_mass=sample_mass, axial_damping_eq36=ba36,
                                 elements=elements, tether_length=tether_length)


def read_decay_csv(path) -> tuple[np.ndarray, np.ndarray]:
    """Time [s] and displacement columns of a CSV file (the first two columns; one header
    line of names is allowed, ``#`` starts a comment). Raises ScenarioError naming the file."""
    path = Path(path)
    if not path.is_file():
        raise ScenarioError(f"decay record {str(path)!r} not found")
    try:
        data = np.genfromtxt(path, delimiter=",", comments="#", dtype=float, ndmin=2)
    except ValueError as exc:
        raise ScenarioError(f"decay record {str(path)!r}: cannot read it as CSV: {exc}") from None
    if data.shape[1] < 2:
        raise ScenarioError(f"decay record {str(path)!r}: needs two columns, time_s and "
                            f"displacement; found {data.shape[-1]}")
    if not np.all(np.isfinite(data[0, :2])):  # a header line of names reads as NaN
        data = data[1:]
    if data.shape[0] == 0 or not np.all(np.isfinite(data[:, :2])):
        bad = int(np.argmax(~np.all(np.isfinite(data[:, :2]), axis=1))) + 2 if data.shape[0] else 1
        raise ScenarioError(f"decay record {str(path)!r}: line {bad} is not two numbers")
    return data[:, 0].copy(), data[:, 1].copy()


# --------------------------------------------------------------------------- helpers
def _dominant_period(x: np.ndarray, step: float) -> float:
    """Period [s] of the strongest spectral peak (Hann window, 8x zero padding)."""
    n = x.size
    spectrum = np.abs(np.fft.rfft(x * np.hanning(n), 8 * n))
    spectrum[0] = 0.0
    k = int(np.argmax(spectrum))
    if 0 < k < spectrum.size - 1:
        a, b, c = spectrum[k - 1], spectrum[k], spectrum[k + 1]
        k = k + 0.5 * (a - c) / (a - 2.0 * b + c)
    if k <= 0:
        raise ValueError("no oscillation found in the record")
    return 8.0 * n * step / k


def _crests(t: np.ndarray, x: np.ndarray, period: float, rate: float, step: float):
    """Maxima and minima of x in time order: (times, values, envelope amplitudes, rms noise
    about the local fits)."""
    t_max, v_max, e_max, r_max = _maxima(t, x, period, rate, step)
    t_min, v_min, e_min, r_min = _maxima(t, -x, period, rate, step)
    times = np.concatenate([t_max, t_min])
    order = np.argsort(times)
    residuals = np.concatenate([r_max, r_min])
    noise = float(np.sqrt(np.mean(residuals**2))) if residuals.size else 0.0
    return (times[order], np.concatenate([v_max, -v_min])[order],
            np.concatenate([e_max, e_min])[order], noise)


def _maxima(t: np.ndarray, x: np.ndarray, period: float, rate: float, step: float):
    """Crests of x: near the highest sample of each period-long stretch, a least-squares fit
    of a + exp(-rate tau) (b cos(w tau) + c sin(w tau)), w = 2 pi / period, over +-WINDOW
    periods. The crest is where the cosine peaks, tau* = atan2(c, b) / w, and its value the
    offset plus the envelope there, a + E with E = exp(-rate tau*) sqrt(b^2 + c^2): for a
    record of that form the envelopes E fall exactly geometrically, whatever the offset.
    Returns (times, values, envelopes, fit residuals)."""
    half_width = max(int(round(WINDOW * period / step)), 2)
    omega = 2.0 * math.pi / period
    peaks, _ = find_peaks(x, distance=max(int(0.75 * period / step), 1))
    times, values, envelopes, residuals = [], [], [], []
    for p in peaks:
        lo, hi = p - half_width, p + half_width + 1
        if lo < 0 or hi > x.size:
            continue
        tau = t[lo:hi] - t[p]
        envelope = np.exp(-rate * tau)
        basis = np.column_stack([np.ones_like(tau), envelope * np.cos(omega * tau),
                                 envelope * np.sin(omega * tau)])
        coef, *_ = np.linalg.lstsq(basis, x[lo:hi], rcond=None)
        shift = math.atan2(coef[2], coef[1]) / omega
        if abs(shift) > tau[-1]:
            continue  # the crest is outside the window: noise, not a maximum
        envelope_at_crest = math.exp(-rate * shift) * math.hypot(coef[1], coef[2])
        times.append(t[p] + shift)
        values.append(coef[0] + envelope_at_crest)
        envelopes.append(envelope_at_crest)
        residuals.append(x[lo:hi] - basis @ coef)
    res = np.concatenate(residuals) if residuals else np.zeros(0)
    return np.array(times), np.array(values), np.array(envelopes), res


def _weighted_line(x: np.ndarray, y: np.ndarray, weights: np.ndarray):
    """Weighted least-squares line y = y_m + b (x - x_m): (b, standard error of b, (x_m, y_m))."""
    w = weights / weights.sum()
    xm, ym = np.sum(w * x), np.sum(w * y)
    sxx = np.sum(w * (x - xm) ** 2)
    slope = np.sum(w * (x - xm) * (y - ym)) / sxx
    resid = y - (ym + slope * (x - xm))
    error = math.sqrt(np.sum(w * resid**2) / ((x.size - 2) * sxx)) if x.size > 2 else 0.0
    return float(slope), float(error), (float(xm), float(ym))
