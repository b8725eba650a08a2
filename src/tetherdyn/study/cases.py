"""Disturbance cases of the VHATB study and the scenarios they run.

Each case type (in-plane = x / out-of-plane = y 1-cos gust in one altitude band, or a step of
the whole profile) has a built-in scenario ``vhatb-<case>.toml`` (ship base) written by
:func:`write_case_scenarios`; the study loads those files and varies only the gust duration
(and, in quick mode, the element count and simulated time) by overrides, so any run of the
study can be repeated with ``tetherdyn run vhatb-<case> --set ...``.

Gust amplitudes follow the fact sheet's discrete-gust suggestion (section 11): 10 m/s at jet
level (low end of 2-3 sigma_severe), 5 m/s near the balloon and over the full height. The step
is a smooth +5 m/s rise of the whole profile along x over 60 s, then held.

The runs use the default integrator (the native Radau IIA of tetherdyn.solvers.simulate): at its
default tolerances the peak increase of the maximum stress in a vhatb gust agrees with DOP853
at rtol 1e-10 to about 1 % (tests/numerics/test_integration_accuracy.py), whereas the SciPy solvers at
the same tolerances put tens of MPa of noise on the sampled stress (docs/performance.md).
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from tetherdyn.scenarios.loader import list_builtin, load_scenario, scenario_to_toml

GUST_START = 60.0  # s of steady state shown before every disturbance
AFTER_GUST = 900.0  # s simulated after the gust ends (a few of the longest lateral periods)
STEP_RISE = 60.0  # s, rise time of the whole-profile step
LONG_RUN = 7200.0  # s, the step (a persistent wind change) runs 2 h: the long-run behaviour
FULL_DURATIONS = (60.0, 120.0, 240.0, 480.0)  # s, spanning the lateral periods (~60-480 s)
QUICK_DURATIONS = (120.0,)
FULL_ELEMENTS = 40
QUICK_ELEMENTS = 10
QUICK_AFTER_GUST = 240.0  # s

BANDS = {  # name: (altitude band [m], taper [m], amplitude [m/s], label)
    "jet": ((10000.0, 14000.0), 1000.0, 10.0, "jet level, 10-14 km"),
    "balloon": ((18000.0, 22000.0), 1000.0, 5.0, "near the balloon, 18-22 km"),
    "full": (None, 0.0, 5.0, "full height"),
}
AXES = {"x": "in-plane", "y": "out-of-plane"}


@dataclass(frozen=True)
class Case:
    """One disturbance case type: a built-in scenario plus the gust it carries."""

    name: str  # scenario name, vhatb-<...>
    title: str
    axis: str  # x | y
    shape: str  # one-minus-cosine | step
    amplitude: float  # m/s
    altitude: tuple | None  # m, band or None for every altitude
    taper: float  # m
    duration: float  # s, gust duration (rise time for the step)

    @property
    def plane(self) -> str:
        return AXES[self.axis]

    def gust(self, duration: float | None = None) -> dict:
        """The gust table for the scenario (``duration`` [s] overrides the case's)."""
        g = {"shape": self.shape, "axis": self.axis, "amplitude": self.amplitude,
             "start": GUST_START, "duration": float(duration or self.duration)}
        if self.altitude is not None:
            g.update(altitude=list(self.altitude), taper=self.taper)
        return g


def case_types() -> list[Case]:
    """The seven case types: 2 planes x 3 bands of 1-cos gust, and the whole-profile step."""
    out = []
    for axis, plane in AXES.items():
        for band, (alt, taper, amp, label) in BANDS.items():
            out.append(Case(f"vhatb-{plane}-{band}", f"{plane} 1-cos gust, {label}, {amp:g} m/s",
                            axis, "one-minus-cosine", amp, alt, taper, FULL_DURATIONS[1]))
    out.append(Case("vhatb-step", "step of the whole profile, +5 m/s along x", "x", "step", 5.0,
                    None, 0.0, STEP_RISE))
    return out


@dataclass(frozen=True)
class Run:
    """One simulation of the study: a case type at one gust duration, open or closed loop."""

    case: Case
    gust_duration: float  # s
    elements: int
    sim_duration: float  # s
    loop: str  # "open" or a weighting name of the LQR study ("closed" = the nominal one)
    margins: bool = False  # also compute the design's loop-at-input margins (cost study)
    seed: int | None = None  # turbulence seed: a turbulence run (no gust) when given

    @property
    def key(self) -> str:
        if self.seed is not None:
            return f"{self.case.name}-S{self.seed}-{self.loop}"
        return f"{self.case.name}-T{self.gust_duration:g}-{self.loop}"

    def overrides(self) -> dict:
        out = {"tether.elements": self.elements, "simulation.duration": self.sim_duration,
               "environment.gusts": [self.case.gust(self.gust_duration)]}
        if self.seed is not None:
            out.update({"environment.gusts": [], "environment.turbulence": {"seed": self.seed}})
        return out


def study_runs(quick: bool, loops: list[str]) -> list[Run]:
    """Every run of the study: each case type x gust duration x loop (the step once, for
    LONG_RUN s)."""
    elements = QUICK_ELEMENTS if quick else FULL_ELEMENTS
    after = QUICK_AFTER_GUST if quick else AFTER_GUST
    durations = QUICK_DURATIONS if quick else FULL_DURATIONS
    runs = []
    for case in case_types():
        for T in ((case.duration,) if case.shape == "step" else durations):
            for loop in loops:
                sim = LONG_RUN if case.shape == "step" else GUST_START + T + after
                runs.append(Run(case, T, elements, sim, loop))
    return runs


def base_scenario_name() -> tuple[str, dict]:
    """The ship-based VHATB scenario: built-in ``vhatb-ship`` if present, else ``vhatb`` with
    ``base.kind = "ship"`` (default ship) and the overrides that make it so."""
    if "vhatb-ship" in dict(list_builtin()):
        return "vhatb-ship", {}
    return "vhatb", {"base.kind": "ship"}


def case_scenario_text(case: Case) -> str:
    """TOML text of the built-in scenario of ``case`` (with a header documenting the gust)."""
    base, overrides = base_scenario_name()
    sim = GUST_START + case.duration + AFTER_GUST
    sc = load_scenario(base, {**overrides, "name": case.name,
                              "description": f"VHATB study case: {case.title}",
                              "tether.elements": FULL_ELEMENTS, "simulation.duration": sim,
                                            "environment.gusts": [case.gust()]})
    band = "every altitude" if case.altitude is None else (
        f"{case.altitude[0]:g}-{case.altitude[1]:g} m with {case.taper:g} m cosine tapers")
    what = ("smooth step (rise time = duration)" if case.shape == "step"
            else "1-cos gust (A/2)(1 - cos(2 pi (t - start)/duration))")
    header = [
        f"# {case.name}: a disturbance case of `tetherdyn study vhatb` (generated by",
        "# tetherdyn.study.cases.write_case_scenarios from the ship-based VHATB scenario).",
        f"# Disturbance: {what} along {case.axis} ({case.plane}), amplitude {case.amplitude:g} m/s,",
        f"# starting at {GUST_START:g} s, applied at {band}.",
        "# The study sweeps the gust duration with --set environment.gusts[0].duration=T for",
        f"# T in {', '.join(f'{d:g}' for d in FULL_DURATIONS)} s (the step keeps its {STEP_RISE:g} s rise);",
        "# Rerun: `tetherdyn run NAME` is the closed loop (the [control] table), add",
        "# --set control.enabled=false for the open loop (the ship's steady thrust held).",
        f"# Base scenario: {base} {overrides or ''}".rstrip(),
        "",
    ]
    return "\n".join(header) + scenario_to_toml(sc)


def write_case_scenarios(folder: Path) -> list[Path]:
    """Write ``vhatb-<case>.toml`` for every case type into ``folder``; returns the paths."""
    folder = Path(folder)
    paths = []
    for case in case_types():
        path = folder / f"{case.name}.toml"
        path.write_text(case_scenario_text(case), encoding="utf-8")
        paths.append(path)
    return paths


if __name__ == "__main__":  # regenerate the built-ins: python -m tetherdyn.study.cases
    from tetherdyn.scenarios.loader import builtin_dir

    for p in write_case_scenarios(builtin_dir()):
        print(p)
