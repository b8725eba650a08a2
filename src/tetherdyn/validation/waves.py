"""Case 2: waves on a taut tether (thesis ch. 4).

References (docs/validation.md, case 2):

- axial waves travel at c_a = sqrt(EA / mu) along the unstretched arc length, whatever the
  pretension (the spring is linear);
- transverse waves at c_t = sqrt(T (1 + eps) / mu) along the stretched line (mass per
  stretched length mu / (1 + eps), eps = T / EA);
- a taut string of stretched length L' fixed at both ends has f_n = n c_t / (2 L').

The lumped line is dispersive: omega = (2 c / h) sin(k h / 2). A Gaussian pulse of width
sigma then travels at c (1 - h^2 / (8 sigma^2)) to leading order, and the string's
frequencies are low by (n pi / N)^2 / 24: those are the tolerances (x 1.5).
"""
from __future__ import annotations

import math

import numpy as np

from tetherdyn.solvers.simulate import simulate
from tetherdyn.validation import CaseResult, Check, register
from tetherdyn.validation.common import AIR_DENSITY, EIGEN_FLOOR, GRAVITY, SAFETY, equilibrium, scenario
from tetherdyn.validation.modal import axis_modes

LENGTH = 100.0  # m, unstretched
PULSE_START = 20.0  # m from the base, centre of the initial pulse
PULSE_WIDTH = 2.5  # m, Gaussian sigma
MEASURE = (30.0, 70.0)  # m, nodes whose arrival times are fitted (before any reflection)
PULSE_AMPLITUDE = 1e-3  # m: small, so the line stays linear

# axial: a stiff polymer line stretched 1 % between two pins (tension ~10x its weight)
AXIAL = {"elements": 400, "outer_diameter": 0.02, "wall_density": 1000.0, "youngs_modulus": 1.0e9}
AXIAL_STRAIN = 0.01
# transverse: a light line under a balloon's pull (weight ~1 % of the pull)
TRANSVERSE = {"elements": 200, "outer_diameter": 0.005, "wall_density": 1000.0,
              "youngs_modulus": 9.0e9}
BALLOON = {"diameter": 7.0, "envelope_mass": 20.0, "gas_mass": 30.0, "drag_coefficient": 0.0,
           "added_mass_coefficient": 0.5, "fluid_inertia": False}
# taut string: a very light line stretched 1 % between two pins (weight ~0.1 % of tension)
STRING = {"elements": 40, "outer_diameter": 0.005, "wall_density": 100.0, "youngs_modulus": 9.0e9}
STRING_STRAIN = 0.01
STRING_MODES = 3


def _pinned(name: str, tether: dict, strain: float, **simulation):
    return scenario(name, {"length": LENGTH, **tether}, base={"kind": "fixed"},
                    top={"kind": "pinned", "position": [0.0, 0.0, LENGTH * (1.0 + strain)]},
                    simulation={"initial": "steady", **simulation})


def _fine_simulation(speed: float) -> dict:
    """Explicit high-order integration (no numerical damping), ~50 samples per pulse width."""
    travel = (MEASURE[1] - PULSE_START + 4 * PULSE_WIDTH) / speed
    return {"solver": "dop853", "rtol": 1e-9, "atol_position": 1e-12,
            "output_interval": PULSE_WIDTH / speed / 50.0, "duration": travel}


def peak_times(t: np.ndarray, series: np.ndarray) -> np.ndarray:
    """Time [s] of the maximum of each column of ``series`` (time, node), refined by a
    parabola through the largest sample and its neighbours."""
    k = np.clip(np.argmax(series, axis=0), 1, t.size - 2)
    cols = np.arange(series.shape[1])
    y0, y1, y2 = series[k - 1, cols], series[k, cols], series[k + 1, cols]
    step = t[1] - t[0]
    return t[k] + 0.5 * step * (y0 - y2) / (y0 - 2.0 * y1 + y2)


def _pulse(s: np.ndarray, speed: np.ndarray):
    """Displacement and velocity of a Gaussian pulse at s [m] running towards +s at ``speed``."""
    f = PULSE_AMPLITUDE * np.exp(-0.5 * ((s - PULSE_START) / PULSE_WIDTH) ** 2)
    return f, speed * (s - PULSE_START) / PULSE_WIDTH**2 * f  # -c f'(s)


def _run_pulse(sc, axis: int, coordinate: str, speed_of) -> dict:
    """Launch a pulse along ``axis`` (2 axial, 0 lateral), simulate, return arrival data.

    ``coordinate`` 'material' measures along the unstretched arc, 'physical' along z;
    ``speed_of(model, st)`` gives the local speed at each node for the launch.
    """
    model, st = equilibrium(sc)
    n = model.n_nodes
    s = np.arange(n) * model.tether.element_length
    where = s if coordinate == "material" else st.positions[:, 2] - st.positions[0, 2]
    r, v = st.positions.copy(), np.zeros((n, 3))
    f, fdot = _pulse(where, speed_of(model, st))
    r[:, axis] += f
    v[:, axis] = fdot
    result = simulate(sc, model=model, y0=model.pack(r, v))
    ds = result.dataset
    t = ds["time"].values
    series = ds["position"].values[:, :, axis] - st.positions[None, :, axis]
    sel = (where >= MEASURE[0]) & (where <= MEASURE[1])
    arrivals = peak_times(t, series[:, sel])
    fit = np.polyfit(arrivals, where[sel], 1)
    return {"position": where[sel], "arrival": arrivals, "speed": float(fit[0]),
            "model": model, "steady": st, "h": float(np.mean(np.diff(where)))}


def _dispersion(h: float) -> float:
    """Leading relative slow-down h^2 / (8 sigma^2) of a Gaussian pulse on the lumped line."""
    return h**2 / (8.0 * PULSE_WIDTH**2)


def _wave_checks(kind: str, theory_speed: float, run: dict) -> list[Check]:
    tol = SAFETY * _dispersion(run["h"])
    basis = (f"{SAFETY:g} x lumped-line dispersion h^2/(8 sigma^2), h = {run['h']:.3g} m, "
             f"sigma = {PULSE_WIDTH:g} m")
    far = float(run["position"][-1])
    return [Check(f"{kind} wave speed", theory_speed, run["speed"], tol, "m/s", True, basis),
            Check(f"{kind} arrival time at {far:.1f} m", (far - PULSE_START) / theory_speed,
                  float(run["arrival"][-1]), tol, "s", True, basis)]


def _arrival_data(run: dict, theory_speed: float, label: str) -> dict:
    return {"position": run["position"], "arrival": run["arrival"], "theory_speed": theory_speed,
            "start": PULSE_START, "label": label, "dispersion": _dispersion(run["h"])}


@register("waves-axial", "axial pulse on a taut line: speed and arrival time vs sqrt(EA/mu)",
          plot="arrivals")
def axial() -> CaseResult:
    area = math.pi * AXIAL["outer_diameter"] ** 2 / 4.0
    mu, ea = AXIAL["wall_density"] * area, AXIAL["youngs_modulus"] * area
    theory = math.sqrt(ea / mu)
    sc = _pinned("axial-pulse", AXIAL, AXIAL_STRAIN, **_fine_simulation(theory))
    run = _run_pulse(sc, 2, "material", lambda model, st: theory)
    return CaseResult("", "", _wave_checks("axial", theory, run),
                      data=_arrival_data(run, theory, "distance along the unstretched tether [m]"))


def _balloon_pull() -> float:
    """Net lift [N] of the balloon in the constant-density air: the tether's top tension."""
    volume = math.pi * BALLOON["diameter"] ** 3 / 6.0
    return (AIR_DENSITY * volume - BALLOON["envelope_mass"] - BALLOON["gas_mass"]) * GRAVITY


@register("waves-transverse",
          "transverse pulse on a light tether under a balloon: speed vs sqrt(T/mu)", plot="arrivals")
def transverse() -> CaseResult:
    area = math.pi * TRANSVERSE["outer_diameter"] ** 2 / 4.0
    mu, ea = TRANSVERSE["wall_density"] * area, TRANSVERSE["youngs_modulus"] * area
    pull = _balloon_pull()

    def tension(s):  # T(s) = lift - weight of the tether above s
        return pull - mu * GRAVITY * (LENGTH - s)

    def speed(s):
        t = tension(s)
        return np.sqrt(t * (1.0 + t / ea) / mu)

    mid = 0.5 * sum(MEASURE)  # the pulse sees the tension near mid-span; T is linear in s
    sc = scenario("transverse-pulse", {"length": LENGTH, **TRANSVERSE}, balloon=BALLOON,
                  simulation={"initial": "steady", **_fine_simulation(float(speed(mid)))})
    run = _run_pulse(sc, 0, "physical",
                     lambda model, st: speed(np.arange(model.n_nodes) * model.tether.element_length))
    theory = float(speed(mid))
    return CaseResult("", "", _wave_checks("transverse", theory, run),
                      data=_arrival_data(run, theory, "height above the base [m]"))


@register("waves-string", "taut string (two pins, light tether): lateral frequencies vs n c / 2L",
          plot="checks")
def string() -> CaseResult:
    area = math.pi * STRING["outer_diameter"] ** 2 / 4.0
    mu, ea = STRING["wall_density"] * area, STRING["youngs_modulus"] * area
    tension = ea * STRING_STRAIN  # mean tension: the stretch of a line with linear T is L T_mid / EA
    span = LENGTH * (1.0 + STRING_STRAIN)
    c = math.sqrt(tension * (1.0 + STRING_STRAIN) / mu)
    n = np.arange(1, STRING_MODES + 1)
    theory = n * c / (2.0 * span)
    model, st = equilibrium(_pinned("taut-string", STRING, STRING_STRAIN))
    model_f = axis_modes(model, st.q, "x", STRING_MODES).frequency
    N = STRING["elements"]
    weight = mu * GRAVITY * LENGTH / tension
    checks = [Check(f"f{k}", float(th), float(mf),
                    SAFETY * (k * math.pi / N) ** 2 / 24.0 + weight**2 + EIGEN_FLOOR, "Hz", True,
                    f"{SAFETY:g} x (n pi/N)^2/24 (lumped string, N = {N}) + (weight/T)^2")
              for k, th, mf in zip(n, theory, model_f)]
    return CaseResult("", "", checks)
