"""`tetherdyn plot FILE`: the figures of a result file (tetherdyn.plotting.run)."""
from __future__ import annotations

import argparse
from pathlib import Path

from tetherdyn.cli.format import print_json
from tetherdyn.cli.options import about_option, check_output, output_path
from tetherdyn.cli.progress import Phases
from tetherdyn.cli.registry import command
from tetherdyn.errors import ScenarioError


def _arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", type=Path, metavar="FILE", help="netCDF result of `tetherdyn run`")
    p.add_argument(
        "--out", type=output_path, metavar="DIR",
        help="folder for the figures (default: FILE's stem + '_plots', next to FILE)",
    )
    p.add_argument("--times", type=float, nargs="+", metavar="T", help="times [s] for the snapshot plots")
    p.add_argument("--animate", nargs="?", const=True, type=Path, metavar="FILE",
                   help="also an animation (.gif, or .mp4 with imageio-ffmpeg; default DIR/animation.gif)")


@command("plot", "plot a result file (figures into a folder)", _arguments)
def cmd_plot(args: argparse.Namespace) -> int:
    source: Path = args.file
    if not source.is_file():
        raise ScenarioError(f"result file {str(source)!r} not found")
    outdir = check_output("--out", args.out or source.with_name(source.stem + "_plots"), folder=True,
                          default=args.out is None)

    with Phases() as phase:
        phase(f"reading {source.name}")
        from tetherdyn.plotting.run import plot_run, read_result, select_time_indices

        ds = read_result(source)
        if args.times is not None:
            with about_option("--times"):
                select_time_indices(ds["time"].values, args.times)
        phase("figures" + (" and the animation" if args.animate else ""))
        files = plot_run(ds, outdir, times=args.times, animate=args.animate)
    if args.json:
        print_json({"source": str(source), "outdir": str(outdir), "files": [str(f) for f in files]})
    else:
        for f in files:
            print(f)
    return 0
