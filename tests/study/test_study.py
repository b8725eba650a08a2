"""The VHATB study: stress formulas against closed forms, and the quick study end to end.

The quick study (N = 10, one gust duration, short runs) is run once per module; it must produce
every table and figure with finite values, the expected signs, and a self-contained HTML page.
"""
from __future__ import annotations

import base64
import json
import math
import os
import re
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from tetherdyn.analysis.metrics import reduction
from tetherdyn.physics.stresses import bore_pressure, hoop_stress, lame_hoop_factor, safety_factor, von_mises
from tetherdyn.study import cases


def test_lame_hoop_factor_for_200_100_mm_and_thin_wall_limit():
    assert lame_hoop_factor(0.2, 0.1) == pytest.approx(5.0 / 3.0, rel=1e-12)
    # thin wall: p r / t with r the mean radius, to O(t/r)
    d_o, d_i = 1.0, 0.99
    thin = 1.0 * (0.25 * (d_o + d_i)) / (0.5 * (d_o - d_i))
    assert hoop_stress(1.0, d_o, d_i) == pytest.approx(thin, rel=0.01)
    assert hoop_stress(5.0, 0.2, 0.0) == 0.0


def test_bore_pressure_is_the_fluid_head_above():
    p = bore_pressure([0.0, 10000.0, 20000.0, 21000.0], 20000.0, 1000.0, 9.80665, top_pressure=1e5)
    np.testing.assert_allclose(p, [1000 * 9.80665 * 20000 + 1e5, 1000 * 9.80665 * 1e4 + 1e5, 1e5, 1e5])


def test_von_mises_special_cases():
    assert von_mises(3.0, 0.0, 0.0) == pytest.approx(3.0)  # uniaxial
    assert von_mises(2.0, 2.0, 2.0) == pytest.approx(0.0)  # hydrostatic
    assert von_mises(1.0, -1.0, 0.0) == pytest.approx(math.sqrt(3.0))  # pure shear
    assert safety_factor(10.0, [2.0, -5.0])[1] == pytest.approx(2.0)


def test_reduction_sign_and_degenerate():
    assert reduction(10.0, 3.5) == pytest.approx(65.0)
    assert reduction(10.0, 12.0) < 0
    assert math.isnan(reduction(0.0, 1.0))


def test_case_builtins_match_the_generator():
    """The shipped vhatb-<case>.toml files are what write_case_scenarios makes today."""
    from tetherdyn.scenarios.loader import builtin_text

    for case in cases.case_types():
        assert builtin_text(case.name) == cases.case_scenario_text(case), case.name


# --------------------------------------------------------------------------- stopping a study
STUDY = [sys.executable, "-m", "tetherdyn.cli", "study", "vhatb", "--quick", "--workers", "2",
         "--no-progress", "--out"]
# The same command with the steady-state section skipped, so that the workers start within
# seconds (the section's numbers are only needed by the report, which these runs never reach).
STUDY_NO_STEADY = [sys.executable, "-c",
                   "import sys, tetherdyn.study.vhatb as v; from tetherdyn.cli import main; "
                   "v._steady_section = lambda quick: {}; sys.exit(main(sys.argv[1:]))",
                   *STUDY[3:]]


def _manifest_runs(out) -> dict:
    try:
        return json.loads((out / "runs" / "manifest.json").read_text())["runs"]
    except (OSError, ValueError, KeyError):
        return {}


def _start(command, out, until, timeout=600.0):
    """Start ``command`` in its own session; return (process, its descendants) once
    ``until(out, descendants)`` holds."""
    psutil = pytest.importorskip("psutil")
    proc = subprocess.Popen([*command, str(out)], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            text=True, start_new_session=True)
    parent = psutil.Process(proc.pid)
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        kids = parent.children(recursive=True)
        if until(out, kids):
            return proc, kids
        if proc.poll() is not None:
            pytest.fail(f"the study ended before it could be interrupted: {proc.communicate()[1]}")
        time.sleep(0.2)
    os.killpg(proc.pid, signal.SIGKILL)
    pytest.fail("the study did not get far enough to be interrupted")


def _stopped(proc, kids, within: float = 10.0) -> tuple[int | None, list, str]:
    """(exit code or None if still running, descendants still alive, stderr) ``within``
    seconds of a signal; whatever is left is killed, so that no test leaves processes."""
    import psutil

    try:
        code = proc.wait(timeout=within)
    except subprocess.TimeoutExpired:
        code = None
    _, alive = psutil.wait_procs(kids, timeout=5.0 if code is not None else 0.0)
    for p in [*alive, *([psutil.Process(proc.pid)] if code is None else [])]:
        p.kill()
    return code, alive, proc.communicate()[1]


@pytest.fixture(scope="module")
def interrupted_study(tmp_path_factory):
    """The quick study stopped by Ctrl-C (SIGINT to its process group, as a terminal sends it)
    once two runs have finished."""
    out = tmp_path_factory.mktemp("study")
    proc, kids = _start(STUDY, out, lambda out, kids: len(_manifest_runs(out)) >= 2)
    os.killpg(proc.pid, signal.SIGINT)
    code, alive, err = _stopped(proc, kids)
    runs = _manifest_runs(out)
    stamps = {key: (out / "runs" / f"{key}.nc").stat().st_mtime_ns for key in runs}
    return out, code, err, alive, stamps


def test_ctrl_c_stops_the_study_and_its_workers_at_once(interrupted_study):
    out, code, err, alive, stamps = interrupted_study
    assert code == 130, err
    assert not alive, f"workers still alive after Ctrl-C: {alive}"
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("tetherdyn: interrupted by SIGINT: "), err
    from tetherdyn.study import turbulence

    turbulent = len(turbulence.runs(True, ["open", "closed"], cases.QUICK_ELEMENTS))
    assert f"of {len(cases.case_types()) * 2 + 4 + turbulent} runs finished" in lines[0]
    assert len(stamps) >= 2
    assert not (out / "study.json").exists() and not (out / "report.md").exists()


def test_sigterm_stops_the_study_and_its_workers(tmp_path):
    """... in a folder that held a study of another configuration: none of it is left."""
    _fake_study(tmp_path, "an older configuration")
    proc, kids = _start(STUDY_NO_STEADY, tmp_path, lambda out, kids: len(kids) >= 2)
    proc.send_signal(signal.SIGTERM)  # to the parent only, as `kill PID` does
    code, alive, err = _stopped(proc, kids)
    assert code == 128 + signal.SIGTERM, err
    assert not alive, f"workers still alive after SIGTERM: {alive}"
    assert err.strip().splitlines()[-1].startswith("tetherdyn: interrupted by SIGTERM: "), err
    assert "Traceback" not in err
    finished = {f"{key}.nc" for key in _manifest_runs(tmp_path)}
    left = {p.name for p in tmp_path.rglob("*") if p.is_file()}
    assert left == {"manifest.json", *finished}  # no old run, study.json, report or figure


def test_workers_die_with_a_killed_study(tmp_path):
    proc, kids = _start(STUDY_NO_STEADY, tmp_path, lambda out, kids: len(kids) >= 2)
    proc.kill()  # SIGKILL: no handler runs; the workers' watchdogs see the parent go
    code, alive, _ = _stopped(proc, kids)
    assert code == -signal.SIGKILL
    assert not alive, "orphaned workers outlived the killed study"


@pytest.fixture(scope="module")
def quick_study(interrupted_study):
    """The quick study, resumed in the folder of the interrupted one."""
    from tetherdyn.study.vhatb import run_study

    out = interrupted_study[0]
    said = Said()
    study = run_study(out, quick=True, workers=2, progress=False, announce=said)
    study["_said"] = said.lines
    return out, study


class Said:
    """An announcer that keeps what the study told it."""

    def __init__(self):
        self.lines = []

    def __call__(self, text, bar=False):
        self.lines.append(("section", text, bar))

    def detail(self, text):
        self.lines.append(("step", text, False))


def test_the_study_announces_each_section_before_it_runs(quick_study):
    """No section runs unannounced (issue 16: no silence of more than 2 s): the steady part,
    the runs, the search, the input models with a step per run, the report, in that order."""
    said = quick_study[1]["_said"]
    sections = [text for kind, text, _ in said if kind == "section"]
    assert [s.split(" ")[0] for s in sections] == ["steady", sections[1].split(" ")[0], "worst-gust",
                                                   "input", "figures"]
    assert sections[1].endswith("runs: gust cases open and closed loop, cost study, turbulence")
    n_runs = int(sections[1].split(" ")[0])
    assert n_runs == len(quick_study[1]["runs"]) + len(quick_study[1]["turbulence_runs"])
    steps = [text for kind, text, _ in said if kind == "step"]
    assert len(steps) >= len(quick_study[1]["input_models"]["rows"])


def test_a_rerun_resumes_the_interrupted_study(interrupted_study, quick_study):
    out, _, _, _, stamps = interrupted_study
    for key, stamp in stamps.items():  # the finished runs were reused, not computed again
        assert (out / "runs" / f"{key}.nc").stat().st_mtime_ns == stamp, key
    recorded = _manifest_runs(out)
    done = quick_study[1]["runs"] + quick_study[1]["turbulence_runs"]
    assert set(recorded) == {r["key"] for r in done if r["status"] == "completed"}


def _fake_study(out, configuration: str) -> None:
    from tetherdyn.study.manifest import Manifest

    manifest = Manifest(out, configuration)
    (out / "runs" / "a.nc").write_bytes(b"complete run a")
    manifest.add({"key": "a", "status": "completed"})
    (out / "runs" / "b.nc").write_bytes(b"run b, finished after the manifest was written")
    for name in ("study.json", "report.md", "report.html"):
        (out / name).write_text("the old report")
    (out / "figures").mkdir()
    (out / "figures" / "f.png").write_bytes(b"png")


def test_a_rerun_of_another_configuration_starts_clean(tmp_path, capsys):
    from tetherdyn.study.manifest import Manifest

    _fake_study(tmp_path, "configuration A")
    manifest = Manifest(tmp_path, "configuration B")
    assert manifest.reusable("a") is None
    assert "another configuration" in capsys.readouterr().err
    left = sorted(str(p.relative_to(tmp_path)) for p in tmp_path.rglob("*") if p.is_file())
    assert left == ["runs/manifest.json"]  # no old run next to new ones, no stale report


def test_a_rerun_of_the_same_configuration_reuses_only_intact_runs(tmp_path, capsys):
    from tetherdyn.study.manifest import Manifest

    _fake_study(tmp_path, "configuration A")
    manifest = Manifest(tmp_path, "configuration A")
    assert manifest.reusable("a")["file"] == str(tmp_path / "runs" / "a.nc")
    assert manifest.reusable("b") is None  # not recorded as finished: computed again
    (tmp_path / "runs" / "a.nc").write_bytes(b"truncat")
    assert Manifest(tmp_path, "configuration A").reusable("a") is None
    assert capsys.readouterr().err == ""


def test_the_configuration_hash_follows_the_runs():
    from tetherdyn.study.manifest import configuration_hash

    quick = cases.study_runs(True, ["open", "closed"])
    assert configuration_hash(quick) == configuration_hash(cases.study_runs(True, ["open", "closed"]))
    assert configuration_hash(quick) != configuration_hash(cases.study_runs(False, ["open", "closed"]))
    assert configuration_hash(quick) != configuration_hash(quick[:-1])


def test_quick_study_tables_are_complete_and_finite(quick_study):
    out, study = quick_study
    s = study["steady"]
    for key in ("balloon_altitude_m", "downwind_offset_m", "blowdown_angle_base_deg", "lift_margin",
                "max_hoop_stress_Pa", "min_strength_ratio", "steady_residual"):
        assert math.isfinite(s[key]), key
    assert 19e3 < s["balloon_altitude_m"] < 21e3 and s["downwind_offset_m"] > 0
    assert s["steady_residual"] < 1e-8
    # the ship's trim thrust balances the horizontal pull of the tether on it
    np.testing.assert_allclose(s["trim_thrust_N"][:2], -np.asarray(s["base_force_N"][:2]),
                               rtol=1e-9, atol=1e-6 * s["base_tension_N"])
    assert s["trim_thrust_N"][0] < 0  # pushing upwind
    # the drag sensitivities move the balloon downwind as drag grows
    for rows in s["sensitivity"].values():
        assert rows[-1]["downwind_offset_m"] > rows[0]["downwind_offset_m"]
    assert len(study["cases"]) == len(cases.case_types())
    for row in study["cases"]:
        assert row["status"] == "completed", row
        assert row["open_altitude_deviation_m"] > 0 and row["open_stress_increase_Pa"] > 0
    for row in study["cases"]:  # the closed loop always runs (no "not available")
        if row["case"] == "vhatb-step":  # station keeping: the new wind sets the altitude
            continue  # (docs/control.md section 9); that it settles is checked below
        assert row["altitude_reduction_pct"] > 0, row  # control reduces, not increases
        assert row["stress_reduction_pct"] > 0, row
    step = [r for r in study["runs"] if r["case"] == "vhatb-step" and r["loop"] == "closed"]
    assert step and step[0]["sim_duration_s"] == cases.LONG_RUN, step
    # with integral action the ship returns to its station and the balloon holds a new,
    # lower altitude: the held step settles by the hold criterion, not by a return to zero
    assert not step[0]["cut_short"], step[0]["cut_short_reasons"]
    assert step[0]["hold_ship_level_m"] < step[0]["hold_ship_allowed_m"]
    assert step[0]["hold_altitude_level_m"] < -0.5 * step[0]["altitude_deviation_m"]
    assert study["cost_study"]
    # the turbulence section: every seed completed in each loop, finite peaks and return
    # values that grow with the return period, and a fatigue damage
    turb = study["turbulence"]
    assert set(turb["loops"]) == {"open", "closed"}
    for loop, e in turb["loops"].items():
        assert e["runs"] == 3 and e["failed"] == 0, loop
        for key in ("altitude_deviation_m", "stress_increase_Pa"):
            assert all(p > 0 and math.isfinite(p) for p in e[key]["peaks"]), (loop, key)
            assert np.all(np.diff(e[key]["levels"]) > 0), (loop, key)
        assert e["fatigue"]["mean_damage"] > 0
    medians = study["input_models"]["medians"]  # 4 input models x 2 planes
    assert [(m["input"], m["plane"]) for m in medians][:2] == [("ideal-motion", "in-plane"),
                                                               ("ideal-motion", "out-of-plane")]
    assert len(medians) == 8 and all(math.isfinite(m["altitude_reduction_pct"]) for m in medians)
    doc = json.loads((out / "study.json").read_text())
    assert doc["mode"] == "quick"
    assert doc["turbulence"]["loops"].keys() == turb["loops"].keys()
    assert all((out / "runs" / f"{r['key']}.nc").exists() for r in study["runs"]
               if r["status"] == "completed")


def test_quick_study_report_renders(quick_study):
    out, study = quick_study
    md = (out / "report.md").read_text()
    page = (out / "report.html").read_text()
    assert re.search(r"\*\*Verdict: (SAFE|NOT SAFE)\*\*", md)
    for heading in ("Contents", "Summary", "Steady state", "Sensitivity", "System modes",
                    "Frequency responses", "Disturbance cases", "Ship effort against its limits",
                    "Turbulence", "Cost-function study", "Comparison with the thesis"):
        assert heading in md and heading in page
    assert "Oscillatory modes: axial" in md  # the bounce mode is listed
    assert study["summary"][0].startswith("Verdict: ")
    images = re.findall(r"src='data:image/png;base64,([A-Za-z0-9+/=]+)'", page)
    assert len(images) == len(study["figures"])  # every figure embedded, no external file
    assert "<script src=" not in page  # plotly.js inlined: the 3-D views work offline
    assert all(base64.b64decode(i)[:8] == b"\x89PNG\r\n\x1a\n" for i in images)
    assert not re.search(r"\bnan\b", md.lower())  # missing values print as "-"
    assert "thrust-anisotropic" in md  # the thesis comparison's column per input model
    assert "To be completed" not in md  # no placeholder left: the long-run line comes from data
    assert "Long-run behaviour under a persistent wind change:** step" in md
    for name in ("stress_profile", "sensitivity", "history:vhatb-in-plane-jet",
                 "shape:vhatb-out-of-plane-jet:open"):
        assert name in study["figures"]


def test_study_command_rejects_an_unknown_study(capsys):
    from tetherdyn.cli import main

    assert main(["study", "aerostat", "--quick"]) == 2
    assert "available studies: vhatb" in capsys.readouterr().err
    assert main(["study", "vhatb", "--workers", "0"]) == 2


def test_quick_study_takes_its_worst_gust_from_the_search(quick_study):
    """The search spans the axial mode (~22 s) and the strength check governs with the larger
    of the searched and the gust-set stress increases."""
    out, study = quick_study
    w = study["worst_gust"]
    assert w["status"] == "ok", w
    assert w["durations_s"][0] < 22.0 < w["durations_s"][1]
    from tetherdyn.study.steady_section import strength_check

    st = strength_check(study)
    for loop in ("open", "closed"):
        if f"stress/{loop}" not in w["worst"]:
            continue
        gust_set = max(r[f"{loop}_stress_increase_Pa"] for r in study["cases"])
        assert st[loop]["increase_Pa"] == max(gust_set, w["worst"][f"stress/{loop}"]["value"])
    assert "Worst gust, searched" in (out / "report.md").read_text()
