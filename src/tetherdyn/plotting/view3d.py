"""Interactive 3-D view of a run: the tether and the balloon over time, in one offline HTML file.

plotly.js (from the ``plotly`` package, inlined: no network) draws the 3-D scene, which it can
rotate, zoom and pan; a small script of ours adds the run's controls: play/pause, a time
scrubber, an exaggeration factor on the deflection from t = 0 (a 20 km tether moves by metres
to tens of metres) and the colour (tension along the tether, or the deflection). plotly rather
than a three.js template: it ships its WebGL renderer, axes, colour bars and camera controls in
one well-kept package that the Python side can inline, so the page is one file with no code of
ours beyond the frame update.

Coordinates are shown at true scale (equal aspect) in km when the tether is longer than 5 km,
with the deflection multiplied by the chosen factor (stated in the scene's title); x and y share
one span, at least 0.4 of the height (room for their ticks and titles), and can be drawn longer
(ticks still true) for a tall, narrow scene. plotly draws a 3-D axis title on the middle of its
axis, in line with the tick labels (no standoff in a 3-D scene), so the ticks are placed at round
values outside the middle of each axis, and the titles are short (x, y, z; what they mean
is in the note under the scene): at true scale a 20 km tether's horizontal axes are short.
"""
from __future__ import annotations

import html
import json
from pathlib import Path

import numpy as np

from tetherdyn.io.results import read_dataset

MAX_FRAMES = 240
EXAGGERATIONS = (1, 10, 100, 1000)
STRETCHES = (1, 2, 5, 10)  # horizontal axes drawn longer: a 20 km tether is a thin line at true scale
MIN_HORIZONTAL = 0.4  # smallest horizontal span of the scene, as a fraction of its height
DEFAULT_EXAGGERATION = 10  # metres of motion on a 20 km tether are invisible at true scale
PLOT_HEIGHT_PX = 700
CAMERA_EYE = (0.6, -1.7, 0.25)  # the first view: from the side, looking cross-wind at the x-z plane
FONT_PX = 14  # ticks, axis titles and legend of the scene (plotly's default 12 px reads small)
TICKS_PER_AXIS = 6  # about this many round tick steps over an axis
# no tick within this distance of an axis' middle, where its title is (the title's half length
# and a label's, in the scene's aspect-ratio units as drawn from CAMERA_EYE: 1 is about half the
# plot's height)
TITLE_HALF_LENGTH = 0.15
MAX_TITLE_CLEARANCE = 0.35  # a fraction of the axis: the ticks near its ends always stay

_TEMPLATE = """<div class="tetherdyn-view" id="{id}" style="font-family:sans-serif;font-size:14px">
<div style="display:flex;gap:0.8em;align-items:center;flex-wrap:wrap">
<button id="{id}-play" type="button">Play</button>
<input id="{id}-time" type="range" min="0" max="{last}" value="0" step="1" style="flex:1;min-width:200px"
 aria-label="time">
<span id="{id}-label" style="min-width:7em"></span>
<label>deflection x <select id="{id}-exag">{exag_options}</select></label>
<label>horizontal axes x <select id="{id}-stretch">{stretch_options}</select></label>
<label>colour <select id="{id}-colour"><option value="tension">tension</option>
<option value="deflection">deflection</option></select></label>
</div>
<div id="{id}-plot" style="height:{height}px"></div>
<div style="color:#555;font-size:90%">{note}</div>
</div>
<script>(function(){{
var D = {data};
var plot = document.getElementById("{id}-plot"), slider = document.getElementById("{id}-time");
var label = document.getElementById("{id}-label"), exag = document.getElementById("{id}-exag");
var colour = document.getElementById("{id}-colour"), play = document.getElementById("{id}-play");
var stretch = document.getElementById("{id}-stretch");
var timer = null, n = D.r0.length, ZOOM = 1.45;  // the longest axis drawn at this size
function shape(k, f) {{
  var x = [], y = [], z = [];
  for (var i = 0; i < n; i++) {{
    x.push((D.r0[i][0] + f * D.d[k][i][0]) * D.scale);
    y.push((D.r0[i][1] + f * D.d[k][i][1]) * D.scale);
    z.push((D.r0[i][2] + f * D.d[k][i][2]) * D.scale);
  }}
  return [x, y, z];
}}
function ranges(f) {{
  var lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  for (var k = 0; k < D.t.length; k++) {{
    var s = shape(k, f);
    for (var a = 0; a < 3; a++) for (var i = 0; i < n; i++) {{
      lo[a] = Math.min(lo[a], s[a][i]); hi[a] = Math.max(hi[a], s[a][i]);
    }}
  }}
  var pad = Math.max(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) * 0.02;
  // x and y share one span (true scale), at least {min_horizontal} of the vertical one: a
  // horizontal axis squeezed to the data's few metres cannot hold its ticks and title
  var h = Math.max(hi[0] - lo[0], hi[1] - lo[1], {min_horizontal} * (hi[2] - lo[2]));
  return lo.map(function(v, a) {{
    if (a === 2) return [v - pad, hi[a] + pad];
    var mid = 0.5 * (v + hi[a]);
    return [mid - 0.5 * h - pad, mid + 0.5 * h + pad];
  }});
}}
var EYE = {eye}, EYE_NORM = Math.hypot(EYE[0], EYE[1], EYE[2]);
function ticks(r, a, aspect) {{
  // round values (1, 2 or 5 x 10^n apart) outside the middle of the axis, where its title goes;
  // no labels on an axis seen nearly end-on (from the first camera), too short for them
  var drawn = aspect * Math.sqrt(1 - Math.pow(EYE[a] / EYE_NORM, 2)), need = {title_half} / drawn;
  var clear = Math.min({max_clearance}, need), span = r[1] - r[0];
  var raw = span / {ticks_per_axis}, p = Math.pow(10, Math.floor(Math.log10(raw)));
  var step = p * (raw / p <= 1 ? 1 : raw / p <= 2 ? 2 : raw / p <= 5 ? 5 : 10);
  var digits = Math.max(0, -Math.floor(Math.log10(step) + 1e-9)), vals = [], text = [];
  for (var i = Math.ceil(r[0] / step - 1e-9); i * step <= r[1] + 1e-9 * span; i++) {{
    if (Math.abs((i * step - r[0]) / span - 0.5) < clear) continue;
    vals.push(i * step); text.push((i * step).toFixed(digits));
  }}
  return {{tickmode: "array", tickvals: vals, ticktext: text, showticklabels: need <= {max_clearance}}};
}}
function axis(title, r, a, aspect) {{
  return Object.assign({{title: {{text: title + " [" + D.unit + "]"}}, range: r}}, ticks(r, a, aspect[a]));
}}
function values(k) {{
  if (colour.value === "tension") return D.tension[k];
  var out = [];
  for (var i = 0; i < n; i++) out.push(Math.hypot(D.d[k][i][0], D.d[k][i][1], D.d[k][i][2]));
  return out;
}}
var box = null;
function draw() {{
  var k = +slider.value, f = +exag.value, s = shape(k, f), c = values(k);
  var tension = colour.value === "tension";
  var cmax = tension ? D.tension_max : Math.max(D.deflection_max, 1e-9);
  var cmin = tension ? D.tension_min : 0;
  var title = tension ? "tension [" + D.tension_unit + "]" : "deflection [m]";
  var data = [
    {{type: "scatter3d", mode: "lines+markers", x: s[0], y: s[1], z: s[2], name: "tether",
      line: {{width: 8, color: c, colorscale: "Viridis", cmin: cmin, cmax: cmax}},
      marker: {{size: 2.5, color: c, colorscale: "Viridis", cmin: cmin, cmax: cmax,
               colorbar: {{title: {{text: title}}, len: 0.7}}}},
      hovertemplate: "x %{{x:.3f}}<br>y %{{y:.3f}}<br>z %{{z:.3f}} " + D.unit + "<extra></extra>"}},
    {{type: "scatter3d", mode: "markers", x: [s[0][n - 1]], y: [s[1][n - 1]], z: [s[2][n - 1]],
      name: D.top_name, marker: {{size: 12, color: "#d62728"}}}},
    {{type: "scatter3d", mode: "markers", x: [s[0][0]], y: [s[1][0]], z: [s[2][0]],
      name: D.base_name, marker: {{size: 7, color: "#1f77b4", symbol: "square"}}}}];
  var h = +stretch.value, r = box[f];
  var spans = r.map(function(a, i) {{ return (a[1] - a[0]) * (i < 2 ? h : 1); }});
  var big = Math.max.apply(null, spans) / ZOOM, aspect = spans.map(function(v) {{ return v / big; }});
  var layout = {{uirevision: "keep", margin: {{l: 0, r: 0, t: 30, b: 0}}, font: {{size: {font_px}}},
    title: {{text: D.title + (f > 1 ? " (deflection from t = 0 drawn x" + f + ")" : ""),
             font: {{size: 15}}}}, legend: {{x: 0, y: 1}},
    scene: {{aspectmode: "manual",
      aspectratio: {{x: aspect[0], y: aspect[1], z: aspect[2]}},
      camera: {{eye: {{x: EYE[0], y: EYE[1], z: EYE[2]}}, projection: {{type: "orthographic"}}}},
      xaxis: axis("x", r[0], 0, aspect), yaxis: axis("y", r[1], 1, aspect),
      zaxis: axis("z", r[2], 2, aspect)}}}};
  Plotly.react(plot, data, layout, {{responsive: true, displaylogo: false}});
  label.textContent = "t = " + D.t[k].toFixed(0) + " s";
}}
function ensureBox() {{
  box = box || {{}};
  var f = +exag.value;
  if (!box[f]) box[f] = ranges(f);
}}
slider.addEventListener("input", draw);
exag.addEventListener("change", function() {{ ensureBox(); draw(); }});
colour.addEventListener("change", draw);
stretch.addEventListener("change", draw);
play.addEventListener("click", function() {{
  if (timer) {{ clearInterval(timer); timer = null; play.textContent = "Play"; return; }}
  play.textContent = "Pause";
  timer = setInterval(function() {{
    slider.value = (+slider.value + 1) % D.t.length; draw();
  }}, 80);
}});
ensureBox(); draw();
}})();</script>"""


def view_data(ds, max_frames: int = MAX_FRAMES, title: str | None = None) -> dict:
    """The frames of a results dataset as plain lists for the page (see module doc)."""
    t = ds["time"].values
    idx = np.unique(np.round(np.linspace(0, t.size - 1, min(max_frames, t.size))).astype(int))
    r = ds["position"].values[idx]
    r0 = r[0]
    tension = ds["tension"].values[idx]  # (frames, elements) N
    node_t = np.empty(r.shape[:2])
    node_t[:, 1:-1] = 0.5 * (tension[:, 1:] + tension[:, :-1])
    node_t[:, 0], node_t[:, -1] = tension[:, 0], tension[:, -1]
    big = float(np.max(np.abs(node_t))) > 1e6
    t_scale, t_unit = (1e-6, "MN") if big else (1e-3, "kN")
    km = float(np.ptp(r0[:, 2])) > 5e3 or float(np.max(np.abs(r0))) > 5e3
    d = np.round(r - r0, 3)
    name = title or ds.attrs.get("scenario_name", "run")
    has_balloon = "balloon_position" in ds
    return {"t": np.round(t[idx], 3).tolist(), "r0": r0.tolist(), "d": d.tolist(),
            "tension": np.round(node_t * t_scale, 5).tolist(), "tension_unit": t_unit,
            "tension_min": float(node_t.min() * t_scale), "tension_max": float(node_t.max() * t_scale),
            "deflection_max": float(np.max(np.linalg.norm(d, axis=2))),
            "scale": 1e-3 if km else 1.0, "unit": "km" if km else "m", "title": name,
            "top_name": "balloon (marker not to scale)" if has_balloon else "top",
            "base_name": "ship" if "thrust" in ds else "base"}


def view_fragment(source, element_id: str = "tetherdyn-view", title: str | None = None,
                  max_frames: int = MAX_FRAMES) -> str:
    """The view's HTML (controls, plot div, script) for a page that already loads plotly.js;
    ``source`` is a results Dataset or the path of a results file; ``title`` above the scene
    (default: the scenario's name)."""
    ds = source if hasattr(source, "data_vars") else read_dataset(source)
    data = view_data(ds, max_frames, title)
    note = (f"x downwind, y cross-wind, z up (altitude). Equal aspect (true scale) in {data['unit']} unless "
            "'horizontal axes' stretches x and y (their ticks stay true); the deflection from t = 0 "
            "is multiplied by the chosen factor. Drag to rotate, scroll to zoom.")
    options = "".join(f"<option value='{e}'{' selected' if e == DEFAULT_EXAGGERATION else ''}>{e}</option>"
                      for e in EXAGGERATIONS)
    stretches = "".join(f"<option value='{e}'>{e}</option>" for e in STRETCHES)
    return _TEMPLATE.format(id=html.escape(element_id), last=len(data["t"]) - 1,
                            exag_options=options, stretch_options=stretches, height=PLOT_HEIGHT_PX, note=note,
                            min_horizontal=MIN_HORIZONTAL, ticks_per_axis=TICKS_PER_AXIS, font_px=FONT_PX,
                            eye=list(CAMERA_EYE), title_half=TITLE_HALF_LENGTH,
                            max_clearance=MAX_TITLE_CLEARANCE,
                            data=json.dumps(data, separators=(",", ":")).replace("</", "<\\/"))


def plotly_script() -> str:
    """plotly.js inlined as one <script> element (works offline)."""
    from plotly.offline import get_plotlyjs  # noqa: PLC0415 (plotly: the optional plot extra)

    return "<script>" + get_plotlyjs() + "</script>"


def view_page(source, title: str | None = None, max_frames: int = MAX_FRAMES) -> str:
    """A self-contained HTML page with the view of one run."""
    name = html.escape(f"{title}: 3-D view" if title else "tetherdyn 3-D view")
    return (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{name}</title>"
            f"{plotly_script()}</head><body style='margin:1em'>"
            f"{view_fragment(source, title=title, max_frames=max_frames)}</body></html>")


def write_view(source, path, max_frames: int = MAX_FRAMES, title: str | None = None) -> Path:
    """Write :func:`view_page` of ``source`` to ``path`` atomically; returns the path. ``title``
    defaults to the file's stem when ``source`` is a path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if title is None and isinstance(source, (str, Path)):
        title = Path(source).stem
    tmp = path.with_suffix(path.suffix + ".tmp")
    try:
        tmp.write_text(view_page(source, title, max_frames), encoding="utf-8")
        tmp.replace(path)
    finally:
        tmp.unlink(missing_ok=True)
    return path
