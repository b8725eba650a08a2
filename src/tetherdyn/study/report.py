"""Render the study's report as markdown and as one self-contained HTML page.

The content is a list of blocks, rendered twice: ``("h", level, text)``, ``("p", text)``,
``("verdict", text)``, ``("table", headers, rows)``, ``("img", path, caption)`` and
``("view", run_file, page, caption)`` (an interactive 3-D view, :mod:`tetherdyn.plotting.view3d`). Both
start with a table of contents of the level-2 and level-3 headings. The HTML embeds each PNG as
base64 (click a figure for its full size) and plotly.js once for the views, so the page opens
anywhere, offline, without its folder.
"""
from __future__ import annotations

import base64
import html
import math
import os
import re
from pathlib import Path

from tetherdyn.plotting.view3d import plotly_script, view_fragment

CSS = ("body{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;line-height:1.45;"
       "color:#222;font-size:16px}"
       "table{border-collapse:collapse;margin:1em 0;font-size:90%}"
       "td,th{border:1px solid #bbb;padding:3px 7px;text-align:right}th{background:#eee}"
       "td:first-child,th:first-child{text-align:left}"
       "figure{margin:1.5em 0}figure img{width:100%;cursor:zoom-in;border:1px solid #ddd}"
       ".verdict{border:2px solid #444;padding:0.8em;background:#f7f7e8}"
       "figcaption{font-size:90%;color:#555}nav.toc{background:#f4f4f4;padding:0.5em 1em}"
       "nav.toc li.h3{margin-left:1.5em;font-size:92%}"
       "#zoom{display:none;position:fixed;inset:0;background:rgba(0,0,0,.85);overflow:auto;z-index:9;"
       "cursor:zoom-out}#zoom img{display:block;margin:1em auto;max-width:none;background:#fff}")
# click a figure: show it at its natural size in an overlay (the same embedded image)
ZOOM_JS = ("<div id='zoom' onclick=\"this.style.display='none'\"><img alt='full size'></div><script>"
           "document.querySelectorAll('figure img').forEach(function(i){i.addEventListener('click',"
           "function(){var z=document.getElementById('zoom');z.firstChild.src=i.src;"
           "z.style.display='block';});});</script>")


def fmt(value, digits: int = 3) -> str:
    """A number for a table: ``digits`` significant figures, '-' for None/NaN, text as is;
    a number of more integer digits than that, below a million, rounded to a whole number
    (2572, not 2.57e+03)."""
    if value is None:
        return "-"
    if isinstance(value, str):
        return value
    if isinstance(value, float) and not math.isfinite(value):
        return "-" if math.isnan(value) else ("inf" if value > 0 else "-inf")
    if 10 ** digits <= abs(value) < 1e6:
        return f"{value:.0f}"
    return f"{value:.{digits}g}"


def anchor(text: str) -> str:
    """The id of a heading (lower case, runs of other characters as '-')."""
    return re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-")


def _toc(blocks: list) -> list[tuple[int, str]]:
    return [(b[1], b[2]) for b in blocks if b[0] == "h" and b[1] in (2, 3)]


def to_markdown(blocks: list, folder: Path) -> str:
    out = ["## Contents", ""]
    out += [("  " if level == 3 else "") + f"- [{text}](#{anchor(text)})" for level, text in _toc(blocks)]
    out.append("")
    for b in blocks:
        if b[0] == "h":
            out.append("#" * b[1] + " " + b[2])
        elif b[0] in ("p", "verdict"):
            out.append(b[1])
        elif b[0] == "table":
            headers, rows = b[1], b[2]
            out.append("| " + " | ".join(headers) + " |")
            out.append("|" + "|".join("---" for _ in headers) + "|")
            out.extend("| " + " | ".join(fmt(c) for c in row) + " |" for row in rows)
        elif b[0] == "img":
            out.append(f"![{b[2]}]({os.path.relpath(b[1], folder)})\n\n*{b[2]}*")
        elif b[0] == "view":
            out.append(f"[{b[3]}]({os.path.relpath(b[2], folder)})")
        out.append("")
    return "\n".join(out)


def _inline(text: str) -> str:
    """Escape, then render **bold** and `code` of the markdown subset used in the blocks."""
    t = html.escape(text)
    t = re.sub(r"\*\*(.+?)\*\*", r"<b>\1</b>", t)
    return re.sub(r"`(.+?)`", r"<code>\1</code>", t)


def to_html(blocks: list, title: str) -> str:
    head = ""
    if any(b[0] == "view" for b in blocks):
        head = plotly_script()
    out = [f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title>"
           f"<style>{CSS}</style>{head}</head><body><h1>{html.escape(title)}</h1>"]
    out.append("<nav class='toc'><b>Contents</b><ul>" + "".join(
        f"<li class='h{level}'><a href='#{anchor(text)}'>{_inline(text)}</a></li>"
        for level, text in _toc(blocks)) + "</ul></nav>")
    for b in blocks:
        if b[0] == "h":
            out.append(f"<h{b[1]} id='{anchor(b[2])}'>{_inline(b[2])}</h{b[1]}>")
        elif b[0] == "p":
            out.append("<p>" + "<br>".join(_inline(line) for line in b[1].split("\n")) + "</p>")
        elif b[0] == "verdict":
            out.append("<div class='verdict'>" + "<br>".join(_inline(x) for x in b[1].split("\n"))
                       + "</div>")
        elif b[0] == "table":
            head = "".join(f"<th>{_inline(h)}</th>" for h in b[1])
            body = "".join("<tr>" + "".join(f"<td>{_inline(fmt(c))}</td>" for c in row) + "</tr>"
                           for row in b[2])
            out.append(f"<table><tr>{head}</tr>{body}</table>")
        elif b[0] == "img":
            data = base64.b64encode(Path(b[1]).read_bytes()).decode("ascii")
            out.append(f"<figure><img src='data:image/png;base64,{data}' alt='{html.escape(b[2])}'>"
                       f"<figcaption>{_inline(b[2])} (click for full size)</figcaption></figure>")
        elif b[0] == "view":
            out.append(f"<figure>{view_fragment(b[1], anchor(b[3])[:40], Path(b[1]).stem)}"
                       f"<figcaption>{_inline(b[3])}</figcaption></figure>")
    out.append(ZOOM_JS + "</body></html>")
    return "\n".join(out)


def write_report(blocks: list, folder: Path, title: str) -> tuple[Path, Path]:
    """Write ``folder/report.md`` and ``folder/report.html`` atomically; returns both paths."""
    folder = Path(folder)
    md, page = folder / "report.md", folder / "report.html"
    for path, text in ((md, "# " + title + "\n\n" + to_markdown(blocks, folder)),
                       (page, to_html(blocks, title))):
        tmp = path.with_suffix(path.suffix + ".tmp")
        tmp.write_text(text, encoding="utf-8")
        tmp.replace(path)
    return md, page
