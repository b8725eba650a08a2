"""The results of a sweep on disk: one file per run, then one dataset and one table.

Layout of the output folder:

- ``runs/<run id>.npz`` -- each finished run (completed or failed), written atomically (a
  temporary file renamed into place, :mod:`tetherdyn.io.results`) as soon as it arrives: its
  inputs, status and message, per-run metrics (as JSON), and the critical-parameter histories
  (altitude deviation
  z_b(t) - z_b(0) [m], increase of the maximum longitudinal stress sigma(t) - sigma(0) [Pa]).
  A run whose file exists is not run again (resume). NumPy's .npz rather than netCDF: a
  client storing hundreds of short runs spends ~20 ms per file instead of ~1 s;
- ``sweep.nc`` -- every run of the sweep gathered, dims ``run`` x ``time`` (runs of other
  lengths padded with NaN), the inputs and metrics as variables along ``run``;
- ``metrics.csv`` -- the tidy table: one row per run, its inputs, status and metrics.
"""
from __future__ import annotations

import csv
import io
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import xarray as xr

from tetherdyn.io.results import _atomic_write, write_dataset, write_text_atomic

HISTORIES = {  # variable of a run's file: (units, long name)
    "altitude_deviation": ("m", "balloon altitude deviation from t = 0, z_b(t) - z_b(0)"),
    "stress_increase": ("Pa", "increase of the maximum longitudinal stress, sigma(t) - sigma(0)"),
}
DONE = ("completed", "failed")  # statuses a resumed sweep does not run again ("error" is rerun)
HEAD = ("run_id", "status")  # first columns of the table; then inputs, metrics, message


@dataclass
class RunRecord:
    """What one run leaves: its inputs, outcome, metrics and critical-parameter histories."""

    run_id: str
    inputs: dict
    status: str  # completed | failed (integration stopped: partial histories) | error
    message: str = ""
    metrics: dict = field(default_factory=dict)  # name -> float (NaN where not defined)
    time: np.ndarray = field(default_factory=lambda: np.zeros(0))  # s
    histories: dict = field(default_factory=dict)  # name of HISTORIES -> (time,) array

    def write(self, fh) -> None:
        """Write the record as .npz to the open binary file ``fh``."""
        meta = {"run_id": self.run_id, "status": self.status, "message": self.message,
                "inputs": self.inputs, "metrics": self.metrics}
        arrays = {name: np.asarray(v, float) for name, v in self.histories.items() if name in HISTORIES}
        np.savez(fh, meta=np.array(json.dumps(meta)), time=np.asarray(self.time, float), **arrays)

    @classmethod
    def read(cls, path: Path) -> "RunRecord":
        with np.load(path, allow_pickle=False) as data:
            meta = json.loads(str(data["meta"]))
            histories = {name: data[name] for name in HISTORIES if name in data.files}
            return cls(meta["run_id"], meta["inputs"], meta["status"], meta["message"], meta["metrics"],
                       data["time"], histories)


class Store:
    """The output folder of a sweep (module docstring)."""

    def __init__(self, folder: Path):
        self.folder = Path(folder)
        self.runs = self.folder / "runs"

    def path(self, run_id: str) -> Path:
        return self.runs / f"{run_id}.npz"

    def load(self, run_id: str) -> RunRecord | None:
        """The stored record of ``run_id``, or None when there is none (or it is unreadable)."""
        path = self.path(run_id)
        if not path.is_file():
            return None
        try:
            return RunRecord.read(path)
        except (OSError, KeyError, ValueError, EOFError):  # a foreign or damaged file: run it again
            return None

    def finished(self, run_id: str) -> RunRecord | None:
        """The stored record when the run need not run again (completed or failed)."""
        rec = self.load(run_id)
        return rec if rec is not None and rec.status in DONE else None

    def save(self, record: RunRecord) -> Path:
        def write(tmp: Path) -> None:
            with open(tmp, "wb") as fh:
                record.write(fh)

        return _atomic_write(self.path(record.run_id), write)

    def write_outputs(self, records: list[RunRecord]) -> dict:
        """``sweep.nc`` and ``metrics.csv`` of ``records`` (in their order); the paths."""
        nc = write_dataset(gather(records), self.folder / "sweep.nc")
        table = write_text_atomic(csv_text(table_rows(records)), self.folder / "metrics.csv")
        return {"dataset": str(nc), "table": str(table)}


def input_keys(records: list[RunRecord]) -> list[str]:
    keys: list[str] = []
    for r in records:
        keys.extend(k for k in r.inputs if k not in keys)
    return keys


def metric_keys(records: list[RunRecord]) -> list[str]:
    keys: list[str] = []
    for r in records:
        keys.extend(k for k in r.metrics if k not in keys)
    return keys


def _column(values: list):
    """A netCDF-friendly array of one input over the runs: numbers as float (bools as 0/1),
    anything else (strings, tables, arrays) as its JSON text."""
    if all(isinstance(v, (int, float)) for v in values if v is not None):
        return np.array([math.nan if v is None else float(v) for v in values])
    return np.array([v if isinstance(v, str) else json.dumps(v) for v in values], dtype=object)


def gather(records: list[RunRecord]) -> xr.Dataset:
    """One dataset of the runs: histories on the union of their sample times (NaN where a
    run has no sample), inputs and metrics along ``run``."""
    times = np.unique(np.concatenate([np.asarray(r.time, float) for r in records] or [np.zeros(0)]))
    data = {}
    for name, (units, long_name) in HISTORIES.items():
        grid = np.full((len(records), times.size), np.nan)
        for i, r in enumerate(records):
            if name in r.histories and r.time.size:
                grid[i, np.searchsorted(times, r.time)] = r.histories[name]
        data[name] = (("run", "time"), grid, {"units": units, "long_name": long_name})
    for key in input_keys(records):
        data[key] = (("run",), _column([r.inputs.get(key) for r in records]), {"role": "input"})
    for key in metric_keys(records):
        data[key] = (("run",), _column([r.metrics.get(key) for r in records]), {"role": "metric"})
    data["status"] = (("run",), np.array([r.status for r in records], dtype=object))
    data["message"] = (("run",), np.array([r.message for r in records], dtype=object))
    return xr.Dataset(data, coords={"run": ("run", np.array([r.run_id for r in records], dtype=object)),
                                    "time": ("time", times, {"units": "s"})})


def table_rows(records: list[RunRecord]) -> list[dict]:
    """One dict per run: run id, status, inputs, metrics, message."""
    ins, mets = input_keys(records), metric_keys(records)
    return [{"run_id": r.run_id, "status": r.status,
             **{k: r.inputs.get(k, "") for k in ins},
             **{k: r.metrics.get(k, math.nan) for k in mets}, "message": r.message}
            for r in records]


def csv_text(rows: list[dict]) -> str:
    """Rows (dicts with the first row's keys) as CSV text: tables, arrays and booleans as
    JSON, floats as their repr (round-trips exactly)."""
    out = io.StringIO()
    if rows:
        writer = csv.DictWriter(out, fieldnames=list(rows[0]), lineterminator="\n")
        writer.writeheader()
        for row in rows:
            writer.writerow({k: (json.dumps(v) if isinstance(v, (list, dict, bool)) else
                                 (repr(v) if isinstance(v, float) else v)) for k, v in row.items()})
    return out.getvalue()
