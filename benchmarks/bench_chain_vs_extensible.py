"""Wall time of the inextensible chain and of the extensible model at rising EA.

The comparison cases of tests/model/test_extensible_vs_inextensible.py (``--quick``: 5
elements) or the built-in scenarios hanging-chain (20 elements) and lab-balloon (10
elements) (default), 10 first-mode periods each, static strains 1e-2, 1e-3, 1e-4 (or
``--strains``), tolerances rtol = 1e-7, atol_position = 1e-9. Prints one table row per
run: the solver ``simulate`` chose, its wall time, the tip-motion difference from the
chain and the static tip offset (see tetherdyn.analysis.chain_vs_extensible.compare_with_extensible).
``--plot FILE`` writes the figure.

    .venv/bin/python benchmarks/bench_chain_vs_extensible.py [--quick] [--plot out.png]
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from tetherdyn.analysis.chain_vs_extensible import compare_with_extensible
from tetherdyn.plotting.chain import plot_extensible_comparison
from tetherdyn.scenarios.loader import load_scenario

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from test_extensible_vs_inextensible import (  # noqa: E402
    STRAINS,
    TOLERANCES,
    balloon_period,
    hanging_chain_case,
    hanging_chain_period,
    tethered_balloon_case,
)


def cases(quick: bool) -> list:
    """(scenario, duration [s]) of the hanging chain and the tethered balloon."""
    if quick:
        return [hanging_chain_case(), tethered_balloon_case()]
    tolerances = {f"simulation.{k}": v for k, v in TOLERANCES.items()}
    chain = load_scenario("hanging-chain", {**tolerances, "tether.elements": 20,
                                            "simulation.output_interval": 0.02})
    balloon = load_scenario("lab-balloon", {**tolerances, "tether.elements": 10,
                                            "simulation.output_interval": 0.05})
    return [(chain, 10 * hanging_chain_period(chain)), (balloon, 10 * balloon_period(balloon))]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="the test cases (5 elements)")
    parser.add_argument("--strains", type=float, nargs="+", default=STRAINS, metavar="S",
                        help="static strains T_max / EA of the extensible runs")
    parser.add_argument("--plot", type=Path, metavar="FILE", help="write the comparison figure")
    args = parser.parse_args(argv)
    results = []
    print(f"{'case':<16} {'model':<12} {'N':>3} {'strain':>8} {'EA [N]':>10} {'solver':>7} "
          f"{'wall [s]':>9} {'difference':>11} {'offset [m]':>11}")
    for scenario, duration in cases(args.quick):
        c = compare_with_extensible(scenario, args.strains, duration)
        results.append(c)
        n = scenario.tether.elements
        print(f"{c.scenario_name:<16} {'chain':<12} {n:>3} {'-':>8} {'inf':>10} {c.solver_chain:>7} "
              f"{c.wall_time_chain:>9.2f} {'-':>11} {'-':>11}")
        for k, strain in enumerate(c.strain):
            print(f"{c.scenario_name:<16} {'extensible':<12} {n:>3} {strain:>8.0e} "
                  f"{c.axial_rigidity[k]:>10.3g} {c.solver_extensible[k]:>7} "
                  f"{c.wall_time_extensible[k]:>9.2f} {c.difference[k]:>11.2e} {c.offset[k]:>11.2e}",
                  flush=True)
    if args.plot:
        print(f"figure: {plot_extensible_comparison(results, args.plot)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
