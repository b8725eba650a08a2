"""One self-describing netCDF file per run, and atomic JSON summaries.

Layout of a results dataset (SI units throughout):

- coordinates ``time`` [s], ``node`` (0 = base .. N = top), ``element`` (1..N; element j
  joins nodes j-1 and j), ``xyz`` (``"x"`` along the mean wind, ``"y"`` cross-wind,
  ``"z"`` up);
- state and loads: ``position``, ``velocity``, ``wind`` (time, node, xyz); ``tension``,
  ``axial_stress`` (time, element); ``bending_stress`` (time, node); ``base_force``
  (time, xyz); ``top_force`` (time, xyz, added by the run: the force on the balloon or top
  support, tetherdyn.model.end_forces); ``balloon_position`` (time, xyz) when the run has a balloon;
- derived time series: ``top_tension``, ``base_tension``, ``max_axial_stress``,
  ``max_longitudinal_stress`` and, with a balloon, ``balloon_altitude``;
- global attributes: the scenario (name and full TOML text), package version, run status
  and message, creation time, and the solver statistics as ``solver_*`` attributes.

Files are written atomically: a reader never sees a half-written file, and a failed
write leaves any earlier file at the target untouched; the temporary file of a write
that was killed is named ``.NAME.tetherdyn-partial-PID-...`` and removed by the next write
into that folder.
"""
from __future__ import annotations

import json
import math
import os
import time as wallclock
import uuid
from collections.abc import Callable, Mapping
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from tetherdyn.io import netcdf
from tetherdyn.physics.stresses import longitudinal_stress

STATUSES = ("completed", "failed", "interrupted")
XYZ = ("x", "y", "z")

_FRAME = (
    "inertial; origin at the base rest position on the sea surface; "
    "x along the mean wind, y cross-wind, z up"
)

_LONGITUDINAL_STRESS_DESCRIPTION = (
    "max over elements j of axial_stress[j] + max(|bending_stress[j-1]|, "
    "|bending_stress[j]|): the axial stress of each element plus the larger bending "
    "fibre stress at its two end nodes (the outer-fibre longitudinal stress on the "
    "tension side); equals max_axial_stress when the model has no bending"
)


def build_dataset(
    *,
    time,
    position,
    velocity,
    tension,
    axial_stress,
    bending_stress,
    base_force,
    wind,
    balloon_position=None,
    scenario_name: str,
    scenario_toml: str,
    solver_stats: dict,
    status: str = "completed",
    message: str = "",
    package_version: str,
    extra_vars: dict | None = None,
    extra_attrs: dict | None = None,
) -> xr.Dataset:
    """Assemble the results dataset of one run.

    Arrays (nt samples, N elements, N+1 nodes): ``time`` (nt,) [s]; ``position`` [m],
    ``velocity`` [m/s], ``wind`` [m/s] (nt, N+1, 3); ``tension`` [N] and ``axial_stress``
    [Pa] (nt, N) per element; ``bending_stress`` [Pa] (nt, N+1) per node, or None for a
    tether model without bending stiffness (the variable is then omitted);
    ``base_force`` [N] (nt, 3), the force the tether exerts on the base;
    ``balloon_position`` [m] (nt, 3) or None (then no balloon variables).

    ``solver_stats`` (str/int/float/bool values, nested dicts allowed) become
    ``solver_<key>`` attributes, bools stored as 0/1. ``extra_vars`` maps a name to
    ``(dims, array, attrs)`` added as-is; ``extra_attrs`` are merged into the global
    attributes (same value rules) but may not replace any attribute set here.
    Raises ValueError naming the offending argument on a shape or status mismatch.
    """
    if status not in STATUSES:
        raise ValueError(f"status must be one of {STATUSES}, got {status!r}")

    t = _as_float(time, "time")
    if t.ndim != 1 or t.size == 0:
        raise ValueError(f"time must be a non-empty 1-D array, got shape {t.shape}")
    pos = _as_float(position, "position")
    if pos.ndim != 3 or pos.shape[0] != t.size or pos.shape[1] < 2 or pos.shape[2] != 3:
        raise ValueError(
            f"position must have shape (nt={t.size}, n_nodes>=2, 3), got {pos.shape}"
        )
    nt, n_nodes = pos.shape[:2]
    n_el = n_nodes - 1
    node_shape, el_shape, vec_shape = (nt, n_nodes, 3), (nt, n_el), (nt, 3)

    vel = _checked(velocity, "velocity", node_shape)
    wnd = _checked(wind, "wind", node_shape)
    ten = _checked(tension, "tension", el_shape)
    sax = _checked(axial_stress, "axial_stress", el_shape)
    fbase = _checked(base_force, "base_force", vec_shape)

    node_vec, el_t = ("time", "node", "xyz"), ("time", "element")
    data_vars: dict[str, tuple] = {
        "position": (node_vec, pos, _attrs("m", "node position")),
        "velocity": (node_vec, vel, _attrs("m/s", "node velocity")),
        "wind": (node_vec, wnd, _attrs("m/s", "wind velocity at the node")),
        "tension": (el_t, ten, _attrs(
            "N", "element tension", "axial force of element j, positive in tension")),
        "axial_stress": (el_t, sax, _attrs(
            "Pa", "element axial stress", "tension / wall cross-section area")),
    }
    longitudinal = sax
    if bending_stress is not None:
        sbend = _checked(bending_stress, "bending_stress", (nt, n_nodes))
        data_vars["bending_stress"] = (("time", "node"), sbend, _attrs(
            "Pa", "node bending stress", "bending fibre stress M (d/2) / I at the node"))
        longitudinal = longitudinal_stress(sax, sbend)
    data_vars["base_force"] = (("time", "xyz"), fbase, _attrs(
        "N", "force on the base", "force the tether exerts on the base (node 0)"))
    if balloon_position is not None:
        bpos = _checked(balloon_position, "balloon_position", vec_shape)
        data_vars["balloon_position"] = (("time", "xyz"), bpos, _attrs(
            "m", "balloon position"))
        data_vars["balloon_altitude"] = ("time", bpos[:, 2], _attrs(
            "m", "balloon altitude", "z of balloon_position"))
    data_vars.update({
        "top_tension": ("time", ten[:, -1], _attrs(
            "N", "tension at the top", "tension of element N (at the balloon)")),
        "base_tension": ("time", ten[:, 0], _attrs(
            "N", "tension at the base", "tension of element 1 (at the base)")),
        "max_axial_stress": ("time", sax.max(axis=1), _attrs(
            "Pa", "maximum axial stress", "max over elements of axial_stress")),
        "max_longitudinal_stress": ("time", longitudinal.max(axis=1), _attrs(
            "Pa", "maximum longitudinal stress", _LONGITUDINAL_STRESS_DESCRIPTION)),
    })

    for name, (dims, values, var_attrs) in (extra_vars or {}).items():
        if name in data_vars:
            raise ValueError(f"extra_vars: {name!r} clashes with a standard variable")
        data_vars[name] = (dims, np.asarray(values), dict(var_attrs))

    coords = {
        "time": ("time", t, _attrs("s", "time")),
        "node": ("node", np.arange(n_nodes), _attrs(
            "1", "node index", "0 = base, N = top of the tether (balloon)")),
        "element": ("element", np.arange(1, n_nodes), _attrs(
            "1", "element index", "element j joins nodes j-1 and j")),
        "xyz": ("xyz", list(XYZ), _attrs(
            "1", "Cartesian component", "x along the mean wind, y cross-wind, z up")),
    }

    attrs: dict[str, Any] = {
        "scenario_name": scenario_name,
        "scenario_toml": scenario_toml,
        "tetherdyn_version": package_version,
        "status": status,
        "message": message,
        "created": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        "coordinate_frame": _FRAME,
    }
    attrs.update(_flatten_attrs(solver_stats, "solver_"))
    clash = sorted(set(extra_attrs or {}) & set(attrs))
    if clash:
        raise ValueError(f"extra_attrs may not replace the attributes {clash}")
    attrs.update(_flatten_attrs(extra_attrs or {}, ""))
    return xr.Dataset(data_vars=data_vars, coords=coords, attrs=attrs)


def write_dataset(ds: xr.Dataset, path) -> Path:
    """Write ``ds`` to netCDF-4 at ``path`` atomically; returns the Path.

    Parent directories are created. The data go to a temporary file in the same
    directory, which replaces the target only once complete (``os.replace``).
    """
    return _atomic_write(Path(path), lambda tmp: netcdf.write(ds, tmp))


def read_dataset(path) -> xr.Dataset:
    """Read a results file fully into memory (the file is closed on return)."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no tetherdyn results file at {path}")
    return netcdf.load(path)


def write_json_atomic(obj, path) -> Path:
    """Write ``obj`` as strict JSON (indented) at ``path`` atomically; returns the Path.

    numpy arrays and scalars become lists and numbers, tuples lists, Paths strings;
    non-finite floats (NaN, inf) become ``null`` so any JSON parser accepts the file.
    """
    text = json.dumps(_jsonable(obj), indent=2, allow_nan=False) + "\n"
    return write_text_atomic(text, path)


def write_text_atomic(text: str, path) -> Path:
    """Write ``text`` (UTF-8) at ``path`` atomically; returns the Path."""
    return _atomic_write(Path(path), lambda tmp: tmp.write_text(text, encoding="utf-8"))


# --------------------------------------------------------------------------- helpers
def _attrs(units: str, long_name: str, description: str | None = None) -> dict[str, str]:
    out = {"units": units, "long_name": long_name}
    if description:
        out["description"] = description
    return out


def _as_float(values, name: str) -> np.ndarray:
    try:
        return np.asarray(values, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a numeric array: {exc}") from exc


def _checked(values, name: str, shape: tuple[int, ...]) -> np.ndarray:
    arr = _as_float(values, name)
    if arr.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, got {arr.shape}")
    return arr


def _flatten_attrs(mapping: Mapping, prefix: str) -> dict[str, str | int | float]:
    """Flatten nested dicts to netCDF attribute values (``a_b`` keys, bools as 0/1)."""
    out: dict[str, str | int | float] = {}
    for key, value in mapping.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            out.update(_flatten_attrs(value, f"{name}_"))
        elif isinstance(value, (bool, np.bool_)):
            out[name] = int(value)
        elif isinstance(value, (str, int, float, np.integer, np.floating)):
            out[name] = value.item() if isinstance(value, np.generic) else value
        else:
            raise TypeError(
                f"attribute {name!r}: {type(value).__name__} is not str/int/float/bool"
            )
    return out


def _jsonable(obj):
    """Recursively convert ``obj`` to plain JSON types (see write_json_atomic)."""
    if isinstance(obj, Mapping):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple, np.ndarray)):
        return [_jsonable(v) for v in (obj.tolist() if isinstance(obj, np.ndarray) else obj)]
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, os.PathLike):
        return os.fspath(obj)
    return obj


TEMP_MARK = ".tetherdyn-partial-"  # in the name of every temporary file of a write
STALE_AGE = 24 * 3600.0  # s: a temporary file untouched this long is stale whatever its pid


def _temp_name(path: Path) -> Path:
    """``.NAME.tetherdyn-partial-PID-XXXXXXXX`` beside ``path`` (hidden, recognisable, and
    naming the process writing it)."""
    return path.with_name(f".{path.name}{TEMP_MARK}{os.getpid()}-{uuid.uuid4().hex[:8]}")


def remove_stale_temporaries(folder: Path) -> list[Path]:
    """Delete the temporary files of writes that were killed (SIGKILL, power loss) in
    ``folder``: those whose writing process is gone, or older than :data:`STALE_AGE`.
    Returns what was removed. Called before every write into a folder."""
    removed = []
    for tmp in folder.glob(f".*{TEMP_MARK}*"):
        try:
            pid = int(tmp.name.rsplit(TEMP_MARK, 1)[1].split("-")[0])
            stale = not _alive(pid) or wallclock.time() - tmp.stat().st_mtime > STALE_AGE
            if stale:
                tmp.unlink()
                removed.append(tmp)
        except (ValueError, OSError):  # not ours after all, or gone meanwhile
            continue
    return removed


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's live process
        return True
    return True


def _atomic_write(path: Path, write: Callable[[Path], Any]) -> Path:
    """Call ``write(tmp)`` on a sibling temporary file, fsync it, then rename onto ``path``.

    On any exception (including KeyboardInterrupt) the temporary file is removed and
    the target is left as it was; a temporary file a killed process left behind is
    removed by the next write into the same folder (:func:`remove_stale_temporaries`).
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    remove_stale_temporaries(path.parent)
    tmp = _temp_name(path)
    try:
        write(tmp)
        with open(tmp, "rb") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path
