"""`tetherdyn warm-up`: compile the numba kernels ahead of first use (tetherdyn.solvers.warmup)."""
from __future__ import annotations

import argparse

from tetherdyn.cli.format import print_json, say
from tetherdyn.cli.registry import command


@command("warm-up", "compile (or load) the numba kernels of the main paths once, after install")
def cmd_warm_up(args: argparse.Namespace) -> int:
    from tetherdyn.jit_cache import COMPILE_ESTIMATE  # noqa: PLC0415 (start-up: imported when run)
    from tetherdyn.solvers.warmup import WARM_RUNS, warm_up  # noqa: PLC0415

    what = ", ".join(w for _, _, w in WARM_RUNS)
    say(f"warm-up: compiling or loading the numba kernels ({what}, modes); "
        f"with an empty cache about {COMPILE_ESTIMATE}")
    done = warm_up()
    if args.json:
        print_json({"seconds": done.seconds, "compile_s": done.compile_s, "cold_before": done.cold_before})
    else:
        print(f"warm-up done in {done.seconds:.1f} s ({done.compile_s:.1f} s compiling or loading "
              f"kernels; {len(done.cold_before)} kernel(s) were not in the cache)")
    return 0
