"""Check the files a scenario names, when it is loaded, before anything is computed.

- ``base.motion.file``: a CSV table ``time_s, x_m, y_m[, z_m]`` (UTF-8; ``#`` starts a
  comment; at least two rows; every cell a finite number; time strictly increasing);
- ``simulation.initial = "from FILE.nc"``: a tetherdyn result of this scenario's tether
  (variables ``position`` and ``velocity`` over (time, node, xyz), at least one sample,
  N + 1 nodes, a finite last sample with no element torn or collapsed, and, when the file
  embeds its scenario, the same tether length, element count and end kinds);
- ``control.gain_file``: an LQR design of ``tetherdyn control``
  (:func:`tetherdyn.scenarios.gain_file.design_problem`).

Each problem names the key, the file and where in it (line, column, variable), never the
file's contents. Relative names are resolved as the model and the simulator resolve them.
"""
from __future__ import annotations

import math
import re
import tomllib
from pathlib import Path
from typing import TYPE_CHECKING, Optional

from tetherdyn.errors import ScenarioError
from tetherdyn.scenarios.gain_file import design_problem

if TYPE_CHECKING:
    from tetherdyn.scenarios.schema.scenario import Scenario

MOTION_COLUMNS = ("time_s", "x_m", "y_m")  # required; z_m optional
MAX_TABLE_BYTES = 50_000_000
MAX_COORDINATE = 1.0e7  # m, as the schema's coordinates
MAX_SPEED = 1.0e4  # m/s, a node speed no start state can have
MAX_STRAIN = 0.5  # an element stretched more than this is torn (the simulator's limit)
MIN_LENGTH_FRACTION = 1e-3  # ... shorter than this fraction of its length, collapsed
_NUMBER = re.compile(r"\s*[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?\s*")


def check_named_files(scenario: "Scenario") -> None:
    """Raise one ScenarioError listing every unusable file ``scenario`` names."""
    problems = [p for p in (_motion_problem(scenario), _initial_problem(scenario),
                            _gain_problem(scenario)) if p]
    if problems:
        n = len(problems)
        raise ScenarioError(f"scenario {scenario.name!r}: {n} unusable file{'s' if n != 1 else ''}",
                            problems)


def resolve(scenario: "Scenario", file: str) -> Path:
    """A file name of the scenario: absolute, or relative to the scenario's folder."""
    path = Path(file)
    if not path.is_absolute() and scenario.source_dir is not None:
        path = Path(scenario.source_dir) / path
    return path


# --------------------------------------------------------------------------- motion table
def _motion_problem(scenario: "Scenario") -> Optional[str]:
    motion = scenario.base.motion
    if motion is None or motion.kind != "table":
        return None
    key = f"base.motion.file = {motion.file!r}"
    try:
        columns = read_number_table(resolve(scenario, motion.file), MOTION_COLUMNS, ("z_m",))
    except ValueError as exc:
        return f"{key}: {exc}"
    time = columns["time_s"]
    for k in range(1, len(time)):
        if not time[k] > time[k - 1]:
            return f"{key}: time_s must increase strictly (data row {k + 1} does not)"
    for name, values in columns.items():
        if any(abs(v) > MAX_COORDINATE for v in values):
            return f"{key}: column {name} has values beyond +-{MAX_COORDINATE:g}"
    return None


def read_number_table(path: Path, required: tuple[str, ...], optional: tuple[str, ...] = (),
                      min_rows: int = 2) -> dict[str, list[float]]:
    """Columns of a CSV of finite numbers under a header line naming them.

    Raises ValueError naming the file's problem and its line and column (never a cell's
    text): missing or unreadable file, not UTF-8, no header, missing or unknown or repeated
    columns, a row with the wrong number of cells, a cell that is not a finite number,
    fewer than ``min_rows`` rows.
    """
    allowed = required + optional
    what = f"needs a header naming {', '.join(required)}" + (
        f" (optionally {', '.join(optional)})" if optional else "")
    if not path.is_file():
        return _fail(f"no such file ({path})" if not path.is_dir() else f"{path} is a folder")
    if path.stat().st_size > MAX_TABLE_BYTES:
        return _fail(f"{path} is larger than {MAX_TABLE_BYTES / 1e6:g} MB")
    raw = path.read_bytes()
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        return _fail(f"{path} is not UTF-8 text (line {line})")
    rows = [(number, line.split("#", 1)[0]) for number, line in enumerate(text.splitlines(), 1)]
    rows = [(number, line) for number, line in rows if line.strip()]
    if not rows:
        return _fail(f"{path} is empty: it {what}")
    header_line, header = rows[0][0], [h.strip() for h in rows[0][1].split(",")]
    missing = [c for c in required if c not in header]
    unknown = [h for h in header if h not in allowed]
    if missing or unknown or len(set(header)) != len(header):
        detail = "; ".join(filter(None, [missing and f"missing {', '.join(missing)}",
                                         unknown and f"{len(unknown)} unknown column name(s)",
                                         len(set(header)) != len(header) and "a repeated column"]))
        return _fail(f"{path}, line {header_line}: the table {what} ({detail})")
    if len(rows) - 1 < min_rows:
        return _fail(f"{path}: {len(rows) - 1} data row(s), at least {min_rows} needed")
    columns: dict[str, list[float]] = {h: [] for h in header}
    for number, line in rows[1:]:
        cells = line.split(",")
        if len(cells) != len(header):
            return _fail(f"{path}, line {number}: {len(cells)} cells, the header has {len(header)}")
        for name, cell in zip(header, cells):
            if not _NUMBER.fullmatch(cell) or not math.isfinite(float(cell)):
                return _fail(f"{path}, line {number}, column {name}: not a finite number")
            columns[name].append(float(cell))
    return columns


def _fail(message: str):
    raise ValueError(message)


# --------------------------------------------------------------------------- initial state
def initial_path(scenario: "Scenario") -> Optional[Path]:
    """The file of ``simulation.initial = "from FILE"`` as the simulator finds it (the path
    as given if it exists, else relative to the scenario's folder), or None."""
    how = scenario.simulation.initial
    if not how.startswith("from "):
        return None
    path = Path(how[len("from "):].strip())
    if not path.is_absolute() and scenario.source_dir is not None and not path.exists():
        path = Path(scenario.source_dir) / path
    return path


def _initial_problem(scenario: "Scenario") -> Optional[str]:
    path = initial_path(scenario)
    if path is None:
        return None
    key = f"simulation.initial = {scenario.simulation.initial!r}"
    if not path.is_file():
        return f"{key}: no such file ({path})"
    try:
        return _initial_file_problem(scenario, path, key)
    except ValueError as exc:
        return f"{key}: {exc}"


def _initial_file_problem(scenario: "Scenario", path: Path, key: str) -> Optional[str]:
    import numpy as np  # noqa: PLC0415 (only for a named gain file: listing scenarios stays fast)
    import xarray as xr  # noqa: PLC0415 (only for a named gain file: listing scenarios stays fast)

    try:
        ds = xr.open_dataset(path, engine="netcdf4")
    except Exception:  # noqa: BLE001 (any reader failure means: not a usable netCDF file)
        return f"{key}: {path} is not a readable netCDF file (write one with `tetherdyn run`)"
    with ds:
        for name in ("position", "velocity"):
            if name not in ds.variables:
                return f"{key}: {path} has no variable {name!r} (not a tetherdyn result)"
            if ds[name].dims != ("time", "node", "xyz"):
                return f"{key}: variable {name!r} of {path} must have dimensions (time, node, xyz)"
        n_nodes, (n_time, nodes, xyz) = scenario.tether.elements + 1, ds["position"].shape
        if n_time == 0 or ds["velocity"].shape != ds["position"].shape or xyz != 3:
            return f"{key}: {path} has no sample to start from (or mismatched variables)"
        if nodes != n_nodes:
            return f"{key}: {path} has {nodes} nodes, the scenario {n_nodes}"
        try:
            r = np.asarray(ds["position"].isel(time=-1).values, dtype=float)
            v = np.asarray(ds["velocity"].isel(time=-1).values, dtype=float)
        except Exception:  # noqa: BLE001 (truncated data, text where numbers belong)
            return f"{key}: the last sample of {path} cannot be read as numbers"
        embedded = ds.attrs.get("scenario_toml")
    for name, values, limit in (("position", r, MAX_COORDINATE), ("velocity", v, MAX_SPEED)):
        bad = np.flatnonzero(~np.all(np.isfinite(values) & (np.abs(values) <= limit), axis=1))
        if bad.size:
            return (f"{key}: {path}, variable {name!r}, last sample: node {bad[0]} is not finite "
                    f"or beyond +-{limit:g}")
    return _same_tether(scenario, embedded, key, path) or _elements_whole(scenario, r, key, path)


def _same_tether(scenario: "Scenario", embedded, key: str, path: Path) -> Optional[str]:
    """The file's own scenario (if embedded) has this scenario's tether and ends."""
    if not isinstance(embedded, str) or not embedded:
        return None
    try:
        other = tomllib.loads(embedded)
    except (tomllib.TOMLDecodeError, RecursionError):
        return f"{key}: the scenario embedded in {path} cannot be read"
    ours = {"tether.length": scenario.tether.length, "tether.elements": scenario.tether.elements,
            "tether.model": scenario.tether.model.value, "base.kind": scenario.base.kind.value,
            "top.kind": scenario.top.kind.value}
    for dotted, value in ours.items():
        table, field = dotted.split(".")
        theirs = other.get(table, {}).get(field) if isinstance(other.get(table), dict) else None
        if theirs is None:
            continue
        same = (math.isclose(theirs, value, rel_tol=1e-9) if isinstance(value, float)
                and isinstance(theirs, (int, float)) else theirs == value)
        if not same:
            return (f"{key}: {path} was written for another scenario: its {dotted} = "
                    f"{theirs!r:.40}, this scenario's {value!r}")
    return None


def _elements_whole(scenario: "Scenario", r, key: str, path: Path) -> Optional[str]:
    """No element of the start shape torn or collapsed (the simulator's limits)."""
    import numpy as np  # noqa: PLC0415 (only for a named gain file: listing scenarios stays fast)

    ratio = np.linalg.norm(np.diff(r, axis=0), axis=1) / (scenario.tether.length / scenario.tether.elements)
    bad = np.flatnonzero((ratio > 1.0 + MAX_STRAIN) | (ratio < MIN_LENGTH_FRACTION))
    if bad.size:
        j = int(bad[0])
        return (f"{key}: in the last sample of {path} element {j + 1} is {ratio[j]:.3g} times its "
                "unstretched length (a torn or collapsed tether; allowed "
                f"{MIN_LENGTH_FRACTION:g} to {1 + MAX_STRAIN:g})")
    return None


# --------------------------------------------------------------------------- gain file
def _gain_problem(scenario: "Scenario") -> Optional[str]:
    control = scenario.control
    if control is None or control.gain_file is None:
        return None
    path = resolve(scenario, control.gain_file)
    problem = design_problem(path)
    return f"control.gain_file = {control.gain_file!r}: {problem}" if problem else None
