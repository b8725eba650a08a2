"""`tetherdyn view RUN.nc`: an interactive 3-D view of a run as one offline HTML file."""
from __future__ import annotations

import argparse
from pathlib import Path

from tetherdyn.cli.format import print_json
from tetherdyn.cli.registry import command
from tetherdyn.errors import ScenarioError


def _arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", type=Path, metavar="RUN.nc", help="result file of `tetherdyn run`")
    p.add_argument("--out", type=Path, metavar="FILE.html",
                   help="page to write (default: RUN's stem + '_view.html', next to RUN.nc)")
    p.add_argument("--frames", type=int, default=240, metavar="N",
                   help="at most N time frames, evenly spaced over the run (default 240)")


@command("view", "write an interactive 3-D view of a result file (offline HTML: play, scrub, rotate)",
         _arguments)
def cmd_view(args: argparse.Namespace) -> int:
    if not args.file.is_file():
        raise ScenarioError(f"result file {str(args.file)!r} not found")
    if args.frames < 2:
        raise ScenarioError(f"--frames = {args.frames}: must be at least 2")
    out = args.out if args.out is not None else args.file.with_name(args.file.stem + "_view.html")
    from tetherdyn.plotting.view3d import write_view  # noqa: PLC0415

    path = write_view(args.file, out, max_frames=args.frames)
    if args.json:
        print_json({"source": str(args.file), "view": str(path)})
    else:
        print(path)
    return 0
