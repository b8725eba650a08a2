"""Newton iterations and wall time of the steady solve on the hard cases (issue 17).

MoorPy's suspended catenary cases 3-9 and the mirror of 5 (inputs and scenario of
tests/solvers/test_catenary_peer.py) at N = 50, 200, 800, our own U-shaped and buoyant lines at
N = 40, 160, the 23 km sea-skimming vhatb tether (N = 50) and, for reference, the 20 km
vhatb. Each row: the start that converged, the Newton iterations over all starts and
continuation steps, the median wall time of ``--repeat`` solves (``solve_steady`` alone,
from the default start, after one warm-up solve that compiles the kernels).

    .venv/bin/python benchmarks/bench_steady_hard.py [--repeat 3] [--quick]
"""
from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests" / "solvers"))

from test_catenary_peer import CASES, OWN, catenary_scenario  # noqa: E402
from tetherdyn.model.build import build_model  # noqa: E402
from tetherdyn.scenarios.loader import load_scenario  # noqa: E402
from tetherdyn.solvers.steady import solve_steady, with_length  # noqa: E402


def measure(label: str, scenario, repeat: int) -> str:
    model = build_model(scenario)
    st = solve_steady(model)
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        st = solve_steady(model)
        times.append(time.perf_counter() - start)
    return (f"| {label} | {scenario.tether.elements} | {st.converged} | {st.start} | "
            f"{st.iterations} | {statistics.median(times):.3g} |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--quick", action="store_true", help="N = 50 only, no 23 km case")
    args = parser.parse_args()
    print("| case | N | converged | start | iterations | median wall time [s] |")
    print("|---|---|---|---|---|---|")
    for name, case in CASES.items():
        for n in (50,) if args.quick else (50, 200, 800):
            print(measure(f"MoorPy {name}", catenary_scenario(*case, n), args.repeat), flush=True)
    for name, case in OWN.items():
        for n in (40,) if args.quick else (40, 160):
            print(measure(name, catenary_scenario(*case, n), args.repeat), flush=True)
    vhatb = load_scenario("vhatb")
    if not args.quick:
        print(measure("vhatb, 23 km", with_length(vhatb, 23000.0), args.repeat), flush=True)
    print(measure("vhatb, 20 km", vhatb, args.repeat), flush=True)


if __name__ == "__main__":
    main()
