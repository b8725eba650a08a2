"""Sweep machinery: a Monte Carlo sweep of turbulent ``vhatb`` runs on 1 and 2 local Dask
workers, the 1,000-run projection from it, and the per-run overhead of the sweep (Dask, result
store, reuse of the steady start) against a bare simulate() loop.

Prints two tables (numbers only; nothing here asserts on time):

1. scaling (issue 14's targets): seeds of ``vhatb`` at N = 50, 1200 s, its gust replaced by the
   default ``[environment.turbulence]`` (0.5 Hz cut-off), open loop, at ``atol_position`` =
   :data:`SWEEP_ATOL` (its accuracy: ``bench_turbulence.py``), on a local cluster of 1 and
   of 2 worker processes; wall time with the cluster's start, and of the runs once every worker
   has loaded its kernels and solved its start (a first run of each, not counted), and the
   workers' CPU time per run; the 2-worker / 1-worker speed-up (target >= 1.8) and the time of
   1,000 such runs projected from the 2-worker batch (target <= 5 min), from its wall time and,
   for a machine where each worker has a core, from its CPU time;
2. overhead per run on tiny runs (``hanging-chain``, N = 6, 3 s): a bare ``simulate()`` loop,
   the sweep's run function in-process (:func:`tetherdyn.sweep.execute.run_task`: reused start,
   reduction to metrics and histories), and the same runs through a 1-worker Dask cluster with
   the store (submit, transfer, atomic file per run).

    .venv/bin/python benchmarks/bench_sweep.py [--quick]
"""
from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

SWEEP_ATOL = 1e-5  # atol_position of the turbulent sweep: bench_turbulence.py shows its accuracy


def turbulent_tasks(seeds, duration: float = 1200.0):
    """Tasks of ``vhatb`` (N = 50, gust replaced by the default turbulence, atol_position
    :data:`SWEEP_ATOL`) over ``seeds``."""
    from tetherdyn.sweep import spec

    points = [{"environment.turbulence.seed": int(s)} for s in seeds]
    return spec.resolve(spec.SweepSpec("vhatb", points, {
        "tether.elements": 50, "simulation.duration": duration, "environment.gusts": [],
        "simulation.atol_position": SWEEP_ATOL}))


def chain_tasks(n: int):
    from tetherdyn.sweep import spec

    points = [{"environment.gusts[0].duration": 0.3 + 0.05 * i} for i in range(n)]
    return spec.resolve(spec.SweepSpec("hanging-chain", points, {
        "tether.elements": 6, "simulation.duration": 3.0, "simulation.output_interval": 0.05}))


def timed_sweep(tasks, workers: int, warm) -> dict:
    """Wall of the whole sweep (cluster start included) and of the runs after a warm-up run
    per worker (``warm``: tasks, one per worker, run first and not counted), and the CPU
    time the worker processes spent on those runs, per run."""
    from tetherdyn.sweep.execute import ClusterOptions, Runner, dask_client
    from tetherdyn.sweep.store import Store

    with tempfile.TemporaryDirectory() as tmp:
        started = time.perf_counter()
        with dask_client(ClusterOptions(workers=workers)) as client:
            up = time.perf_counter() - started
            runner = Runner(client, Store(Path(tmp)))
            futures = [client.submit(_warm, t, workers=[w], pure=False)
                       for t, w in zip(warm, client.scheduler_info()["workers"])]
            client.gather(futures)
            cpu0 = client.run(time.process_time)
            warmed = time.perf_counter()
            runner.evaluate(tasks)
            runs = time.perf_counter() - warmed
            cpu = sum(client.run(time.process_time).values()) - sum(cpu0.values())
        total = time.perf_counter() - started
    return {"start_s": up, "runs_s": runs, "total_s": total, "per_run_s": runs / len(tasks),
            "cpu_per_run_s": cpu / len(tasks)}


def _warm(task):
    from tetherdyn.sweep.execute import run_task

    run_task(task)
    return True


def scaling(quick: bool) -> None:
    n = 6 if quick else 16
    tasks = turbulent_tasks(range(n))
    warm = turbulent_tasks(range(1000, 1002))  # same family (start reused), other seeds
    print(f"\n1. scaling: {n} turbulent runs of vhatb (seeds), N = 50, 1200 s, open loop, "
          f"atol_position = {SWEEP_ATOL:g}")
    print(f"{'workers':>7} {'cluster start [s]':>18} {'runs [s]':>9} {'per run [s]':>12} "
          f"{'total [s]':>10} {'worker CPU per run [s]':>23}")
    rows = {}
    for workers in (1, 2):
        r = rows[workers] = timed_sweep(tasks, workers, warm[:workers])
        print(f"{workers:>7} {r['start_s']:>18.2f} {r['runs_s']:>9.2f} {r['per_run_s']:>12.3f} "
              f"{r['total_s']:>10.2f} {r['cpu_per_run_s']:>23.3f}")
    print(f"speed-up of the runs, 2 workers / 1: {rows[1]['runs_s'] / rows[2]['runs_s']:.2f}x "
          f"(with the cluster start: {rows[1]['total_s'] / rows[2]['total_s']:.2f}x; target >= 1.8x)")
    print(f"1000 runs on 2 workers, projected from this batch: "
          f"{1000 * rows[2]['per_run_s'] / 60:.1f} min of wall time (+ {rows[2]['start_s']:.0f} s "
          f"cluster start), {1000 * rows[2]['cpu_per_run_s'] / 2 / 60:.1f} min if each worker had "
          f"a core of its own (from the workers' CPU time); target <= 5 min")


def overhead(quick: bool) -> None:
    from tetherdyn.solvers.simulate import simulate
    from tetherdyn.sweep.execute import run_task

    n = 20 if quick else 60
    tasks = chain_tasks(n)
    simulate(tasks[0].scenario)  # kernels loaded
    started = time.perf_counter()
    for t in tasks:
        simulate(t.scenario)
    bare = (time.perf_counter() - started) / n
    started = time.perf_counter()
    for t in tasks:
        run_task(t)
    inproc = (time.perf_counter() - started) / n
    dask1 = timed_sweep(chain_tasks(n), 1, chain_tasks(1))["per_run_s"]
    print(f"\n2. per-run overhead: {n} runs of hanging-chain, N = 6, 3 s")
    print(f"{'route':<44} {'per run [ms]':>12} {'over bare [ms]':>15}")
    for name, value in (("bare simulate() loop", bare), ("run_task in-process (reuse + reduction)", inproc),
                        ("Dask, 1 worker, store (after warm-up)", dask1)):
        print(f"{name:<44} {1e3 * value:>12.2f} {1e3 * (value - bare):>15.2f}")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer and shorter runs")
    args = parser.parse_args(argv)
    scaling(args.quick)
    overhead(args.quick)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
