"""Cost of the two linearisation routes against the number of elements (issue 6).

For the built-in ``vhatb`` at N = 10 .. 400 elements: the steady solve, then the
closed-form route (hand-derived M, K, C, B assembled sparse, state-space form), the
numerical route with coloured central differences (the default) and, up to
``--dense-max`` elements, the numerical route one column at a time (what a
differentiation without the sparsity pattern costs). Each time is the best of
``--repeat`` runs of the route alone (the steady state is shared), wall clock.
The last column is the largest norm-wise difference between the routes' matrices.

OpenBLAS is limited to one thread (set before numpy loads): on a shared, loaded
machine its thread pool makes dense linear algebra erratic.

    .venv/bin/python benchmarks/bench_linearize.py [--elements 10 50 100 200 400] [--repeat 3]
"""
from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import time  # noqa: E402

from tetherdyn.model.build import build_model  # noqa: E402
from tetherdyn.scenarios.loader import load_scenario  # noqa: E402
from tetherdyn.solvers.linearize import compare, linearize  # noqa: E402
from tetherdyn.solvers.steady import solve_steady  # noqa: E402


def best_time(func, repeat: int):
    """(best wall time [s], last result) of ``repeat`` calls."""
    best, result = float("inf"), None
    for _ in range(repeat):
        start = time.perf_counter()
        result = func()
        best = min(best, time.perf_counter() - start)
    return best, result


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--elements", type=int, nargs="+", default=[10, 25, 50, 100, 200, 400])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--dense-max", type=int, default=100,
                        help="largest N for the column-by-column numerical route")
    args = parser.parse_args(argv)
    print(f"{'N':>4} {'states':>6} {'steady [s]':>10} {'closed [s]':>10} {'coloured [s]':>12} "
          f"{'columns [s]':>11} {'coloured/closed':>15} {'max norm diff':>13}")
    for n in args.elements:
        model = build_model(load_scenario("vhatb", {"tether.elements": n}))
        t_steady, st = best_time(lambda: solve_steady(model), 1)
        t_closed, closed = best_time(lambda: linearize(model, "closed-form", steady=st), args.repeat)
        t_num, num = best_time(lambda: linearize(model, "numerical", steady=st), args.repeat)
        t_dense = float("nan")
        if n <= args.dense_max:
            t_dense, _ = best_time(lambda: linearize(model, "numerical", steady=st, sparse=False), 1)
        diff = max(v["norm"] for v in compare(num, closed).values())
        print(f"{n:>4} {closed.n_states:>6} {t_steady:>10.3f} {t_closed:>10.4f} {t_num:>12.4f} "
              f"{t_dense:>11.3f} {t_num / t_closed:>15.1f} {diff:>13.1e}", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
