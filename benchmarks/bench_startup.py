"""``make bench`` (start-up part): each command as a whole process, warm, against the targets of
issue 16 (``--help`` and ``scenarios`` <= 0.3 s; ``run vhatb --duration 10``, ``steady vhatb``
and ``modes vhatb`` <= 1.0 s; ``control vhatb-ship --robustness`` <= 60 s, timed once).

Each command runs ``--repeat`` times (default 5) in a fresh process, after one unmeasured run
that warms the numba cache and the file cache; the table gives the median wall time and the
median CPU time (user + system) of the process. On a shared machine the CPU time is the steadier
number. ``--imports`` adds, per command, the modules that cost most to import (cumulative
microseconds of ``python -X importtime``). Nothing here asserts on time.

    .venv/bin/python benchmarks/bench_startup.py [--repeat 5] [--imports]
"""
from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

# (label, arguments after `tetherdyn`, target wall time [s])
COMMANDS = [
    ("--help", ["--help"], 0.3),
    ("scenarios", ["scenarios"], 0.3),
    ("run vhatb --duration 10",
     ["run", "vhatb", "--duration", "10", "--no-progress", "--out", "{tmp}/r.nc"], 1.0),
    ("steady vhatb", ["steady", "vhatb"], 1.0),
    ("modes vhatb", ["modes", "vhatb"], 1.0),
]
# the analysis commands, one run each: (label, arguments, target wall time [s])
ANALYSES = [
    ("control vhatb-ship", ["control", "vhatb-ship", "--out", "{tmp}/K.nc"], None),
    ("control --robustness", ["control", "vhatb-ship", "--robustness", "--out", "{tmp}/K.nc"], 60.0),
]


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def time_command(argv: list[str], cwd: Path) -> tuple[float, float]:
    """(wall, CPU) seconds of one ``python -m tetherdyn.cli ARGV`` process."""
    cpu = _children_cpu()
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "tetherdyn.cli", *argv], cwd=cwd, check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - start, _children_cpu() - cpu


def import_profile(argv: list[str], cwd: Path, top: int = 8) -> list[tuple[int, str]]:
    """The ``top`` costliest imports (cumulative us, module) of one run of the command."""
    proc = subprocess.run([sys.executable, "-X", "importtime", "-m", "tetherdyn.cli", *argv], cwd=cwd,
                          stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, check=True)
    rows = []
    for line in proc.stderr.splitlines():
        if line.startswith("import time:") and "|" in line:
            _, cumulative, name = line.split("|")
            if cumulative.strip().isdigit():
                rows.append((int(cumulative), name.rstrip()))
    return sorted(rows, reverse=True)[:top]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5, help="measured runs per command (median)")
    parser.add_argument("--imports", action="store_true", help="also the costliest imports per command")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="tetherdyn-startup-") as tmp:
        cwd = Path(tmp)
        print(f"start-up, whole process, median of {args.repeat} warm runs (load average "
              f"{os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs)")
        print(f"{'command':<26} {'wall [s]':>9} {'CPU [s]':>8} {'target':>7}  met")
        for label, argv, target in COMMANDS:
            argv = [a.format(tmp=tmp) for a in argv]
            time_command(argv, cwd)  # warm: numba cache, file cache
            walls, cpus = zip(*(time_command(argv, cwd) for _ in range(args.repeat)))
            wall, cpu = statistics.median(walls), statistics.median(cpus)
            print(f"{label:<26} {wall:>9.2f} {cpu:>8.2f} {target:>7.1f}  {'yes' if wall <= target else 'no'}",
                  flush=True)
            if args.imports:
                for us, name in import_profile(argv, cwd):
                    print(f"{'':<8}{us / 1e6:>8.3f} s  {name}")
        for label, argv, target in ANALYSES:
            wall, cpu = time_command([a.format(tmp=tmp) for a in argv], cwd)
            met = "-" if target is None else ("yes" if wall <= target else "no")
            print(f"{label:<26} {wall:>9.2f} {cpu:>8.2f} {target or '-':>7}  {met}  (one run)",
                  flush=True)


if __name__ == "__main__":
    main()
