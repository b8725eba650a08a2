"""Checkpoints of a long run, and where a run's side files go.

A checkpoint is a results file (status ``interrupted``: the samples so far, the scenario
TOML) that also holds the native integrator's state as ``checkpoint_*`` variables and the
``checkpoint_time`` [s] and ``checkpoint_segment`` attributes, so that
``simulate(..., resume=...)`` continues exactly where it was written (docs/model.md). It is
written atomically (:func:`tetherdyn.io.results.write_dataset`) next to the run's output,
as ``NAME.checkpoint.nc``; a failed run's partial result goes to ``NAME.failed.nc``.

A checkpoint is resumed only by the scenario that wrote it: the embedded scenario TOML
must equal the current one, except for ``simulation.checkpoint_interval`` (which does not
change the trajectory: checkpoints are taken between steps, see ``simulate``).
"""
from __future__ import annotations

import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import xarray as xr

from tetherdyn.errors import ScenarioError
from tetherdyn.io import results

PREFIX = "checkpoint_"
IGNORED_KEYS = ("simulation.checkpoint_interval",)  # keys that may differ on a resume


def checkpoint_path(out: Path) -> Path:
    """The checkpoint file of a run writing ``out``: ``NAME.checkpoint.nc`` beside it."""
    return out.with_name(f"{out.stem}.checkpoint.nc")


def failed_path(out: Path) -> Path:
    """Where a failed run writing ``out`` keeps its partial result: ``NAME.failed.nc``
    beside it (an earlier good file at ``out`` is left alone)."""
    return out.with_name(f"{out.stem}.failed.nc")


@dataclass
class Checkpoint:
    """A checkpoint read back: the dataset (samples so far), the simulated time [s] and
    segment it was taken at, and the integrator's arrays by name (without the prefix)."""

    dataset: xr.Dataset
    time: float
    segment: int
    state: dict[str, np.ndarray]


def read_checkpoint(path: Path, scenario_toml: str) -> Checkpoint:
    """Read the checkpoint at ``path`` for a run of the scenario ``scenario_toml``.

    Raises :class:`ScenarioError` (naming the file and, for another scenario's checkpoint,
    the keys that differ) when there is none, it is not a checkpoint, or it came from a
    different scenario.
    """
    where = f"--resume: checkpoint {str(path)!r}"
    try:
        ds = results.read_dataset(path)
    except FileNotFoundError:
        raise ScenarioError(f"{where} not found",
                            ["write one with --checkpoint-interval S "
                             "(or simulation.checkpoint_interval)"]) from None
    except (OSError, ValueError) as exc:
        raise ScenarioError(f"{where} is not a readable netCDF file ({type(exc).__name__})") from None
    if f"{PREFIX}time" not in ds.attrs or "scenario_toml" not in ds.attrs:
        raise ScenarioError(f"{where} is not a tetherdyn checkpoint (no {PREFIX}time attribute)")
    differences = scenario_differences(str(ds.attrs["scenario_toml"]), scenario_toml)
    if differences:
        raise ScenarioError(f"{where} was written by a different scenario; run without --resume "
                            "to start again", differences[:10])
    state = {name[len(PREFIX):]: ds[name].values for name in ds.data_vars if name.startswith(PREFIX)}
    return Checkpoint(dataset=ds.drop_vars([f"{PREFIX}{k}" for k in state]),
                      time=float(ds.attrs[f"{PREFIX}time"]),
                      segment=int(ds.attrs[f"{PREFIX}segment"]), state=state)


def scenario_differences(written: str, current: str) -> list[str]:
    """``key: checkpoint VALUE, now VALUE`` for each dotted key where two scenario TOML
    texts differ (:data:`IGNORED_KEYS` aside)."""
    try:
        old, new = _flatten(tomllib.loads(written)), _flatten(tomllib.loads(current))
    except tomllib.TOMLDecodeError:
        return ["the checkpoint's embedded scenario is not valid TOML"]
    keys = sorted((set(old) | set(new)) - set(IGNORED_KEYS))
    missing = "(not set)"
    return [f"{k}: checkpoint {old.get(k, missing)!r}, now {new.get(k, missing)!r}"
            for k in keys if old.get(k, missing) != new.get(k, missing)]


def _flatten(doc, prefix: str = "") -> dict:
    """Dotted key -> value of a parsed TOML document (tables and arrays of tables opened)."""
    if isinstance(doc, dict):
        items = [(f"{prefix}.{k}" if prefix else k, v) for k, v in doc.items()]
    elif isinstance(doc, list) and any(isinstance(v, dict) for v in doc):
        items = [(f"{prefix}[{i}]", v) for i, v in enumerate(doc)]
    else:
        return {prefix: doc}
    out: dict = {}
    for name, value in items:
        out.update(_flatten(value, name))
    return out
