"""MPC against the saturated LQR where the ship's thrust limit binds, and the QP solve times.

The study's jet cases (``vhatb-in-plane-jet``, ``vhatb-out-of-plane-jet``: 10 m/s 1-cos gusts
at 10-14 km, 120 s, N = 40 as shipped; ``--elements`` to change it) are run on the nonlinear
model with the steady thrust held (open loop), the scenario's LQR (integral action on; its
command cut by the ship's limits) and the MPC of ``[control.mpc]`` on the same cost, once
with the scenario's weights and once with ten times cheaper thrust (``effort = 0.1``), where
the LQR saturates longer. Prints per run the critical parameters, their reductions, the
updates at which a limit cut the command and, for the MPC, the OSQP solve-time statistics
(median, 95th percentile, largest; the control interval is 1 s).

    .venv/bin/python benchmarks/bench_mpc.py [--elements 40] [--json out.json]
"""
from __future__ import annotations

import argparse
import json
import time
import warnings

from tetherdyn.control.performance import critical_parameters, reductions
from tetherdyn.control.run_scenario import run as run_scenario
from tetherdyn.scenarios.loader import load_scenario

CASES = ("vhatb-in-plane-jet", "vhatb-out-of-plane-jet")
LOOPS = {"open": {"control.enabled": False}, "lqr": {}, "mpc": {"control.mpc.enabled": True}}
EFFORTS = (1.0, 0.1)


def run(case: str, elements: int, effort: float, loop: str) -> dict:
    sc = load_scenario(case, {"tether.elements": elements, "control.weights.effort": effort, **LOOPS[loop]})
    started = time.perf_counter()
    result = run_scenario(sc)
    out = {"case": case, "effort": effort, "loop": loop, "wall_s": time.perf_counter() - started,
           **critical_parameters(result.dataset)}
    out.update({k: v for k, v in result.summary.items()
                if k.startswith("mpc_") or k in ("ship_thrust_fraction", "control_updates_limited")})
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--elements", type=int, default=40)
    ap.add_argument("--json", help="write the rows to this file")
    args = ap.parse_args()
    warnings.simplefilter("ignore", PendingDeprecationWarning)  # osqp's notice about raise_error
    rows = []
    crit = ("altitude_deviation_m", "stress_increase_Pa")
    for case in CASES:
        opened = run(case, args.elements, 1.0, "open")
        rows.append(opened)
        for effort in EFFORTS:
            for loop in ("lqr", "mpc"):
                row = run(case, args.elements, effort, loop)
                row.update(reductions({k: opened[k] for k in crit}, {k: row[k] for k in crit}))
                rows.append(row)
                times = (f" solve median {1e3 * row['mpc_solve_time_median_s']:.2f} ms, p95 "
                         f"{1e3 * row['mpc_solve_time_p95_s']:.2f} ms, "
                         f"max {1e3 * row['mpc_solve_time_max_s']:.2f} ms, "
                         f"{row['mpc_iterations_mean']:.0f} iterations, {row['mpc_fallbacks']} fallbacks"
                         if loop == "mpc" else "")
                print(f"{case} effort {effort:g} {loop}: altitude {row['altitude_deviation_m']:.3f} m "
                      f"({row['altitude_deviation_m_reduction_pct']:.1f} %), stress "
                      f"{row['stress_increase_Pa'] / 1e6:.4f} MPa "
                      f"({row['stress_increase_Pa_reduction_pct']:.1f} %), "
                      f"limited {row['control_updates_limited']}, "
                      f"thrust fraction {row['ship_thrust_fraction']:.3f}"
                      f"{times}; wall {row['wall_s']:.0f} s", flush=True)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(rows, fh, indent=1)


if __name__ == "__main__":
    main()
