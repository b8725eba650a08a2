"""Cost of continuous turbulence on ``vhatb`` (issue 14 speed targets; numbers only).

Prints, for 1200 s runs of the built-in ``vhatb`` at N = 50 with its gust replaced by the
default (design-level) ``[environment.turbulence]``:

1. the turbulence generation time (best of several) and its fraction of one run's wall time
   (target <= 10 %);
2. the time of one turbulent run from the steady state (median over seeds, numba cache warm;
   the steady state, the same for every seed, is solved once and timed apart), at the scenario's
   tolerances (``tolerance_basis = "force"``) and at ``"length"``, with the peak stress
   increase of each (what the looser basis costs in accuracy), and the projection to 1000 runs
   on 2 cores (target <= 5 min, i.e. <= 0.6 s per run per core);
3. for comparison, the same run without turbulence.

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


def scenario(seed: int | None, basis: str = "force"):
    over = {"simulation.duration": DURATION, "tether.elements": ELEMENTS,
            "environment.gusts": [], "simulation.tolerance_basis": basis}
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


def run_times(seeds, basis: str, y0) -> tuple[list[float], list[float], list[float], list[int]]:
    """CPU times [s] of the runs from the shared steady state ``y0`` (generation and
    integration), the integrator's wall times [s], peak stress increases [Pa] and steps, per
    seed."""
    from tetherdyn.model.build import build_model

    cpu, walls, peaks, steps = [], [], [], []
    for seed in seeds:
        sc = scenario(seed, basis)
        model = build_model(sc)
        started = time.process_time()
        res = simulate(sc, model=model, y0=y0)
        cpu.append(time.process_time() - started)
        walls.append(res.summary["wall_time_s"])
        s = res.dataset["max_longitudinal_stress"].values
        peaks.append(float(s.max() - s[0]))
        steps.append(res.summary["steps"])
    return cpu, walls, peaks, steps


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
    rows = {}
    for basis in ("force", "length"):
        cpu, walls, peaks, steps = run_times(seeds, basis, y0)
        rows[basis] = (statistics.median(cpu), statistics.median(walls), peaks,
                       statistics.median(steps))
    from tetherdyn.model.build import build_model

    sc = scenario(None)
    model = build_model(sc)
    started = time.process_time()
    simulate(sc, model=model, y0=y0)
    plain = time.process_time() - started
    print(f"{'tolerance basis':16s} {'run CPU [s]':>11s} {'wall [s]':>9s} {'steps':>7s} "
          f"{'gen/run':>8s} {'1000 runs, 2 cores [min]':>25s} peak stress increase by seed [MPa]")
    for basis, (cpu, wall, peaks, steps) in rows.items():
        print(f"{basis:16s} {cpu:11.3f} {wall:9.3f} {steps:7.0f} {100 * gen / cpu:7.1f}% "
              f"{1000 * cpu / 2 / 60:25.1f} {' '.join(f'{1e-6 * p:.2f}' for p in peaks)}")
    print(f"without turbulence: {plain:.3f} s CPU (integration from the same steady state)")
    print(f"targets: generation <= {100 * TARGET_FRACTION:.0f} % of a run, run <= {TARGET_RUN_S} s "
          f"per core (1000 runs in 5 min on 2 cores)")


if __name__ == "__main__":
    main()
