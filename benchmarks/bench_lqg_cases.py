"""Output feedback (LQG) against full-state feedback on every study case, and the margins.

For each case type of the VHATB study (``tetherdyn.study.cases``: the six 1-cos gust cases at
their 120 s duration and the whole-profile step, N = 40 as shipped; ``--elements`` to change
it) the nonlinear model is run with the steady thrust held (open loop), the scenario's LQR on
the full state (integral action on) and the gain flown on the Kalman estimate (its weights
changed by ``[control.estimator.weights]``) from the default sensors of
``[control.estimator]`` (noisy, sampled, delayed). Prints the reductions of the
critical parameters, the LQG's as a fraction of the full-state ones, and the simultaneous disk
margins at the plant input of the sampled state-feedback loop and of the LQG loop.

    .venv/bin/python benchmarks/bench_lqg_cases.py [--elements 40] [--json out.json]
"""
from __future__ import annotations

import argparse
import json

from tetherdyn.control.design import design_for_scenario
from tetherdyn.control.lqg import design_lqg, disk_margin, lqg_loop, sampled_omega, state_feedback_loop
from tetherdyn.control.performance import SampledPlant, critical_parameters, reductions
from tetherdyn.control.run_scenario import run as run_scenario
from tetherdyn.model.build import build_model
from tetherdyn.scenarios.loader import load_scenario
from tetherdyn.study.cases import case_types

LOOPS = {"open": {"control.enabled": False}, "full-state": {}, "lqg": {"control.estimator.enabled": True}}
CRIT = ("altitude_deviation_m", "stress_increase_Pa")


def margins(elements: int) -> dict:
    """Disk margins of the sampled loops at the plant input (the design does not depend on the gust)."""
    sc = load_scenario("vhatb-step", {"tether.elements": elements, **LOOPS["lqg"]})
    lm, design = design_for_scenario(sc)
    plant = SampledPlant.from_linear_model(lm, sc.control.interval)
    lqg = design_lqg(lm, design, build_model(sc), sc.control.estimator, sc.control.interval, plant=plant)
    omega = sampled_omega(sc.control.interval)
    return {"full_state_disk_margin": disk_margin(state_feedback_loop(plant.Phi, plant.Gamma_u, design,
                                                                      sc.control.interval), omega),
            "lqg_disk_margin": disk_margin(lqg_loop(lqg), omega), "measured_signals": len(lqg.sensors.names),
            "measured_channels": lqg.n_meas, "delay_intervals": lqg.delay}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--elements", type=int, default=40)
    ap.add_argument("--json", help="write the results to this file")
    args = ap.parse_args()
    out = {"margins": margins(args.elements), "cases": []}
    print(out["margins"], flush=True)
    for case in case_types():
        peaks = {}
        for loop, over in LOOPS.items():
            sc = load_scenario(case.name, {"tether.elements": args.elements, **over})
            peaks[loop] = critical_parameters(run_scenario(sc).dataset)
        red = {loop: reductions({k: peaks["open"][k] for k in CRIT}, {k: peaks[loop][k] for k in CRIT})
               for loop in ("full-state", "lqg")}
        row = {"case": case.name, "peaks": peaks, "reductions": red,
               "lqg_fraction_pct": {k: 100.0 * red["lqg"][f"{k}_reduction_pct"]
                                    / red["full-state"][f"{k}_reduction_pct"] for k in CRIT}}
        out["cases"].append(row)
        print(f"{case.name}: full-state {red['full-state']['altitude_deviation_m_reduction_pct']:.1f} / "
              f"{red['full-state']['stress_increase_Pa_reduction_pct']:.1f} %, LQG "
              f"{red['lqg']['altitude_deviation_m_reduction_pct']:.1f} / "
              f"{red['lqg']['stress_increase_Pa_reduction_pct']:.1f} %"
              f" -> {row['lqg_fraction_pct']['altitude_deviation_m']:.0f} / "
              f"{row['lqg_fraction_pct']['stress_increase_Pa']:.0f} % of full state", flush=True)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(out, fh, indent=1)


if __name__ == "__main__":
    main()
