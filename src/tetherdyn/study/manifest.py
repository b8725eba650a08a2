"""The study folder's record of finished runs (``runs/manifest.json``): resume, never mix.

A study folder holds the results of one configuration. The manifest stores its hash (every
run's definition and the package's code and built-in scenario files) and, for each run whose
netCDF file has been written completely, its record and the file's size. A re-run with the
same hash reuses those runs (file present, same size) and computes only the rest. A re-run
with another hash, or a folder without a manifest, starts clean: the old run files, manifest,
``study.json``, report and figures are removed before the first new run, so an interrupted
re-run can never leave new runs next to an old report.
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import sys
from pathlib import Path

import tetherdyn
from tetherdyn.io.results import write_json_atomic

MANIFEST = "manifest.json"
REPORT_FILES = ("study.json", "report.md", "report.html")


def configuration_hash(runs: list) -> str:
    """SHA-256 of what decides the runs' results: every run's definition and the package
    itself (its code, built-in scenarios and wind tables, so an edit of either, or another
    version, makes a new configuration)."""
    package = Path(tetherdyn.__file__).parent
    digest = hashlib.sha256()
    for path in sorted(p for ext in ("py", "toml", "csv") for p in package.rglob(f"*.{ext}")):
        digest.update(f"{path.relative_to(package).as_posix()}\n".encode())
        digest.update(path.read_bytes())
    digest.update(json.dumps([dataclasses.asdict(r) for r in runs], sort_keys=True,
                             default=str).encode())
    return digest.hexdigest()


class Manifest:
    """The finished runs of ``outdir/runs`` for one configuration hash."""

    def __init__(self, outdir: Path, configuration: str):
        self.outdir = Path(outdir)
        self.runs_dir = self.outdir / "runs"
        self.path = self.runs_dir / MANIFEST
        self.configuration = configuration
        self.records: dict[str, dict] = {}
        old = self._read()
        if old.get("configuration") == configuration:
            self.records = {key: rec for key, rec in old.get("runs", {}).items() if self._intact(rec)}
        else:
            self._start_clean(had_study=bool(old) or self._has_results())
        self.runs_dir.mkdir(parents=True, exist_ok=True)
        self._write()

    def reusable(self, key: str) -> dict | None:
        """The record of run ``key`` if it finished in this configuration, else None."""
        rec = self.records.get(key)
        return None if rec is None else {**rec, "file": str(self.runs_dir / f"{key}.nc")}

    def add(self, record: dict) -> None:
        """Keep a finished run (status completed, file written) in the manifest."""
        path = self.runs_dir / f"{record['key']}.nc"
        if record.get("status") != "completed" or not path.is_file():
            return
        self.records[record["key"]] = {**record, "file_size": path.stat().st_size}
        self._write()

    # ------------------------------------------------------------------ internals
    def _read(self) -> dict:
        try:
            return json.loads(self.path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return {}

    def _write(self) -> None:
        write_json_atomic({"configuration": self.configuration, "runs": self.records}, self.path)

    def _intact(self, record: dict) -> bool:
        path = self.runs_dir / f"{record.get('key')}.nc"
        return path.is_file() and path.stat().st_size == record.get("file_size")

    def _has_results(self) -> bool:
        return any((self.outdir / f).exists() for f in REPORT_FILES) or any(self.runs_dir.glob("*.nc"))

    def _start_clean(self, had_study: bool) -> None:
        if had_study:
            print(f"tetherdyn: note: {self.outdir} held a study of another configuration; "
                  "its runs and report are replaced", file=sys.stderr)
        for path in [*self.runs_dir.glob("*.nc"), self.path,
                     *(self.outdir / f for f in REPORT_FILES), *(self.outdir / "figures").glob("*.png")]:
            path.unlink(missing_ok=True)
