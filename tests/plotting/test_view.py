"""The interactive 3-D view (`tetherdyn view`) and the report page, as a person sees them: the
frame data, the command, and both pages rendered in headless Chromium (skipped where no
browser exists): no console errors, a 3-D scene that is not blank, a scrubber, an
exaggeration and a horizontal-stretch control that change the picture. Screenshots go to the
test's tmp dir."""
from __future__ import annotations

import io
import shutil
from pathlib import Path

import numpy as np
import pytest
from test_plotting import ship_run

from tetherdyn.cli import main
from tetherdyn.io import write_dataset
from tetherdyn.plotting.view3d import (
    CAMERA_EYE,
    MAX_TITLE_CLEARANCE,
    MIN_HORIZONTAL,
    TITLE_HALF_LENGTH,
    view_data,
    write_view,
)

CHROMIUM_ARGS = ["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader"]


def test_view_frames_are_deflections_from_the_first_sample():
    ds = ship_run(nt=41)
    d = view_data(ds, max_frames=11)
    assert len(d["t"]) == 11 and d["t"][0] == 0.0 and d["t"][-1] == 10.0
    assert d["unit"] == "km" and d["scale"] == 1e-3  # a 20 km tether
    r = ds["position"].values
    np.testing.assert_allclose(d["r0"], r[0])
    np.testing.assert_allclose(d["d"][0], 0.0)
    np.testing.assert_allclose(d["d"][-1], np.round(r[-1] - r[0], 3))
    assert d["tension_unit"] == "kN" and d["tension_min"] <= d["tension_max"]
    assert d["base_name"] == "ship"


def test_view_command_writes_one_offline_page(tmp_path, capsys):
    run = write_dataset(ship_run(nt=11), tmp_path / "run.nc")
    assert main(["view", str(run)]) == 0
    page = tmp_path / "run_view.html"
    assert capsys.readouterr().out.strip() == str(page)
    text = page.read_text()
    assert "<script src" not in text and "Plotly.react" in text  # plotly.js inlined
    assert not list(tmp_path.glob("*.tmp"))
    assert main(["view", str(tmp_path / "missing.nc")]) == 2
    assert "not found" in capsys.readouterr().err
    assert main(["view", str(run), "--frames", "1"]) == 2


@pytest.fixture(scope="module")
def browser():
    sync_api = pytest.importorskip("playwright.sync_api",
                                   reason="playwright is not installed (pip install playwright)")
    with sync_api.sync_playwright() as p:
        # the system Chromium, else a browser that `playwright install chromium` downloaded
        path = shutil.which("chromium") or shutil.which("chromium-browser")
        if path is None and Path(p.chromium.executable_path).exists():
            path = p.chromium.executable_path
        if path is None:
            pytest.skip("no Chromium on this machine to render the pages (apt-get install "
                        "chromium, or playwright install chromium)")
        b = p.chromium.launch(executable_path=path, args=CHROMIUM_ARGS)
        yield b
        b.close()


def _open(browser, page_file, errors):
    page = browser.new_page(viewport={"width": 1300, "height": 950})
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(page_file.as_uri(), timeout=120_000)
    page.wait_for_selector("canvas", state="attached", timeout=60_000)
    page.wait_for_timeout(1000)
    return page


def _pixels(png: bytes) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=float)


def _drawn(png: bytes) -> int:
    """Pixels that are neither white nor near-white: what the scene drew."""
    return int(np.sum(np.any(_pixels(png) < 200, axis=2)))


def _scrub(page, element_id, frame, exaggeration):
    page.fill(f"#{element_id}-time", str(frame))
    page.dispatch_event(f"#{element_id}-time", "input")
    page.select_option(f"#{element_id}-exag", str(exaggeration))
    page.wait_for_timeout(800)


def _assert_ticks_clear_of_titles(page) -> list[str]:
    """plotly writes a 3-D axis title on the middle of the axis, in line with its tick labels: each
    axis has round ticks (two at least), none in the middle where they would print over the title,
    and no labels where the first camera sees the axis too short for them and its title; returns
    the axes with labels."""
    scene = page.evaluate("document.getElementById('tetherdyn-view-plot').layout.scene")
    eye = np.array(CAMERA_EYE) / np.linalg.norm(CAMERA_EYE)
    labelled = []
    for k, a in enumerate("xyz"):
        ax = scene[f"{a}axis"]
        need = TITLE_HALF_LENGTH / (scene["aspectratio"][a] * np.sqrt(1 - eye[k] ** 2))
        (lo, hi), vals = ax["range"], np.array(ax["tickvals"])
        assert vals.size >= 2 and np.all((vals >= lo) & (vals <= hi)), (a, vals, lo, hi)
        middle = np.abs((vals - lo) / (hi - lo) - 0.5)
        assert np.all(middle >= min(MAX_TITLE_CLEARANCE, need)), (a, vals, need)
        assert [float(t) for t in ax["ticktext"]] == pytest.approx(vals)
        assert ax["showticklabels"] == (need <= MAX_TITLE_CLEARANCE), (a, need)
        labelled += [a] * ax["showticklabels"]
    return labelled


def test_view_renders_and_the_scrubber_moves_the_tether(browser, tmp_path):
    ds = ship_run(nt=41)
    page_file = write_view(ds, tmp_path / "view.html", max_frames=21)
    errors: list = []
    page = _open(browser, page_file, errors)
    plot = page.locator("#tetherdyn-view-plot")
    first = plot.screenshot(path=str(tmp_path / "view_start.png"))
    assert _drawn(first) > 2000, "the 3-D scene is blank"
    assert page.text_content("#tetherdyn-view-label") == "t = 0 s"
    scene = page.evaluate("document.getElementById('tetherdyn-view-plot').layout.scene")
    (x0, x1), (y0, y1), (z0, z1) = (scene[f"{a}axis"]["range"] for a in "xyz")
    # the 1e-12 m cross-wind motion gets the same span as x (true scale), MIN_HORIZONTAL of the
    # height at least: room for its ticks and title
    assert x1 - x0 == pytest.approx(y1 - y0) and y1 - y0 >= MIN_HORIZONTAL * (z1 - z0)
    assert scene["aspectratio"]["y"] == pytest.approx(scene["aspectratio"]["z"] * (y1 - y0) / (z1 - z0))
    assert "drawn x10" in page.evaluate("document.getElementById('tetherdyn-view-plot').layout.title.text")
    assert "z" in _assert_ticks_clear_of_titles(page)
    _scrub(page, "tetherdyn-view", 15, 10)
    moved = plot.screenshot(path=str(tmp_path / "view_scrubbed.png"))
    assert page.text_content("#tetherdyn-view-label") == f"t = {ds['time'].values[30]:.0f} s"
    assert np.mean(np.abs(_pixels(moved) - _pixels(first))) > 0.05, "scrubbing changed nothing"
    page.select_option("#tetherdyn-view-stretch", "5")  # the horizontal axes drawn 5 times longer
    page.wait_for_timeout(800)
    wide = plot.screenshot(path=str(tmp_path / "view_stretched.png"))
    assert {"x", "y"} <= set(_assert_ticks_clear_of_titles(page))  # long enough now for labels
    assert np.mean(np.abs(_pixels(wide) - _pixels(moved))) > 0.05, "the stretch changed nothing"
    page.click("#tetherdyn-view-play")
    page.wait_for_timeout(600)
    assert page.text_content("#tetherdyn-view-play") == "Pause"
    page.click("#tetherdyn-view-play")
    assert errors == []


def test_report_page_renders_with_contents_figures_and_view(browser, tmp_path):
    from tetherdyn.plotting.run import plot_run
    from tetherdyn.study.report import anchor, write_report

    run = write_dataset(ship_run(nt=21), tmp_path / "run.nc")
    png = plot_run(run, tmp_path / "plots")[3]
    caption = "Interactive 3-D view of the run"
    blocks = [("h", 2, "Summary"), ("verdict", "**Verdict: SAFE**"), ("h", 2, "Figures"),
              ("img", str(png), "tension"), ("h", 2, "Views"),
              ("view", str(run), str(tmp_path / "v.html"), caption)]
    _, report = write_report(blocks, tmp_path, "Report")
    errors: list = []
    page = _open(browser, report, errors)
    page.screenshot(path=str(tmp_path / "report_top.png"))
    assert page.locator("nav.toc a").count() == 3
    page.click("figure img")  # a figure opens at full size
    assert page.locator("#zoom").is_visible()
    page.screenshot(path=str(tmp_path / "report_zoom.png"))
    page.click("#zoom")
    assert not page.locator("#zoom").is_visible()
    view_id = anchor(caption)[:40]
    plot = page.locator(f"#{view_id}-plot")
    plot.scroll_into_view_if_needed()
    first = plot.screenshot(path=str(tmp_path / "report_view.png"))
    assert _drawn(first) > 2000, "the embedded 3-D scene is blank"
    _scrub(page, view_id, 20, 100)
    moved = plot.screenshot(path=str(tmp_path / "report_view_scrubbed.png"))
    assert np.mean(np.abs(_pixels(moved) - _pixels(first))) > 0.05
    assert errors == []
