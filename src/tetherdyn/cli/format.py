"""What the commands print: JSON documents and aligned ``key  value`` rows on stdout, tables,
and one-line ``tetherdyn: ...`` messages (warnings, errors, progress) on stderr."""
from __future__ import annotations

import json
import math
import sys
from typing import Any, Iterable, Sequence

PROG = "tetherdyn"


def say(text: str) -> None:
    """One line ``tetherdyn: text`` on stderr, flushed at once; one write, so that lines from
    a progress thread and the main thread never mix."""
    print(f"{PROG}: {text}\n", end="", file=sys.stderr, flush=True)


def warn(warnings: Iterable[str]) -> None:
    """Each warning as a ``tetherdyn: warning: ...`` line on stderr."""
    for w in warnings:
        say(f"warning: {w}")


def print_json(doc: Any) -> None:
    """Write ``doc`` as JSON to stdout (numpy scalars and arrays, paths and enums converted)."""

    def default(obj: Any) -> Any:
        if hasattr(obj, "tolist"):  # numpy arrays and scalars
            return obj.tolist()
        if hasattr(obj, "value") and not callable(obj.value):  # enums
            return obj.value
        return str(obj)

    json.dump(doc, sys.stdout, indent=2, default=default)
    sys.stdout.write("\n")


def format_value(value: Any) -> str:
    """A value of a ``key  value`` row: floats (also in lists) to 6 significant digits."""
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, list) and value and all(isinstance(v, float) for v in value):
        return "[" + ", ".join(f"{v:.6g}" for v in value) + "]"
    return str(value)


def print_rows(rows: Sequence[tuple[str, Any]], warnings: Iterable[str] = ()) -> None:
    """Aligned ``key  value`` lines on stdout (:func:`format_value`); warnings on stderr."""
    width = max(len(k) for k, _ in rows)
    for key, value in rows:
        print(f"{key:<{width}}  {format_value(value)}")
    warn(warnings)


def format_cell(value: Any) -> str:
    """A table cell: None as ``-``, floats to 4 significant digits."""
    if value is None:
        return "-"
    if isinstance(value, float):
        return "nan" if math.isnan(value) else ("inf" if math.isinf(value) else f"{value:.4g}")
    return str(value)


def format_table(rows: Sequence[dict], columns: Sequence[str]) -> str:
    """Plain-text table of ``columns`` of ``rows``, right-aligned under a header line."""
    cells = [[format_cell(r.get(c, "")) for c in columns] for r in rows]
    widths = [max([len(c), *(len(row[i]) for row in cells)]) for i, c in enumerate(columns)]
    lines = ["  ".join(c.rjust(w) for c, w in zip(columns, widths))]
    lines += ["  ".join(v.rjust(w) for v, w in zip(row, widths)) for row in cells]
    return "\n".join(lines)
