"""``make bench`` (responsiveness part): the longest silence of each command, issue 16's
"no command silent for more than 2 s without progress output".

Each command runs once in a fresh process (warm numba cache) with its progress output on;
the table gives its wall time and the longest interval in which nothing arrived on stdout or
stderr, and when that interval began. Nothing here asserts on time.

    .venv/bin/python benchmarks/bench_silence.py
"""
from __future__ import annotations

import os
import selectors
import subprocess
import sys
import tempfile
import time
from pathlib import Path

TARGET = 2.0  # s
# (label, arguments after `tetherdyn`; {tmp} is a scratch folder, {run} a vhatb result in it)
COMMANDS = [
    ("run vhatb --duration 600", ["run", "vhatb", "--duration", "600", "--out", "{run}"]),
    ("steady vhatb", ["steady", "vhatb"]),
    ("modes vhatb", ["modes", "vhatb"]),
    ("linearize vhatb", ["linearize", "vhatb", "--out", "{tmp}/lin.nc"]),
    ("control vhatb-ship", ["control", "vhatb-ship", "--out", "{tmp}/K.nc"]),
    ("plot RUN.nc", ["plot", "{run}", "--out", "{tmp}/plots"]),
    ("view RUN.nc", ["view", "{run}", "--out", "{tmp}/view.html"]),
    ("study vhatb --quick", ["study", "vhatb", "--quick", "--out", "{tmp}/study"]),
]


def longest_silence(argv: list[str], cwd: Path) -> tuple[float, float, float, int]:
    """(wall, longest silence, its start, exit code) of ``python -m tetherdyn ARGV`` [s]."""
    start = time.perf_counter()
    proc = subprocess.Popen([sys.executable, "-m", "tetherdyn", *argv], cwd=cwd,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    selector = selectors.DefaultSelector()
    for stream in (proc.stdout, proc.stderr):
        selector.register(stream, selectors.EVENT_READ)
    last, gap, at, open_streams = start, 0.0, 0.0, 2
    while open_streams:
        for key, _ in selector.select():
            data = os.read(key.fileobj.fileno(), 65536)
            now = time.perf_counter()
            if not data:
                selector.unregister(key.fileobj)
                open_streams -= 1
                continue
            if now - last > gap:
                gap, at = now - last, last - start
            last = now
    code = proc.wait()
    end = time.perf_counter()
    if end - last > gap:
        gap, at = end - last, last - start
    return end - start, gap, at, code


def main() -> None:
    with tempfile.TemporaryDirectory(prefix="tetherdyn-silence-") as tmp:
        cwd = Path(tmp)
        names = {"tmp": tmp, "run": f"{tmp}/run.nc"}
        print(f"longest silence per command, one warm run each (load average "
              f"{os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs; target {TARGET:g} s)")
        print(f"{'command':<26} {'wall [s]':>9} {'silence [s]':>12} {'from [s]':>9}  met")
        for label, argv in COMMANDS:
            wall, gap, at, code = longest_silence([a.format(**names) for a in argv], cwd)
            met = "yes" if gap <= TARGET else "no"
            print(f"{label:<26} {wall:>9.2f} {gap:>12.2f} {at:>9.2f}  {met}"
                  + (f"  (exit {code})" if code else ""), flush=True)


if __name__ == "__main__":
    main()
