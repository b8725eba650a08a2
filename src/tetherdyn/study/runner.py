"""Run the study's simulations in parallel processes, with a progress bar.

concurrent.futures.ProcessPoolExecutor rather than Dask: the runs are a few tens of
independent, coarse (seconds each) tasks on one machine, for which the standard library's pool
is enough; Dask's scheduler, dashboard and serialisation layer would add start-up time and a
failure surface without benefit here.

Stopping: Ctrl-C or SIGTERM cancels the queued runs and terminates the running workers
at once; a worker also exits by itself within half a second of its parent's death (a
watchdog thread on the parent pid), so even a SIGKILL of the study leaves no orphans.
"""
from __future__ import annotations

import os
import signal
import threading
import time
import traceback
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

from tetherdyn.analysis.metrics import critical_parameters
from tetherdyn.errors import IntegrationError
from tetherdyn.io.results import write_dataset
from tetherdyn.scenarios.loader import list_builtin, load_scenario
from tetherdyn.solvers.simulate import simulate
from tetherdyn.study import control
from tetherdyn.study.cases import Run, base_scenario_name
from tetherdyn.study.manifest import Manifest
from tetherdyn.study.steady_profile import trim
from tetherdyn.sweep.execute import Progress


def execute(run: Run, outdir: str) -> dict:
    """Simulate one run; write ``outdir/<key>.nc``; return its record (metrics or failure)."""
    started = time.perf_counter()
    record = {"key": run.key, "case": run.case.name, "title": run.case.title,
              "plane": run.case.plane, "shape": run.case.shape, "gust_duration_s": run.gust_duration,
              "loop": run.loop, "elements": run.elements, "sim_duration_s": run.sim_duration}
    if run.seed is not None:
        record["seed"] = run.seed
    try:
        if run.case.name in dict(list_builtin()):
            sc = load_scenario(run.case.name, run.overrides())
        else:  # the case files have not been generated: build the same scenario on the fly
            base, extra = base_scenario_name()
            sc = load_scenario(base, {**extra, **run.overrides(), "name": run.case.name})
        tr = trim(sc)
        if run.loop == "open":
            ctrl = control.ConstantThrust(tr.thrust, run.sim_duration)
        else:
            ctrl, info = control.make_controller(tr, run.loop, with_margins=run.margins)
            record.update(info)
        try:
            result = simulate(sc, model=tr.model, y0=tr.state, controller=ctrl)
            record.update(status="completed", message="")
        except IntegrationError as exc:
            result = exc.partial
            record.update(status="failed", message=str(exc))
        path = Path(outdir) / f"{run.key}.nc"
        write_dataset(result.dataset, path)
        record["file"] = str(path)
        if result.dataset.sizes["time"] > 1:
            record.update(critical_parameters(result.dataset, sc.base.ship,
                                              persistent=run.case.shape == "step"))
    except Exception as exc:  # noqa: BLE001 - one failed case must not stop the study
        record.update(status="error", message=f"{type(exc).__name__}: {exc}",
                      traceback=traceback.format_exc(limit=3))
    record["wall_time_s"] = time.perf_counter() - started
    return record


class Interrupted(KeyboardInterrupt):
    """The study was stopped (SIGINT, or SIGTERM turned into KeyboardInterrupt by the CLI)
    after ``finished`` of ``total`` runs; the workers are gone, finished runs are kept."""

    def __init__(self, finished: int, total: int):
        super().__init__(f"{finished} of {total} runs finished")
        self.finished, self.total = finished, total


WATCHDOG_INTERVAL = 0.5  # s between a worker's checks that its parent is alive


def _remove_temporary_files(outdir: Path | str, pid: int) -> None:
    """Remove the temporary files of process ``pid``'s unfinished writes in ``outdir``
    (``.<name>.<pid>.<id>.tmp``, see :func:`tetherdyn.io.results.write_dataset`)."""
    for tmp in Path(outdir).glob(f".*.{pid}.*.tmp"):
        tmp.unlink(missing_ok=True)


def _worker_init(parent: int, outdir: str) -> None:
    """In each worker: leave Ctrl-C to the parent (which stops the workers), keep the default
    SIGTERM, and exit as soon as the parent is gone (even after a SIGKILL of it), removing
    the temporary file of a write it was in."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(WATCHDOG_INTERVAL)
        _remove_temporary_files(outdir, os.getpid())
        os._exit(1)

    threading.Thread(target=watch, name="parent-watchdog", daemon=True).start()


def _stop_workers(pool: ProcessPoolExecutor, outdir: Path) -> None:
    """Cancel the queued runs and end the running ones now (terminate, then kill); remove
    the temporary files of the writes they were killed in."""
    processes = list((getattr(pool, "_processes", None) or {}).values())  # shutdown drops them
    pool.shutdown(wait=False, cancel_futures=True)
    for proc in processes:
        proc.terminate()
    for proc in processes:
        proc.join(timeout=2.0)
        if proc.is_alive():
            proc.kill()
            proc.join()
        _remove_temporary_files(outdir, proc.pid)


def run_all(runs: list[Run], outdir: Path, workers: int, progress: bool = True,
            manifest: Manifest | None = None) -> list[dict]:
    """Execute ``runs`` on ``workers`` processes (1: in this process); records in input order.

    Runs the ``manifest`` holds are reused, finished ones are added to it. On Ctrl-C (or
    SIGTERM turned into KeyboardInterrupt) the workers are stopped and :class:`Interrupted`
    is raised.
    """
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    records: dict[str, dict] = {}
    for run in runs:
        reused = manifest.reusable(run.key) if manifest is not None else None
        if reused is not None:
            records[run.key] = reused
    todo = [r for r in runs if r.key not in records]
    bar = Progress(len(runs), len(records), enabled=progress, label="study runs")

    def finished(rec: dict) -> None:
        records[rec["key"]] = rec
        if manifest is not None:
            manifest.add(rec)
        bar.update(rec["key"])

    try:
        if workers <= 1:
            for run in todo:
                finished(execute(run, str(outdir)))
        else:
            pool = ProcessPoolExecutor(max_workers=workers, initializer=_worker_init,
                                       initargs=(os.getpid(), str(outdir)))
            try:
                futures = [pool.submit(execute, run, str(outdir)) for run in todo]
                for fut in as_completed(futures):
                    finished(fut.result())
            except BaseException:
                _stop_workers(pool, outdir)
                raise
            pool.shutdown()
    except KeyboardInterrupt:
        raise Interrupted(len(records), len(runs)) from None
    finally:
        bar.close()
    return [records[r.key] for r in runs]
