"""Run a sweep's tasks on Dask and store each result as it arrives.

Cluster: ``--scheduler ADDRESS`` connects to a running one; otherwise a
``dask.distributed.LocalCluster`` of ``workers`` processes with one thread each is started
for the sweep and closed after it. A worker process stays up for the whole sweep and runs
task after task (numba kernels loaded once per process, no process start per run).

Every run is a pure function of its scenario (:func:`run_task`), so the same sweep gives the
same numbers bit for bit on any cluster of the same machine type. Results are stored by the
client (:class:`~tetherdyn.sweep.store.Store`), so the workers need no shared file system;
runs already stored are not submitted again.

Stopping: Ctrl-C (or SIGTERM, turned into KeyboardInterrupt by the command) cancels the
queued runs and closes a local cluster, which ends its worker processes, busy ones included;
on an external cluster the queued runs are cancelled (runs already executing there finish on
their own, as Dask cannot interrupt a running task). Finished runs are kept.
"""
from __future__ import annotations

import contextlib
import sys
import threading
import time
import traceback
from dataclasses import dataclass
from typing import Iterator, Optional

import numpy as np

from tetherdyn.analysis.metrics import critical_parameters
from tetherdyn.errors import IntegrationError, ScenarioError
from tetherdyn.sweep.reuse import simulate_reusing
from tetherdyn.sweep.spec import Task
from tetherdyn.sweep.store import RunRecord, Store

SHIP_METRICS = ("ship_displacement_m", "ship_speed_m_s", "ship_acceleration_m_s2", "thrust_change_N",
                "ship_thrust_fraction", "ship_speed_fraction", "ship_acceleration_fraction",
                "ship_saturated_fraction")
CLOSE_TIMEOUT = 5.0  # s given to a local cluster to close before its workers are killed


def reduce_dataset(ds, scenario) -> tuple[dict, np.ndarray, dict]:
    """(metrics, time, histories) of one results dataset: the critical parameters and ship
    effort of :func:`tetherdyn.analysis.metrics.critical_parameters` (scalars only; a run without
    a balloon gets the two peaks, its top node's altitude taken for the balloon's) and the
    histories of :data:`~tetherdyn.sweep.store.HISTORIES`."""
    t = ds["time"].values
    balloon = "balloon_altitude" in ds
    z = ds["balloon_altitude"].values if balloon else ds["position"].values[:, -1, 2]
    s = ds["max_longitudinal_stress"].values
    histories = {"altitude_deviation": z - z[0], "stress_increase": s - s[0]}
    crit = critical_parameters(ds, scenario.base.ship) if balloon and t.size > 1 else {}
    metrics = {k: float(v) for k, v in crit.items() if isinstance(v, (int, float))}
    metrics.setdefault("altitude_deviation_m", float(np.max(np.abs(histories["altitude_deviation"]))))
    metrics.setdefault("stress_increase_Pa", float(np.max(histories["stress_increase"])))
    return metrics, t, histories


def run_task(task: Task) -> RunRecord:
    """Simulate one task's scenario (in a worker; the steady start and LQR design reused,
    :mod:`.reuse`) and reduce it to its record; a failed integration keeps what was computed
    before it stopped, any other exception its message."""
    started = time.perf_counter()
    record = RunRecord(task.run_id, task.inputs, "error")
    try:
        try:
            result, status, message = simulate_reusing(task.scenario), "completed", ""
        except IntegrationError as exc:
            result, status, message = exc.partial, "failed", str(exc)
        record.status, record.message = status, message
        ds = getattr(result, "dataset", None)
        if ds is not None and ds.sizes.get("time", 0) > 0:
            record.metrics, record.time, record.histories = reduce_dataset(ds, task.scenario)
    except Exception as exc:  # noqa: BLE001 - one bad run must not stop the sweep
        record.message = f"{type(exc).__name__}: {exc} ({traceback.format_exc(limit=2).splitlines()[-1]})"
    record.metrics["wall_time_s"] = time.perf_counter() - started
    return record


@dataclass(frozen=True)
class ClusterOptions:
    """Where the runs go: ``scheduler`` (an address) or a local cluster of ``workers``."""

    scheduler: Optional[str] = None
    workers: int = 2


@contextlib.contextmanager
def dask_client(options: ClusterOptions) -> Iterator:
    """A ``distributed.Client`` on the cluster of ``options``; a local cluster is closed (its
    workers ended) on leaving, also on Ctrl-C."""
    try:
        import dask  # noqa: PLC0415 (optional dependency: the sweep extra)
        from distributed import Client, LocalCluster  # noqa: PLC0415
    except ImportError:
        raise ScenarioError("a sweep needs dask.distributed: pip install 'tetherdyn[sweep]'") from None

    if options.scheduler is not None:
        try:
            client = Client(options.scheduler, timeout="10s")
        except (OSError, TimeoutError) as exc:
            raise ScenarioError(f"--scheduler {options.scheduler!r}: cannot connect ({exc})") from None
        try:
            yield client
        finally:
            client.close()
        return
    if options.workers < 1:
        raise ScenarioError(f"--workers = {options.workers}: must be at least 1")
    with dask.config.set({"distributed.worker.daemon": False, "logging.distributed": "error"}):
        cluster = LocalCluster(n_workers=options.workers, threads_per_worker=1, processes=True,
                               dashboard_address=None, silence_logs=40)
    client = Client(cluster)
    try:
        yield client
    finally:
        with contextlib.suppress(Exception):
            client.close(timeout=CLOSE_TIMEOUT)
        with contextlib.suppress(Exception):
            cluster.close(timeout=CLOSE_TIMEOUT)


TICK = 0.5  # s between the checks of :class:`Progress`'s clock thread
LINE_INTERVAL = 1.5  # s, at most this long without a line when stderr is not a terminal


class Progress:
    """Runs finished so far, on stderr: a one-line bar with rate and ETA on a terminal, its
    clock redrawn every :data:`TICK` s while no run finishes; otherwise a plain line at least
    every ``interval`` s, finished runs or not, and one at the end (``total`` None: a count and
    rate, no ETA). Thread-safe: the search's refinements report from several threads."""

    def __init__(self, total: Optional[int], initial: int = 0, enabled: bool = True,
                 interval: float = LINE_INTERVAL, label: str = "sweep"):
        self.total, self.count, self.initial = total, initial, initial
        self.enabled, self.interval, self.label = enabled, interval, label
        self.started = self.last = time.perf_counter()
        self.bar = None
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._clock: Optional[threading.Thread] = None
        if not enabled:
            return
        if sys.stderr.isatty():
            from tqdm import tqdm  # noqa: PLC0415 (only on a terminal)

            self.bar = tqdm(total=total, initial=initial, desc=label, unit="run", file=sys.stderr,
                            dynamic_ncols=True, smoothing=0.1)
        self._clock = threading.Thread(target=self._tick, daemon=True)
        self._clock.start()

    def line(self) -> str:
        elapsed = time.perf_counter() - self.started
        done = self.count - self.initial
        rate = done / elapsed if elapsed > 0 else 0.0
        if self.total is None:  # open-ended (a search): no ETA
            return f"tetherdyn: {self.label}: {self.count} runs, {rate:.3g} run/s, {elapsed:.0f} s"
        left = self.total - self.count
        eta = f", ETA {left / rate:.0f} s" if rate > 0 and left > 0 else ""
        return (f"tetherdyn: {self.label}: {self.count}/{self.total} runs, {rate:.3g} run/s, "
                f"{elapsed:.0f} s{eta}")

    def _say(self) -> None:
        self.last = time.perf_counter()
        print(self.line(), file=sys.stderr, flush=True)

    def _tick(self) -> None:
        while not self._stop.wait(TICK):
            with self._lock:
                if self.bar is not None:
                    self.bar.refresh()
                elif time.perf_counter() - self.last >= self.interval:
                    self._say()

    def update(self, note: str = "") -> None:
        with self._lock:
            self.count += 1
            if self.bar is not None:
                self.bar.set_postfix_str(note, refresh=False)
                self.bar.update()
            elif self.enabled and time.perf_counter() - self.last >= self.interval:
                self._say()

    def close(self) -> None:
        self._stop.set()
        if self._clock is not None:
            # bounded, as in cli.progress.RunProgress.close: after a Ctrl-C inside tqdm's
            # write lock the clock may wait on it for ever (holding our lock): leave both
            self._clock.join(timeout=2 * TICK)
            stuck, self._clock = self._clock.is_alive(), None
            if stuck:
                return
        with self._lock:
            if self.bar is not None:
                self.bar.close()
                self.bar = None
            elif self.enabled and self.count > self.initial:
                self._say()


class Interrupted(KeyboardInterrupt):
    """The sweep was stopped after ``finished`` of ``total`` runs (those are stored)."""

    def __init__(self, finished: int, total: int):
        super().__init__(f"{finished} of {total} runs finished")
        self.finished, self.total = finished, total


class Runner:
    """Runs tasks on a Dask client, storing each record; stored runs are reused.

    ``evaluate(tasks)`` blocks until every task has a record and returns them in order; it
    may be called from several threads at once (the worst-gust search does)."""

    def __init__(self, client, store: Store, progress: Optional[Progress] = None):
        self.client, self.store, self.progress = client, store, progress
        self.ran = 0
        self.lock = threading.Lock()

    def evaluate(self, tasks: list[Task]) -> list[RunRecord]:
        from distributed import as_completed  # noqa: PLC0415 (optional dependency)

        records: dict[str, RunRecord] = {}
        for task in tasks:
            stored = self.store.finished(task.run_id)
            if stored is not None:
                stored.inputs = task.inputs
                records[task.run_id] = stored
        todo = {t.run_id: t for t in tasks if t.run_id not in records}  # equal runs run once
        if not todo:
            return [records[t.run_id] for t in tasks]
        futures = [self.client.submit(run_task, t, key=f"tetherdyn-run-{rid}", pure=False)
                   for rid, t in todo.items()]
        try:
            for fut in as_completed(futures):
                rec = fut.result()
                self.store.save(rec)
                records[rec.run_id] = rec
                with self.lock:
                    self.ran += 1
                    if self.progress is not None:
                        self.progress.update(rec.status)
        except BaseException:
            self.client.cancel(futures, force=True)
            raise
        return [records[t.run_id] for t in tasks]


def run_sweep(tasks: list[Task], store: Store, options: ClusterOptions, progress: bool = True
              ) -> tuple[list[RunRecord], int]:
    """Every task's record (stored ones reused), in task order, and how many ran now; the
    gathered outputs are written into the store's folder. Raises :class:`Interrupted`."""
    unique = {t.run_id for t in tasks}
    stored = sum(store.finished(rid) is not None for rid in unique)
    bar = Progress(len(unique), stored, enabled=progress)
    runner = None
    try:
        if stored < len(unique):
            with dask_client(options) as client:
                runner = Runner(client, store, bar)
                records = runner.evaluate(tasks)
        else:
            records = Runner(None, store).evaluate(tasks)
    except KeyboardInterrupt:
        raise Interrupted(stored + (runner.ran if runner else 0), len(unique)) from None
    finally:
        bar.close()
    return records, runner.ran if runner else 0
