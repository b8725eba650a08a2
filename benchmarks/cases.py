"""The peer cases (a hanging chain, a 20 km balloon tether) built as tetherdyn scenarios.

Same parameters, load conventions and excitation as the MoorDyn driver
(``benchmarks/moordyn_runner.py``), so that the two codes run the same problems:

* loads per unstretched length, weight and buoyancy of the line, drag on the normal
  relative velocity, constant air density (``atmosphere = "constant"``), g = 9.81;
* MoorDyn's ``BA/-zeta`` convention turned into the material coefficient it stands for,
  ``BA = zeta (L/N) sqrt(EA w)`` [N s] (so the physical damping depends on N, as in MoorDyn);
* the balloon as a sphere of the case's volume V, with Cd chosen so that Cd pi D^2/4 equals
  their CdA; added-mass coefficient 0.5; no fluid-inertia force (MoorDyn's grid currents carry
  no fluid acceleration);
* our base is the anchor at z = 0 (theirs is at -25 km; only relative positions matter).

The reference solutions are in ``benchmarks/references.py``, the frequency extraction in
``benchmarks/signals.py``.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

import references

# The peer comparison runs at the length-based tolerances at which its numbers were first
# measured (0.1.0): comparable from release to release; the accuracy columns show what it
# costs against MoorDyn (the default "force" basis resolves element forces, at several times
# the steps on these stiff lines).
TOLERANCE_BASIS = "length"
CHAIN = dict(w=1.0, d=0.01, strain=1e-4, zeta=0.01, rho=1.225, g=9.81, amp=0.001, cycles=16)

# The 20 km tether: line (L, d, w, EA, damping ratio zeta, Cd, CdAx, Ca, CaAx, EI), balloon
# (mass Mb, volume Vb, CdA_b, Ca_b), air (rho, g), wind U with a 1 - cos gust of gust_dU over
# gust_T starting gust_delay into the timed window; MoorDyn's anchor depth, water depth,
# scheme, CFL number and coupling step.
TETHER = dict(L=20000.0, d=0.2, w=5.0, EA=1e9, zeta=0.1, Cd=1.2, CdAx=0.0, Ca=1.0, CaAx=0.0,
              EI=0.0, Mb=20000.0, Vb=1.39e5, CdA_b=1608.0, Ca_b=0.5, rho=1.225, g=9.81,
              U=10.0, gust_dU=5.0, gust_T=60.0, gust_delay=100.0, z_anchor=-25000.0,
              depth=30000.0, scheme="RK4", cfl=0.2, dt_couple=0.5)


def _scenario(data: dict, source_dir: Path | None = None):
    from tetherdyn.scenarios.schema.scenario import Scenario

    sc = Scenario.model_validate(data)
    sc._source_dir = source_dir
    return sc


# --------------------------------------------------------------------------- hanging chain
def chain_setup(L: float, N: int, cycles: float = CHAIN["cycles"]) -> dict:
    """Derived numbers of the chain case (both codes use these): wet gravity, EA for the
    given top strain, the theory frequencies, the output interval (T1 / 256), the pulse
    (one mode-2 period, whole output intervals) and the MoorDyn-style damping BA."""
    p = CHAIN
    A = math.pi * p["d"] ** 2 / 4
    g_eff = p["g"] * (1 - p["rho"] * A / p["w"])
    EA = p["w"] * g_eff * L / p["strain"]
    f_cont = references.chain_frequencies_continuum(L, g_eff, 4)
    f_lump = references.chain_frequencies_lumped(N, L, p["w"], g_eff, EA, 4)
    T1 = 1.0 / f_cont[0]
    dt_out = T1 / 256.0
    n_pulse = int(math.ceil((1.0 / f_cont[1]) / dt_out))
    tau = n_pulse * dt_out
    n_free = int(math.ceil(cycles * T1 / dt_out))
    return dict(L=L, N=N, A=A, g_eff=g_eff, EA=EA, f_cont=f_cont, f_lump=f_lump, dt_out=dt_out,
                n_pulse=n_pulse, tau=tau, n_free=n_free, amp=p["amp"] * L,
                BA=p["zeta"] * (L / N) * math.sqrt(EA * p["w"]),
                duration=(n_pulse + n_free) * dt_out)


def chain_scenario(L: float, N: int, workdir: Path, *, solver: str = "auto", rtol: float = 1e-6,
                   atol_position: float = 1e-6, cycles: float = CHAIN["cycles"]):
    """The hanging chain: our base (node 0) is the chain's top, moved by the case's pulse.

    The top makes one raised-cosine excursion of amplitude 0.001 L lasting n_pulse output
    intervals, given (like the MoorDyn driver) as a piecewise-linear table at the output
    interval; node N is the free tip.
    """
    s = chain_setup(L, N, cycles)
    p = CHAIN
    workdir.mkdir(parents=True, exist_ok=True)
    table = workdir / f"chain_pulse_L{L:g}_N{N}.csv"
    ts = np.arange(s["n_pulse"] + 1) * s["dt_out"]
    xs = 0.5 * s["amp"] * (1 - np.cos(2 * np.pi * ts / s["tau"]))
    xs[-1] = 0.0
    with open(table, "w") as f:
        f.write("time_s,x_m,y_m,z_m\n")
        for t, x in zip(ts, xs):
            f.write(f"{t:.17g},{x:.17g},0,0\n")
    data = {
        "name": f"peers-chain-L{L:g}-N{N}",
        "environment": {"atmosphere": "constant", "air_density": p["rho"], "gravity": p["g"],
                        "wind": {"profile": "uniform", "speed": 0.0}},
        "tether": {"model": "extensible", "length": L, "elements": N,
                   "outer_diameter": p["d"], "inner_diameter": 0.0,
                   "wall_density": p["w"] / s["A"], "youngs_modulus": s["EA"] / s["A"],
                   "axial_damping": s["BA"], "bending": False, "drag_coefficient": 0.0,
                   "tangential_drag_coefficient": 0.0, "added_mass_coefficient": 0.0,
                   "buoyancy": True, "slack": True},
        "base": {"kind": "prescribed", "position": [0.0, 0.0, 0.0],
                 "motion": {"kind": "table", "file": str(table)}},
        "top": {"kind": "free"},
        "simulation": {"duration": s["duration"], "output_interval": s["dt_out"],
                       "initial": "vertical", "solver": solver, "rtol": rtol,
                       "atol_position": atol_position, "tolerance_basis": TOLERANCE_BASIS},
    }
    return _scenario(data, workdir), s


def chain_equilibrium(model) -> np.ndarray:
    """Exact static state of the hanging lumped chain (node 0 at the origin, tip below).

    Element j carries the wet weight of the nodes below it: the tether's loads are lumped
    half to each end of an element, so T_j = (N - j + 1/2) w l g_eff for element j = 1..N.
    """
    n_el = model.n_nodes - 1
    l0 = model.l0
    wet = (model.tether.mass_per_length - model.atmosphere.params[1] * model.tether.outer_area) \
        * model.gravity
    r = np.zeros((model.n_nodes, 3))
    for j in range(1, n_el + 1):
        tension = wet * np.sum(l0[j - 1:]) - 0.5 * wet * l0[j - 1]
        r[j, 2] = r[j - 1, 2] - (l0[j - 1] + tension / model.k[j - 1])
    return model.pack(r)


# --------------------------------------------------------------------------- 20 km tether
def tether_params() -> dict:
    return dict(TETHER)


def tether_scenario(case: str, N: int, *, duration: float = 600.0, gust: bool = True,
                    gust_start: float | None = None, solver: str = "auto", rtol: float = 1e-6,
                    atol_position: float = 1e-6, output_interval: float = 0.5):
    """The 20 km balloon tether of ``moordyn_tether.py``, case A (no line drag) or B.

    The gust (case B) rises 10 -> 15 -> 10 m/s over 60 s, ``gust_delay`` = 100 s into the run
    (our run starts from the steady state, where MoorDyn's timed window starts).
    """
    p = tether_params()
    A = math.pi * p["d"] ** 2 / 4
    D = (6.0 * p["Vb"] / math.pi) ** (1.0 / 3.0)
    cd_b = p["CdA_b"] / (math.pi * D * D / 4.0)
    gusts = []
    if gust:
        gusts.append({"shape": "one-minus-cosine", "axis": "x", "amplitude": p["gust_dU"],
                      "start": p["gust_delay"] if gust_start is None else gust_start,
                      "duration": p["gust_T"]})
    data = {
        "name": f"peers-tether-{case}-N{N}",
        "environment": {"atmosphere": "constant", "air_density": p["rho"], "gravity": p["g"],
                        "wind": {"profile": "uniform", "speed": p["U"]}, "gusts": gusts},
        "tether": {"model": "extensible", "length": p["L"], "elements": N,
                   "outer_diameter": p["d"], "inner_diameter": 0.0,
                   "wall_density": p["w"] / A, "youngs_modulus": p["EA"] / A,
                   "axial_damping": p["zeta"] * (p["L"] / N) * math.sqrt(p["EA"] * p["w"]),
                   "bending": False,
                   "drag_coefficient": 0.0 if case == "A" else p["Cd"],
                   "tangential_drag_coefficient": p["CdAx"],
                   "added_mass_coefficient": p["Ca"], "buoyancy": True, "slack": True},
        "balloon": {"diameter": D, "envelope_mass": p["Mb"], "payload_mass": 0.0,
                    "gas_mass": 0.0, "drag_coefficient": cd_b,
                    "added_mass_coefficient": p["Ca_b"], "fluid_inertia": False},
        "base": {"kind": "fixed", "position": [0.0, 0.0, 0.0]},
        "top": {"kind": "balloon"},
        "simulation": {"duration": duration, "output_interval": output_interval,
                       "initial": "steady", "solver": solver, "rtol": rtol,
                       "atol_position": atol_position, "tolerance_basis": TOLERANCE_BASIS},
    }
    return _scenario(data)


def tether_reference(case: str) -> dict:
    """Steady reference of the 20 km tether: Irvine's elastic catenary (case A, no line
    drag) or the drag-cable ODE (case B). The balloon pulls with its net lift
    B = (rho V - M) g up and its drag D = 1/2 rho CdA U^2 downwind."""
    p = tether_params()
    cd = 0.0 if case == "A" else p["Cd"]
    area = math.pi * p["d"] ** 2 / 4
    wet = (p["w"] - p["rho"] * area) * p["g"]
    lift = (p["rho"] * p["Vb"] - p["Mb"]) * p["g"]
    drag = 0.5 * p["rho"] * p["CdA_b"] * p["U"] ** 2
    if cd == 0.0 and p["CdAx"] == 0.0:
        x, z, t = references.elastic_catenary(drag, lift - wet * p["L"], wet, p["EA"],
                                              np.array([0.0, p["L"]]))
        return dict(method="Irvine closed form", top=np.array([x[1], 0.0, z[1]]), T_top=t[1],
                    T_anchor=t[0], B=lift, D=drag)
    r = references.drag_cable([drag, 0.0, lift], p["L"], p["w"], p["d"], p["EA"], p["rho"],
                              p["g"], [p["U"], 0.0, 0.0], cd, p["CdAx"])
    return dict(method="drag-cable ODE", top=r["top"], T_top=float(np.linalg.norm(r["F_top"])),
                T_anchor=float(np.linalg.norm(r["F_anchor"])), B=lift, D=drag)


# --------------------------------------------------------------------------- vhatb
def vhatb_scenario(N: int, duration: float = 600.0, gust_start: float = 100.0, **sim):
    """The built-in ``vhatb`` at N elements, its cross-wind jet gust moved to ``gust_start``."""
    from tetherdyn.scenarios import load_scenario

    overrides = {"tether.elements": N, "simulation.duration": duration,
                 "environment.gusts[0].start": gust_start}
    overrides.update({f"simulation.{k}": v for k, v in sim.items()})
    return load_scenario("vhatb", overrides)
