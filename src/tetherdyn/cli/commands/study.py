"""`tetherdyn study vhatb`: the 20 km case study and its report (tetherdyn.study)."""
from __future__ import annotations

import argparse
import os
from pathlib import Path

from tetherdyn.cli import interrupts
from tetherdyn.cli.format import print_json, say
from tetherdyn.cli.options import check_output, output_path
from tetherdyn.cli.progress import Phases
from tetherdyn.cli.registry import command
from tetherdyn.errors import ScenarioError

STUDIES = ("vhatb",)


def _arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("study", metavar="STUDY", help=f"which study: {', '.join(STUDIES)}")
    p.add_argument("--out", type=output_path, metavar="DIR", help="output folder (default: results/<STUDY>-study)")
    p.add_argument("--quick", action="store_true", help="few elements, one gust duration, short runs (< 3 min)")
    p.add_argument("--workers", type=int, metavar="N", default=None,
                   help="parallel processes (default: the number of CPUs, at most 4)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")


@command("study", "run a case study (steady state, gust cases open/closed loop) and write its report", _arguments)
def cmd_study(args: argparse.Namespace) -> int:
    if args.study not in STUDIES:
        raise ScenarioError(f"study = {args.study!r} is not known", [f"available studies: {', '.join(STUDIES)}"])
    workers = args.workers if args.workers is not None else min(os.cpu_count() or 1, 4)
    if workers < 1:
        raise ScenarioError(f"--workers = {workers}: must be at least 1")
    out = check_output("--out", args.out or Path("results") / f"{args.study}-study", folder=True,
                       default=args.out is None)
    with interrupts.deferred():  # Ctrl-C inside a library import acts after it
        from tetherdyn.study.runner import Interrupted
        from tetherdyn.study.vhatb import run_study

    try:  # Ctrl-C and SIGTERM (tetherdyn.cli.main) end the workers and keep the finished runs
        with Phases() as phase:
            study = run_study(out, quick=args.quick, workers=workers, progress=not args.no_progress,
                              announce=None if args.no_progress else phase)
            if not args.no_progress:
                phase.done()
    except Interrupted as exc:
        raise KeyboardInterrupt(f"{exc.finished} of {exc.total} runs finished and kept in "
                                f"{out / 'runs'}; the same command resumes") from None
    except KeyboardInterrupt:
        raise KeyboardInterrupt("stopped before the runs started") from None
    report = {"summary": study.get("summary", []), "out": str(out), "report_md": str(out / "report.md"), "report_html": str(out / "report.html"),
              "mode": study["mode"], "wall_time_s": study["wall_time_s"],
              "runs": len(study["runs"]),
              "failed": [r["key"] for r in study["runs"] if r["status"] not in ("completed",)]}
    if args.json:
        print_json(report)
    else:
        print("\n".join(report.pop("summary")))
        for k, v in report.items():
            print(f"{k:<12} {v}")
    bad = [r for r in study["runs"] if r["status"] in ("failed", "error")]
    for r in bad:
        say(f"run {r['key']} {r['status']}: {r['message']}")
    return 1 if bad else 0
