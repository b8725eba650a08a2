"""What a sweep varies, and the runs it resolves to (checked before any run starts).

A sweep is a base scenario (built-in name or TOML path) with fixed ``--set`` overrides, plus a
list of *points*: each point maps dotted scenario keys (any key the loader accepts, e.g.
``environment.gusts[0].duration``, ``control.enabled``, ``tether.elements``) to values.
:func:`resolve` turns every point into its validated scenario and the run id that keys its
result (:func:`run_id`); a bad key or value in any point is reported, with the key, the value
and what is allowed, before anything is computed.
"""
from __future__ import annotations

import csv
import hashlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional

from tetherdyn import __version__
from tetherdyn.errors import ScenarioError
from tetherdyn.scenarios.loader import load_scenario, parse_override, scenario_to_toml

SEED_KEY = "environment.turbulence.seed"  # what --seeds sets
CONTROL_KEY = "control.enabled"  # what --open-and-closed sets


@dataclass(frozen=True)
class Vary:
    """One ``--vary`` factor: explicit ``values``, or ``bounds`` (lo, hi) for a Latin hypercube.

    ``integer``: both bounds were written as integers, so sampled values are rounded to ints.
    """

    key: str
    values: tuple = ()
    bounds: Optional[tuple[float, float]] = None
    integer: bool = False


def split_top_level(text: str, sep: str) -> list[str]:
    """``text`` split at ``sep`` outside brackets, braces and quotes (``[1, 2],3`` -> 2 items)."""
    parts, depth, quote, start = [], 0, "", 0
    for i, ch in enumerate(text):
        if quote:
            quote = "" if ch == quote else quote
        elif ch in "\"'":
            quote = ch
        elif ch in "[{":
            depth += 1
        elif ch in "]}":
            depth -= 1
        elif ch == sep and depth == 0:
            parts.append(text[start:i])
            start = i + 1
    parts.append(text[start:])
    return [p.strip() for p in parts]


def parse_value(key: str, raw: str) -> Any:
    """One value as ``--set`` reads it (a TOML value, else a plain string)."""
    return parse_override(f"{key}={raw}")[1]


def parse_vary(text: str) -> Vary:
    """``KEY=v1,v2,...`` (a list of values) or ``KEY=lo:hi`` (a range for ``--lhs``)."""
    key, sep, raw = text.partition("=")
    key, raw = key.strip(), raw.strip()
    if not sep or not key or not raw:
        raise ScenarioError(f"--vary {text!r}: expected KEY=v1,v2,... or KEY=lo:hi "
                            "(e.g. environment.gusts[0].duration=20,60,120)")
    ends = split_top_level(raw, ":")
    if len(ends) == 2:
        lo, hi = (parse_value(key, e) for e in ends)
        if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in (lo, hi)):
            raise ScenarioError(f"--vary {key}={raw}: a range lo:hi needs two numbers")
        if not lo < hi:
            raise ScenarioError(f"--vary {key}={raw}: the lower end must be below the upper end")
        return Vary(key, bounds=(float(lo), float(hi)),
                    integer=isinstance(lo, int) and isinstance(hi, int))
    values = tuple(parse_value(key, item) for item in split_top_level(raw, ","))
    if any(item == "" for item in split_top_level(raw, ",")):
        raise ScenarioError(f"--vary {key}={raw}: an empty value in the list")
    return Vary(key, values=values)


@dataclass(frozen=True)
class Task:
    """One run of a sweep: its inputs (the point), its scenario and the id of its result."""

    run_id: str
    inputs: dict  # dotted key -> value, as varied
    scenario: Any  # tetherdyn.scenarios.schema.scenario.Scenario


@dataclass
class SweepSpec:
    """A base scenario, fixed overrides and the points to run."""

    scenario: str  # built-in name or TOML path
    points: list[dict]
    overrides: dict = field(default_factory=dict)


def run_id(scenario) -> str:
    """The hash (16 hex digits of SHA-256) of a scenario's normalised TOML, the folder its
    file names are resolved against and the tetherdyn version: equal ids, equal runs."""
    text = "\n".join((__version__, str(scenario.source_dir), scenario_to_toml(scenario)))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


def resolve(spec: SweepSpec) -> list[Task]:
    """Every point's validated scenario and run id, in point order; one ScenarioError that
    lists every distinct problem (key = value: allowed) when any point is bad."""
    tasks, problems, bad = [], [], 0
    for point in spec.points:
        try:
            sc = load_scenario(spec.scenario, {**spec.overrides, **point})
        except ScenarioError as exc:
            bad += 1
            for line in (exc.problems or [str(exc)]):
                if line not in problems:
                    problems.append(line)
            continue
        tasks.append(Task(run_id(sc), dict(point), sc))
    if problems:
        raise ScenarioError(f"sweep of {spec.scenario!r}: {bad} of {len(spec.points)} runs are not "
                            "valid scenarios", problems)
    return tasks


def read_list(path: Path) -> list[dict]:
    """The points of a CSV file: a header of dotted keys, one run per row, each cell read as
    ``--set`` reads a value (TOML, else a plain string); an empty cell leaves the key unset."""
    label = f"--list {str(path)!r}"
    if not path.is_file():
        raise ScenarioError(f"{label}: {'is a folder' if path.is_dir() else 'no such file'}")
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            rows = list(csv.reader(fh))
    except (UnicodeDecodeError, csv.Error) as exc:
        raise ScenarioError(f"{label}: not a UTF-8 CSV file ({exc})") from None
    rows = [r for r in rows if any(cell.strip() for cell in r)]
    if len(rows) < 2:
        raise ScenarioError(f"{label}: needs a header of scenario keys and at least one row")
    header = [h.strip() for h in rows[0]]
    if any(not h for h in header) or len(set(header)) != len(header):
        raise ScenarioError(f"{label}: the header must name each key once, none empty (got {header})")
    points = []
    for n, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise ScenarioError(f"{label}, line {n}: {len(row)} cells for {len(header)} keys")
        points.append({k: parse_value(k, v) for k, v in zip(header, row) if v.strip()})
    return points
