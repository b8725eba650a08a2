"""Validation results as text, JSON-ready dicts and the Markdown table of docs/validation.md."""
from __future__ import annotations

import os
from pathlib import Path

from tetherdyn.io.results import _atomic_write
from tetherdyn.validation import CaseResult

BEGIN = "<!-- validation-results:begin -->"
END = "<!-- validation-results:end -->"
_COLUMNS = ("quantity", "theory", "model", "error", "tolerance", "pass")


def _rows(result: CaseResult) -> list[tuple[str, ...]]:
    rows = []
    for c in result.checks:
        kind = "" if c.relative else f" {c.unit or 'abs'}"
        unit = f" [{c.unit}]" if c.unit else ""
        rows.append((c.quantity + unit, f"{c.theory:.6g}", f"{c.model:.6g}",
                     f"{c.error:+.3g}{kind}", f"{c.tolerance:.3g}{kind}",
                     "yes" if c.passed else "NO"))
    return rows


def counts(results: list[CaseResult]) -> dict:
    """How many cases passed, failed, were not available."""
    out = {"passed": 0, "failed": 0, "not available": 0}
    for r in results:
        out["not available" if not r.available else "passed" if r.passed else "failed"] += 1
    return out


def text_report(results: list[CaseResult]) -> str:
    """One block per case: a header line, then an aligned table of its checks."""
    lines = []
    for r in results:
        lines.append(f"{r.name}: {r.title}  [{r.status}, {r.wall_time_s:.1f} s]")
        if r.message:
            lines.append(f"  {r.message}")
        rows = [_COLUMNS] + _rows(r)
        widths = [max(len(row[i]) for row in rows) for i in range(len(_COLUMNS))]
        for row in rows if r.checks else []:
            lines.append("  " + "  ".join(cell.ljust(w) if i == 0 else cell.rjust(w)
                                          for i, (cell, w) in enumerate(zip(row, widths))).rstrip())
        for basis in dict.fromkeys(c.basis for c in r.checks if c.basis):
            lines.append(f"  tolerance: {basis}")
        lines.append("")
    c = counts(results)
    lines.append(f"{c['passed']} passed, {c['failed']} failed, {c['not available']} not available "
                 "(errors relative unless a unit is given; |error| <= tolerance passes)")
    return "\n".join(lines)


def markdown_report(results: list[CaseResult], relative_to: Path) -> str:
    """The results table and the plots (paths relative to ``relative_to``, the page's folder)."""
    columns = ("case",) + _COLUMNS + ("tolerance from",)
    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    for r in results:
        if not r.checks:
            lines.append(f"| `{r.name}` | {r.status}: {r.message} |" + " |" * (len(columns) - 2))
        for k, (row, check) in enumerate(zip(_rows(r), r.checks)):
            cells = " | ".join(cell.replace("|", "\\|") for cell in row + (check.basis,))
            lines.append(f"| {'`' + r.name + '`' if k == 0 else ''} | {cells} |")
    c = counts(results)
    lines += ["", f"{c['passed']} cases passed, {c['failed']} failed, {c['not available']} not "
              "available. Errors are relative unless a unit is given.", ""]
    for r in results:
        for plot in r.plots:
            link = Path(os.path.relpath(Path(plot).resolve(), Path(relative_to).resolve())).as_posix()
            lines.append(f"![{r.name}: {r.title}]({link})")
            lines.append("")
    return "\n".join(lines)


def update_markdown(path: Path, results: list[CaseResult]) -> Path:
    """Replace the text between the BEGIN and END marker lines of ``path`` by the results
    (atomically). Raises ValueError when the file lacks the markers."""
    path = Path(path)
    text = path.read_text(encoding="utf-8")
    start, stop = text.find(BEGIN), text.find(END)
    if start < 0 or stop < start:
        raise ValueError(f"{path} has no '{BEGIN}' ... '{END}' block for the results")
    body = markdown_report(results, path.parent)
    new = text[: start + len(BEGIN)] + "\n" + body + "\n" + text[stop:]
    return _atomic_write(path, lambda tmp: tmp.write_text(new, encoding="utf-8"))
