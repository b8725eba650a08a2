"""Cost of continuous turbulence on ``vhatb`` (issue 14 speed targets; numbers only).

Prints, for 1200 s runs of the built-in ``vhatb`` at N = 50 with its gust replaced by the
default (design-level) ``[environment.turbulence]``:

1. the turbulence generation time (best of several) and its fraction of one run's wall time
   (target <= 10 %);
2. the time of one turbulent run from the steady state (median over seeds, numba cache warm;
   the steady state, the same for every seed, is solved once and timed apart), at the scenario's
   tolerances (``tolerance_basis = "force"``), at the sweeps' ``atol_position`` (:data:`SWEEP_ATOL`)
   and at ``"length"``, with the peak stress increase of each, and the projection to 1000 runs
   on 2 cores (target <= 5 min, i.e. <= 0.6 s per run per core);
3. for comparison, the same run without turbulence;
4. accuracy: the altitude deviation and peak stress increase of each seed at each setting
   against a converged run of that seed (rtol = atol_position = 1e-9, "force" basis), in %
   (the project's bound for what a user reads: 0.1 %).

Times are CPU seconds of this process (``time.process_time``; the integrator's wall time is
printed beside them): on a shared machine the wall time also counts the other processes.

    .venv/bin/python benchmarks/bench_turbulence.py [--quick]
"""
from __future__ import annotations

import argparse
import statistics
import time

from tetherdyn.scenarios.loader import load_scenario
from tetherdyn.solvers.simulate import initial_state, simulate

DURATION = 1200.0
ELEMENTS = 50
TARGET_FRACTION = 0.10
TARGET_RUN_S = 0.6  # 1000 runs in 5 min on 2 cores


REFERENCE = {"simulation.rtol": 1e-9, "simulation.atol_position": 1e-9}  # the converged run
SWEEP_ATOL = 1e-5  # atol_position of turbulent Monte Carlo sweeps (bench_sweep.py)
# the tolerances compared: the scenario's defaults ("force" basis, rtol = atol_position = 1e-6),
# the sweeps' looser atol_position, and the coordinate-only "length" basis
SETTINGS = {"force (default)": {},
            f"force, atol {SWEEP_ATOL:g}": {"simulation.atol_position": SWEEP_ATOL},
            "length": {"simulation.tolerance_basis": "length"}}


def scenario(seed: int | None, settings: dict | None = None):
    over = {"simulation.duration": DURATION, "tether.elements": ELEMENTS,
            "environment.gusts": [], **(settings or {})}
    if seed is not None:
        over["environment.turbulence.seed"] = seed
    return load_scenario("vhatb", over)


def generation_time(repeat: int) -> tuple[float, int]:
    """Best CPU time [s] of generating the field on the steady state's node altitudes, and
    the number of grid values."""
    from tetherdyn.model.build import build_model

    sc = scenario(0)
    model = build_model(sc)
    y0, _ = initial_state(model)
    r, _ = model.nodes(0.0, y0)
    best = float("inf")
    for _ in range(repeat):
        started = time.process_time()
        wind = model.wind_field.with_turbulence(sc.environment.turbulence, r[:, 2], DURATION,
                                                sc.balloon.diameter)
        best = min(best, time.process_time() - started)
    return best, wind.turbulence.values.size


def steady_start() -> tuple[object, float]:
    """The steady state every seed starts from (it depends on neither the seed nor the
    tolerances), and its CPU time [s]."""
    from tetherdyn.model.build import build_model

    started = time.process_time()
    y0, _ = initial_state(build_model(scenario(None)))
    return y0, time.process_time() - started


def run_times(seeds, settings: dict, y0) -> dict[str, list]:
    """CPU times [s] of the runs from the shared steady state ``y0`` (generation and
    integration), the integrator's wall times [s], steps, peak stress increases [Pa] and peak
    altitude deviations [m], per seed."""
    from tetherdyn.analysis.metrics import critical_parameters
    from tetherdyn.model.build import build_model

    out = {"cpu": [], "wall": [], "steps": [], "stress": [], "altitude": []}
    for seed in seeds:
        sc = scenario(seed, settings)
        model = build_model(sc)
        started = time.process_time()
        res = simulate(sc, model=model, y0=y0)
        out["cpu"].append(time.process_time() - started)
        out["wall"].append(res.summary["wall_time_s"])
        out["steps"].append(res.summary["steps"])
        crit = critical_parameters(res.dataset)
        out["stress"].append(crit["stress_increase_Pa"])
        out["altitude"].append(crit["altitude_deviation_m"])
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="two seeds instead of five")
    args = ap.parse_args()
    seeds = range(2 if args.quick else 5)
    simulate(scenario(0))  # compile or load the kernels outside the timings
    gen, size = generation_time(5)
    print(f"vhatb, N = {ELEMENTS}, {DURATION:g} s, default [environment.turbulence] "
          f"(von Karman, severe 1e-5, 0.5 Hz cut-off)")
    print(f"turbulence generation: {1e3 * gen:.1f} ms CPU for {size} grid values")
    y0, steady_cpu = steady_start()
    print(f"steady state (shared by every seed): {steady_cpu:.3f} s CPU")
    rows = {label: run_times(seeds, settings, y0) for label, settings in SETTINGS.items()}
    from tetherdyn.model.build import build_model

    sc = scenario(None)
    model = build_model(sc)
    started = time.process_time()
    simulate(sc, model=model, y0=y0)
    plain = time.process_time() - started
    print(f"{'tolerances':22s} {'run CPU [s]':>11s} {'wall [s]':>9s} {'steps':>7s} "
          f"{'gen/run':>8s} {'1000 runs, 2 cores [min]':>25s} peak stress increase by seed [MPa]")
    for label, r in rows.items():
        cpu = statistics.median(r["cpu"])
        print(f"{label:22s} {cpu:11.3f} {statistics.median(r['wall']):9.3f} "
              f"{statistics.median(r['steps']):7.0f} {100 * gen / cpu:7.1f}% "
              f"{1000 * cpu / 2 / 60:25.1f} {' '.join(f'{1e-6 * p:.2f}' for p in r['stress'])}")
    print(f"without turbulence: {plain:.3f} s CPU (integration from the same steady state)")
    print(f"targets: generation <= {100 * TARGET_FRACTION:.0f} % of a run, run <= {TARGET_RUN_S} s "
          f"per core (1000 runs in 5 min on 2 cores)")
    ref = run_times(seeds, REFERENCE, y0)
    print(f"\naccuracy against converged runs (rtol = atol_position = {REFERENCE['simulation.rtol']:g}, "
          f"median {statistics.median(ref['cpu']):.1f} s CPU, {statistics.median(ref['steps']):.0f} "
          f"steps); error by seed [%], bound 0.1 %")
    print(f"{'tolerances':22s} {'altitude deviation':>30s} {'peak stress increase':>30s}")
    for label, r in rows.items():
        errors = [" ".join(f"{100 * (a / b - 1):+.3f}" for a, b in zip(r[key], ref[key]))
                  for key in ("altitude", "stress")]
        print(f"{label:22s} {errors[0]:>30s} {errors[1]:>30s}")
    print(f"{'converged':22s} {' '.join(f'{a:.2f}' for a in ref['altitude']):>30s} "
          f"{' '.join(f'{1e-6 * p:.3f}' for p in ref['stress']):>30s}  (m, MPa)")


if __name__ == "__main__":
    main()
