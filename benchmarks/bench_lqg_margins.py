"""Disk margin at the plant input against the recovery noise q and the output-feedback gain's
weights (docs/control.md, section 10), with the nonlinear 120 s jet gusts on request.

For each design (the scenario's weights with some keys replaced, as ``[control.estimator.weights]``
does, and a recovery thrust q) on vhatb-ship with the default sensors: the simultaneous disk
margins of the sampled state-feedback loop of that gain and of its LQG loop, and, with
``--nonlinear``, the altitude / stress reductions of the LQG loop (noisy, sampled, delayed
sensors) on the in-plane and out-of-plane 120 s jet-level gusts, also as a percentage of the
scenario's full-state loop. ``--set KEY=VALUE`` changes every design's scenario as the CLI's
does (e.g. ``--set control.estimator.rolloff=0.3``, the roll-off designed into the gain).

    .venv/bin/python benchmarks/bench_lqg_margins.py [--elements 10] [--set KEY=VALUE ...] [--nonlinear]
        [--json out.json]
"""
from __future__ import annotations

import argparse
import json

# (changes to [control.weights], recovery thrust q [N])
DESIGNS = [({}, 1.0e6), ({}, 1.0e7), ({"effort": 3.0}, 3.0e6), ({"ship_speed": 0.5}, 1.0e6),
           ({"ship_speed": 0.5}, 1.5e6), ({"ship_speed": 0.5}, 3.0e6)]
GUSTS = [("in-plane", 120.0), ("out-of-plane", 120.0)]


def main() -> None:
    from tetherdyn.control.closed_loop import compare_open_closed
    from tetherdyn.control.comparison import feedback_laws, gust_case
    from tetherdyn.control.lqg import sampled_omega, state_feedback_loop
    from tetherdyn.control.margins import disk_margin
    from tetherdyn.scenarios.loader import load_scenario, parse_override

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--elements", type=int, default=10)
    ap.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--nonlinear", action="store_true", help="also run the 120 s gusts (slow)")
    ap.add_argument("--json", help="write the results to this file")
    args = ap.parse_args()
    base = load_scenario("vhatb-ship", {"tether.elements": args.elements})
    full = {}
    if args.nonlinear:
        design = feedback_laws(base, ("full-state",), 1.0)["full-state"][0]
        for gust in GUSTS:
            full[gust] = compare_open_closed(gust_case(base, *gust), design)
            print(f"full state {gust[0]} {gust[1]:g} s: "
                  f"{full[gust]['altitude_deviation_m_reduction_pct']:.1f} / "
                  f"{full[gust]['stress_increase_Pa_reduction_pct']:.1f} %", flush=True)
    rows = []
    for changes, q in DESIGNS:
        over = {"tether.elements": args.elements, "control.estimator.recovery_thrust": q,
                "control.estimator.weights": changes, **dict(parse_override(s) for s in args.overrides)}
        sc = load_scenario("vhatb-ship", over)
        laws = feedback_laws(sc, ("full-state", "output"), sc.control.interval)
        design, lqg, _ = laws["output"]
        dt = sc.control.interval
        row = {"weights": changes, "recovery_thrust_N": q, "lqg_disk_margin": laws["output"][2],
               "target_disk_margin": disk_margin(  # the state-feedback loop of the same gain
                   state_feedback_loop(lqg.plant.Phi, lqg.plant.Gamma_u, design, dt), sampled_omega(dt))}
        line = (f"weights {changes or 'scenario'}, q = {q:.1e} N: disk margin state feedback "
                f"{row['target_disk_margin']:.3f}, LQG {row['lqg_disk_margin']:.3f}")
        for gust in full:
            r = compare_open_closed(gust_case(sc, *gust), design, lqg=lqg, open_loop=full[gust]["open"])
            red = [r[f"{k}_reduction_pct"] for k in ("altitude_deviation_m", "stress_increase_Pa")]
            ref = [full[gust][f"{k}_reduction_pct"] for k in ("altitude_deviation_m", "stress_increase_Pa")]
            row[f"{gust[0]}_reductions_pct"] = red
            share = [100.0 * a / b for a, b in zip(red, ref)]
            row[f"{gust[0]}_of_full_state_pct"] = share
            line += f"; {gust[0]} {red[0]:.1f} / {red[1]:.1f} % ({share[0]:.0f} / {share[1]:.0f} %)"
        print(line, flush=True)
        rows.append(row)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(rows, fh, indent=1)


if __name__ == "__main__":
    main()
