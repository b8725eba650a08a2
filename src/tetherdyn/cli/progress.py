"""Progress on stderr, so that no command is silent for long (issue 16): a bar in simulated
seconds for a run, numbered phase lines for commands made of phases, a bar (or, when stderr
is not a terminal, a line per item with the time left) over a known number of items, and the
notice that numba kernels must be compiled first."""
from __future__ import annotations

import sys
import threading
import time
from typing import Any, Callable, Optional, Sequence

from tetherdyn.cli import interrupts
from tetherdyn.cli.format import PROG, say

BAR_INTERVAL = 0.5  # s between redraws of a bar
# s of silence inside a phase after which it says it is still working: with the check every
# BAR_INTERVAL s, a line at most every 2 s (issue 16), unless C code holds the interpreter
HEARTBEAT = 1.5


def _bar(total: float, desc: str, unit: str, bar_format: Optional[str] = None) -> Any:
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit=unit, file=sys.stderr, dynamic_ncols=True,
                mininterval=BAR_INTERVAL, bar_format=bar_format)


def announce_compile(kernels: Sequence[tuple[str, str]], tell: Callable[[str], None] = say) -> None:
    """Say (by ``tell``), before the work starts, that the ``kernels`` must be compiled first
    (an empty or stale numba cache; :mod:`tetherdyn.jit_cache`); silent when they are cached."""
    from tetherdyn.jit_cache import compile_notice

    notice = compile_notice(kernels)
    if notice is not None:
        tell(notice)


class RunProgress:
    """``callback(t, t_end)`` for ``simulate``: a tqdm bar in simulated seconds on stderr.
    :meth:`start` draws it before the work (imports, steady start) and keeps its clock
    ticking every :data:`BAR_INTERVAL` s while the integration has not reported yet."""

    FORMAT = "{desc}: {percentage:3.0f}%|{bar}| {n:.1f}/{total:.1f} s [{elapsed}<{remaining}]"

    def __init__(self, enabled: bool, label: str):
        self.enabled = enabled
        self.label = label
        self.bar: Any = None
        self._stop = threading.Event()
        self._ticker: Optional[threading.Thread] = None

    def start(self, t_end: float) -> None:
        """Draw the bar at 0 of ``t_end`` s now, and redraw it until :meth:`close`."""
        if not self.enabled or self.bar is not None:
            return
        self.bar = _bar(float(t_end), self.label, "s", self.FORMAT)
        self._ticker = threading.Thread(target=self._tick, daemon=True)
        self._ticker.start()

    def say(self, text: str) -> None:
        """A ``tetherdyn: text`` line on stderr above the bar (or alone, without one)."""
        if self.bar is None:
            say(text)
        else:
            self.bar.write(f"{PROG}: {text}", file=sys.stderr)

    def _tick(self) -> None:
        while not self._stop.wait(BAR_INTERVAL):
            bar = self.bar
            if bar is not None:
                bar.refresh()

    def __call__(self, t: float, t_end: float) -> None:
        interrupts.check()  # between chunks of the integration: a signal swallowed before acts now
        if not self.enabled:
            return
        if self.bar is None:
            self.start(t_end)
        self.bar.total = float(t_end)
        step = min(float(t), float(t_end)) - self.bar.n
        if step > 0:
            self.bar.update(step)

    def close(self) -> None:
        self._stop.set()
        if self._ticker is not None:
            # bounded: a Ctrl-C that lands inside tqdm's write lock (acquired in Python, two
            # locks in turn) leaves it held by this thread, and the ticker waits on it forever
            self._ticker.join(timeout=2 * BAR_INTERVAL)
            self._ticker = None
        if self.bar is not None:
            self.bar.close()
            self.bar = None


class Phases:
    """Progress of a command made of phases: ``phase(text)`` prints one line on stderr as
    each starts (``tetherdyn: [i] text (t s so far)``), ``phase.detail(text)`` a step inside
    it, so that no phase runs unannounced; a phase silent for :data:`HEARTBEAT` s (one long
    Riccati solve, say) says every :data:`HEARTBEAT` s that it is still working. Use it as a
    context manager: leaving it stops those lines."""

    def __init__(self) -> None:
        self.started = time.perf_counter()
        self.count = 0
        self.text = ""
        self.last = self.started
        self.quiet = False  # a bar of :class:`Items` is on the terminal
        self._stop = threading.Event()
        self._beat = threading.Thread(target=self._heartbeat, daemon=True)

    def __enter__(self) -> "Phases":
        self._beat.start()
        return self

    def __exit__(self, *exc) -> None:
        self._stop.set()
        self._beat.join()

    def _heartbeat(self) -> None:
        while not self._stop.wait(BAR_INTERVAL):
            if self.count and not self.quiet and time.perf_counter() - self.last >= HEARTBEAT:
                self.detail(f"{self.text}: still working")

    def elapsed(self) -> float:
        """Seconds since the command started."""
        return time.perf_counter() - self.started

    def __call__(self, text: str, bar: bool = False) -> None:
        """Start the phase ``text``; ``bar``: it draws a progress bar of its own, so no
        "still working" lines until the next phase."""
        self.count += 1
        self.text = text
        self.detail(text)
        self.quiet = bar

    def detail(self, text: str) -> None:
        """A step inside the current phase (after a bar of the phase's own: its bar is done,
        so the heartbeat is back on)."""
        interrupts.check()
        if threading.current_thread() is not self._beat:
            self.quiet = False
        self.last = time.perf_counter()
        say(f"[{self.count}] {text} ({self.elapsed():.1f} s so far)")

    def items(self, total: int, unit: str) -> "Items":
        """Progress over ``total`` items of the current phase (:class:`Items`)."""
        return Items(self, total, unit)

    def done(self) -> None:
        say(f"done in {self.elapsed():.1f} s")


class Items:
    """``items(text)`` as each of ``total`` items of a phase starts, ``items.close()`` at the
    end: a tqdm bar when stderr is a terminal, else one :meth:`Phases.detail` line per item
    (``unit i/total: text``, with the time left once an item has finished)."""

    def __init__(self, phases: Phases, total: int, unit: str):
        self.phases, self.total, self.unit = phases, total, unit
        self.count = 0
        self.started = time.perf_counter()
        self.bar = _bar(total, unit + "s", unit) if sys.stderr.isatty() else None
        phases.quiet = self.bar is not None

    def __call__(self, text: str) -> None:
        interrupts.check()
        if self.bar is not None:
            if self.count:
                self.bar.update()
            self.bar.set_postfix_str(text)
            self.count += 1
            return
        spent = time.perf_counter() - self.started
        left = f", about {spent / self.count * (self.total - self.count):.0f} s left" if self.count else ""
        self.count += 1
        self.phases.detail(f"{self.unit} {self.count}/{self.total}: {text}{left}")

    def close(self) -> None:
        if self.bar is not None:
            self.bar.update(self.count - self.bar.n)
            self.bar.close()
            self.bar = None
        self.phases.quiet = False
