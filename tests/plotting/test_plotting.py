"""Standard run figures: files are written, valid PNGs, shape-time selection."""
from __future__ import annotations

import numpy as np
import pytest

from tetherdyn.io import build_dataset, write_dataset
from tetherdyn.plotting.common import unit_scale
from tetherdyn.plotting.run import plot_run, select_time_indices

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
FILES = ["shape_xz.png", "shape_yz.png", "balloon_position.png", "tension.png",
         "max_stress.png"]


def synthetic_run(nt=21, n_el=10, height=20e3, balloon=True):
    """A tether leaning downwind and swaying cross-wind, as a results Dataset."""
    t = np.linspace(0.0, 10.0, nt)
    s = np.linspace(0.0, 1.0, n_el + 1)
    lean = 0.2 * height * (1.0 + 0.1 * np.sin(t))[:, None] * s**1.5
    sway = 0.01 * height * np.sin(0.5 * t)[:, None] * s
    z = np.broadcast_to(height * s, (nt, n_el + 1))
    position = np.stack([lean, sway, z], axis=-1)
    tension = 1e5 * (1.0 + 0.5 * np.linspace(0, 1, n_el)[None, :] + 0.05 * np.sin(t)[:, None])
    return build_dataset(
        time=t,
        position=position,
        velocity=np.gradient(position, t, axis=0) if nt > 1 else np.zeros_like(position),
        tension=tension,
        axial_stress=tension / 5e-3,
        bending_stress=np.full((nt, n_el + 1), 2e6),
        base_force=np.zeros((nt, 3)),
        wind=np.zeros((nt, n_el + 1, 3)),
        balloon_position=position[:, -1] if balloon else None,
        scenario_name="synthetic 20 km",
        scenario_toml="",
        solver_stats={},
        package_version="0.1.0",
    )


def assert_pngs(paths, outdir):
    assert [p.name for p in paths] == FILES
    for p in paths:
        assert p.parent == outdir and p.stat().st_size > 1000
        assert p.read_bytes()[:8] == PNG_SIGNATURE


def test_plot_run_from_dataset(tmp_path):
    outdir = tmp_path / "plots" / "run1"
    assert_pngs(plot_run(synthetic_run(), outdir), outdir)


def test_plot_run_from_file_short_tether_without_balloon(tmp_path):
    path = write_dataset(synthetic_run(height=2.0, balloon=False), tmp_path / "run.nc")
    assert_pngs(plot_run(path, tmp_path), tmp_path)


def test_plot_run_single_sample(tmp_path):
    assert_pngs(plot_run(synthetic_run(nt=1), tmp_path), tmp_path)


def test_times_selection_changes_the_shape_plots(tmp_path):
    ds = synthetic_run()
    default = plot_run(ds, tmp_path / "default")
    chosen = plot_run(ds, tmp_path / "chosen", times=[0.0, 5.0])
    assert chosen[0].read_bytes() != default[0].read_bytes()
    assert chosen[2].read_bytes() == default[2].read_bytes()  # time series unaffected
    with pytest.raises(ValueError, match="outside the run"):
        plot_run(ds, tmp_path / "bad", times=[11.0])


def test_select_time_indices():
    t = np.linspace(0.0, 10.0, 21)  # 0.5 s steps
    default = select_time_indices(t)
    assert len(default) == 6 and default[0] == 0 and default[-1] == 20
    assert select_time_indices(t, [7.4, 0.1, 7.3, 10.0]).tolist() == [0, 15, 20]
    assert select_time_indices(t[:3]).tolist() == [0, 1, 2]
    assert select_time_indices(t, 2.0).tolist() == [4]
    with pytest.raises(ValueError, match="outside"):
        select_time_indices(t, [-1.0])


def test_length_unit_switches_to_km_above_5_km():
    assert unit_scale(np.array([0.0, 4999.0]), "m", 5e3) == (1.0, "m")
    assert unit_scale(np.array([0.0, -5001.0, np.nan]), "m", 5e3) == (1e-3, "km")


# --------------------------------------------------------------------------- axes read right
GUSTY_SHIP_TOML = """
[[environment.gusts]]
shape = "one-minus-cosine"
axis = "x"
amplitude = 5.0
start = 2.0
duration = 3.0

[base.ship]
max_thrust = 2.0e6
max_speed = 1.5
"""


def ship_run(nt=41):
    """synthetic_run at 20 km on a ship with thrust, an in-plane gust, and 1e-12 m of
    cross-wind noise (a case whose y panel must not magnify the noise)."""
    ds = synthetic_run(nt=nt)
    t = ds["time"].values
    thrust = np.zeros((nt, 3))
    thrust[:, 0] = np.clip(-0.8e6 + 3e6 * np.sin(t), -2.0e6, 2.0e6)
    pos = ds["position"].values.copy()
    pos[:, :, 1] = 1e-12 * np.sin(7.0 * t)[:, None]
    ds["position"].values[:] = pos
    ds["thrust"] = (("time", "xyz"), thrust, {"units": "N"})
    ds.attrs["scenario_toml"] = GUSTY_SHIP_TOML
    return ds


@pytest.fixture
def figures(monkeypatch):
    """Every Figure a plotting module saves, in order (the file is still written)."""
    import tetherdyn.plotting.control as control
    import tetherdyn.plotting.linear as linear
    import tetherdyn.plotting.run as base
    import tetherdyn.plotting.ship as ship
    import tetherdyn.plotting.statistics as statistics
    import tetherdyn.plotting.study as study
    import tetherdyn.plotting.validation as validation

    saved = []
    for module in (base, control, linear, ship, statistics, study, validation):
        original = module.save_figure

        def capture(fig, path, *dpi, _original=original):
            saved.append(fig)
            return _original(fig, path, *dpi)

        monkeypatch.setattr(module, "save_figure", capture)
    return saved


def assert_axes_read_right(fig):
    """Units in every label, no offset or multiplier on any tick axis, every plotted data
    point inside the axis limits."""
    import re

    fig.canvas.draw()
    plotted = [ax for ax in fig.axes if any(line.get_transform() == ax.transData for line in ax.lines)]
    bars = [ax for ax in fig.axes if ax.patches and ax not in plotted]  # categories along x
    assert plotted or bars
    for ax in bars:
        assert re.search(r"\[.+\]", ax.get_ylabel()) and ax.yaxis.get_offset_text().get_text() == ""
    for ax in plotted:
        ylabel = ax.get_ylabel() or next((a.get_ylabel() for a in fig.axes
                                          if a.get_shared_y_axes().joined(a, ax) and a.get_ylabel()), "")
        named = any(re.search(r"[a-df-z]", t.get_text()) for t in ax.get_yticklabels())  # categories
        assert named or re.search(r"\[.+\]", ylabel), f"no unit in y label {ylabel!r}"
        xlabel = ax.get_xlabel() or next((a.get_xlabel() for a in fig.axes
                                          if a.get_shared_x_axes().joined(a, ax) and a.get_xlabel()), "")
        assert re.search(r"\[.+\]", xlabel), f"no unit in x label {xlabel!r}"
        for axis in (ax.xaxis, ax.yaxis):
            assert axis.get_offset_text().get_text() == "", axis.get_offset_text().get_text()
        (x0, x1), (y0, y1) = sorted(ax.get_xlim()), sorted(ax.get_ylim())
        for line in ax.lines:
            if line.get_transform() != ax.transData:
                continue  # axhline/axvline: drawn in axes coordinates on one side
            x, y = (np.asarray(v, float) for v in line.get_data())
            ok = np.isfinite(x) & np.isfinite(y)
            tol_x, tol_y = 1e-9 * max(abs(x0), abs(x1), 1e-300), 1e-9 * max(abs(y0), abs(y1), 1e-300)
            assert np.all((x[ok] >= x0 - tol_x) & (x[ok] <= x1 + tol_x)), (line.get_label(), x0, x1)
            assert np.all((y[ok] >= y0 - tol_y) & (y[ok] <= y1 + tol_y)), (line.get_label(), y0, y1)


def assert_coinciding_curves_visible(ax) -> int:
    """Where two curves coincide (within 1 % on at least 5 % of their points), the one drawn over
    the other is at least 1.5 pt narrower (the one under it shows either side) or a dashed line of
    another colour; returns the number of coinciding pairs."""
    lines = sorted((line for line in ax.lines if line.get_transform() == ax.transData),
                   key=lambda line: line.get_zorder())  # matplotlib's drawing order (stable sort)
    pairs = 0
    for i, under in enumerate(lines):
        for over in lines[i + 1:]:
            a, b = (np.asarray(line.get_ydata(), float) for line in (under, over))
            if a.shape != b.shape or not np.array_equal(under.get_xdata(), over.get_xdata()):
                continue
            both = np.isfinite(a) & np.isfinite(b)
            if np.sum(both & (np.abs(a - b) <= 0.01 * np.abs(a))) < 0.05 * max(np.sum(both), 1):
                continue
            pairs += 1
            narrower = under.get_linewidth() - over.get_linewidth() >= 1.5
            dashed = over.get_linestyle() not in ("-", "solid") and over.get_color() != under.get_color()
            assert narrower or dashed, f"{over.get_label()!r} hides {under.get_label()!r}"
    return pairs


def test_run_figures_read_right(tmp_path, figures):
    files = plot_run(ship_run(), tmp_path)
    assert [p.name for p in files] == FILES + ["ship.png"]
    assert len(figures) == len(files)
    for fig in figures:
        assert_axes_read_right(fig)


def test_responses_are_drawn_as_changes_in_metres_and_noise_is_not_magnified(tmp_path, figures):
    from tetherdyn.plotting.common import position_floor

    ds = ship_run()
    plot_run(ds, tmp_path)
    balloon = figures[2]
    x_ax, y_ax, z_ax = balloon.axes[:3]
    z = ds["position"].values[:, -1, 2]
    assert z_ax.get_ylabel() == "z - 20 km [m]"  # the level in the label, the change on the axis
    lo, hi = z_ax.get_ylim()
    assert lo <= 0.0 <= hi and hi - lo < 1.0  # the 20 km is not on the axis
    assert np.ptp(z - z[0]) == 0.0
    lo, hi = y_ax.get_ylim()  # 1e-12 m of noise: the axis spans the floor instead
    assert hi - lo >= position_floor(ds) * (1 - 1e-9)
    # the shape is at true scale beside its deflection in metres
    shape = figures[0].axes[0]
    assert shape.get_aspect() == 1.0 and "true scale" in shape.get_xlabel()
    assert figures[0].axes[1].get_xlabel() == "x deflection from t = 0 [m]"
    # a plane without motion says so; a coordinate that starts at 0 carries no "- 0 m"
    assert "no y deflection" in " ".join(text.get_text() for text in figures[1].axes[1].texts)
    assert not figures[0].axes[1].texts
    assert y_ax.get_ylabel() == "y [m]"


def test_gust_window_is_shaded_and_ship_limits_are_drawn(tmp_path, figures):
    from tetherdyn.plotting.common import gust_windows

    ds = ship_run()
    assert gust_windows(ds) == [(2.0, 5.0)]
    plot_run(ds, tmp_path)
    ship = figures[-1]
    thrust_ax = ship.axes[2]
    limits = sorted(round(line.get_ydata()[0], 9) for line in thrust_ax.lines
                    if line.get_transform() != thrust_ax.transData)
    assert limits == [-2.0, 2.0]  # the scenario's 2 MN, not the default 3 MN
    labels = [line.get_label() for ax in ship.axes[1:] for line in ax.lines]
    assert "speed limit +/-1.5 m/s" in labels and "thrust limit +/-2 MN" in labels
    assert "thrust at its limit" in thrust_ax.get_title()
    assert any(p.get_label() == "gust window" for p in thrust_ax.patches)


def test_animation_is_written_as_a_gif(tmp_path):
    import imageio.v3 as iio

    from tetherdyn.errors import ScenarioError

    files = plot_run(ship_run(nt=6), tmp_path, animate=True)
    assert files[-1].name == "animation.gif"
    frames = iio.imread(files[-1], index=None)
    assert frames.shape[0] == 6 and not np.all(frames[0] == frames[-1])
    with pytest.raises(ScenarioError, match="must end in .gif or .mp4"):
        plot_run(ship_run(nt=6), tmp_path / "x", animate=tmp_path / "movie.avi")
    assert not (tmp_path / "x").exists()  # refused before anything was drawn


def _profile():
    z = np.linspace(0.0, 2.0e4, 41)
    prof = {"altitude_m": z, "axial_Pa": 3e8 + 1e4 * z, "bending_Pa": 1e6 + 0 * z,
            "hoop_Pa": 9.8e3 * (2e4 - z) * 5 / 3}
    prof["longitudinal_Pa"] = prof["axial_Pa"] + prof["bending_Pa"]
    from tetherdyn.scenarios.schema.tether import WallAllowables
    from tetherdyn.study.strength import strength_ratio

    prof["strength_ratio"] = strength_ratio(prof["longitudinal_Pa"], prof["hoop_Pa"], WallAllowables())
    return prof


def test_study_figures_read_right(tmp_path, figures):
    import tetherdyn.plotting.study as P

    P.plot_stress_profile(_profile(), 3.0, tmp_path / "a.png",
                          {"axial_tension": 840e6, "hoop_tension": 560e6})
    required = [line for line in figures[-1].axes[1].lines if line.get_transform() != figures[-1].axes[1].transData]  # noqa: E501
    assert required and required[0].get_xdata()[0] == 3.0  # the ratio the verdict uses
    stress = figures[-1].axes[0]  # each tensile allowable over the required ratio
    assert sorted(line.get_xdata()[0] for line in stress.lines if line.get_transform() != stress.transData) \
        == pytest.approx([560 / 3, 840 / 3])
    rows = [{"value": v, "balloon_altitude_m": 19990.0 + 10 * v, "downwind_offset_m": 1500 + 400 * v,
             "top_tension_N": 1.16e7 + 1e4 * v, "max_longitudinal_stress_Pa": 4.92e8 + 1e6 * v,
             "min_strength_ratio": 1.5} for v in (0.15, 0.2, 0.45)]
    P.plot_sensitivity({"balloon drag coefficient": rows, "tether drag coefficient": rows},
                       tmp_path / "b.png", {"balloon drag coefficient": 0.2})
    omega = np.logspace(-3, 0, 50)
    panel = {"output": "balloon_altitude", "unit": "m", "channels": ["wind_x_full", "wind_x_jet"],
             "open": [10 / (1 + omega), 5 / (1 + omega)], "closed": [3 / (1 + omega), 5 / (1 + omega)]}
    P.plot_frequency_responses({"omega_rad_s": omega, "panels": [panel]}, tmp_path / "c.png")
    # the jet channel, untouched by the controller: its closed loop drawn visibly on its open loop
    assert assert_coinciding_curves_visible(figures[-1].axes[0]) == 1
    ds = ship_run()
    P.plot_time_histories({"closed": ds, "open": ds}, "t", tmp_path / "d.png",
                          {"ship_max_thrust_N": 2e6})
    history = figures[-1].axes  # the cross-wind axis never moves: not drawn, and said so
    # the loops' curves coincide here: the closed loop drawn visibly over the wide open loop,
    # whatever order the runs come in, and the legend starts with the open loop
    assert all(assert_coinciding_curves_visible(ax) == 1 for ax in history)
    assert history[0].get_legend().get_texts()[0].get_text().startswith("open loop")
    assert not any(line.get_label().endswith(", y") for ax in history for line in ax.lines)
    assert history[2].get_title().startswith("y: no ship motion")
    P.plot_shapes(ds, "s", tmp_path / "e.png")
    P.plot_reductions([{"label": "a", "altitude_reduction_pct": 50.0, "stress_reduction_pct": 40.0}],
                      {"in-plane": 65.0}, tmp_path / "f.png")
    assert len(figures) == 6
    for fig in figures:
        assert_axes_read_right(fig)
    # the sensitivity shows changes from the nominal point, which lies on zero
    sens = figures[1].axes[0]
    x, y = sens.lines[0].get_data()
    assert y[list(x).index(0.2)] == 0.0


def test_decay_envelope_is_drawn_at_full_size(tmp_path, figures):
    """The envelope through the crests: at each crest used it equals the crest's distance
    from the mean (the old figure drew half of it)."""
    from tetherdyn.analysis.damping import analyse_decay
    from tetherdyn.plotting.validation import decay_envelope, plot_decay_record

    t = np.linspace(0.0, 20.0, 4001)
    x = 0.1 + 2e-3 * np.exp(-0.05 * 2 * np.pi * t) * np.cos(2 * np.pi * t)
    decay = analyse_decay(t, x)
    mid, amp = decay_envelope(decay.extremum_times, decay)
    assert mid == pytest.approx(0.1, abs=1e-9)
    np.testing.assert_allclose(amp, np.abs(decay.extremum_values - 0.1), rtol=1e-6)
    plot_decay_record(t, x, decay, tmp_path / "decay.png", "decay")
    assert_axes_read_right(figures[-1])
    assert figures[-1].axes[0].get_ylabel() == "displacement [record's unit]"  # any unit, not m


def test_steady_and_mode_figures_read_right(tmp_path, figures):
    from scenario_factory import tethered_balloon
    from tetherdyn.analysis.steady_report import steady_state
    from tetherdyn.plotting.linear import plot_modes, plot_steady
    from tetherdyn.solvers.modes import modes

    sc = tethered_balloon(environment={"wind": {"profile": "uniform", "speed": 3.0}},
                          tether={"elements": 6, "drag_coefficient": 1.2})
    plot_steady(steady_state(sc), tmp_path)
    plot_modes(modes(sc, 4), tmp_path)
    assert len(figures) == 3
    for fig in figures:
        assert_axes_read_right(fig)
    assert all(ax.get_aspect() == 1.0 for ax in figures[0].axes)  # shapes at true scale
    assert "period" in figures[2].axes[0].get_title()  # periods, not only Hz


def test_plot_command_animates_and_refuses_a_bad_suffix(tmp_path, capsys):
    from tetherdyn.cli import main

    run = write_dataset(ship_run(nt=5), tmp_path / "run.nc")
    assert main(["plot", str(run), "--out", str(tmp_path / "p"), "--animate"]) == 0
    assert (tmp_path / "p" / "animation.gif").stat().st_size > 1000
    assert (tmp_path / "p" / "ship.png").exists()
    assert main(["plot", str(run), "--out", str(tmp_path / "q"), "--animate", "a.avi"]) == 2
    assert "must end in .gif or .mp4" in capsys.readouterr().err


def test_statistics_figures_read_right(tmp_path, figures):
    """Distributions and return values, exceedance and the rainflow spectrum: units in the
    labels, no offsets, every point inside the axes; the PNGs are written."""
    import tetherdyn.plotting.statistics as ps
    from tetherdyn.analysis.statistics import fatigue_damage, fit_extremes
    from tetherdyn.scenarios.schema.tether import FatigueCurve

    rng = np.random.default_rng(1)
    samples = {"open": 20e6 + 3e6 * rng.gumbel(size=20), "closed": 12e6 + 2e6 * rng.gumbel(size=20)}
    fits = {k: fit_extremes(v, distribution="gumbel", bootstrap=20) for k, v in samples.items()}
    t = np.linspace(0, 600, 601)
    stress = {k: 5e8 + 1e7 * np.sin(t / 7) * (1 + rng.normal(0, 0.3, t.size)) for k in samples}
    fatigue = {k: fatigue_damage(v, 600.0) for k, v in stress.items()}
    paths = [ps.plot_extremes(samples, fits, "stress increase", "MPa", 1e-6, tmp_path / "e.png"),
             ps.plot_exceedance(samples, fits, 20e6, "stress increase", "MPa", 1e-6,
                                tmp_path / "x.png"),
             ps.plot_fatigue(fatigue, FatigueCurve(), tmp_path / "f.png")]
    for p in paths:
        assert p.stat().st_size > 1000 and p.read_bytes()[:8] == PNG_SIGNATURE
    assert len(figures) == 3
    for fig in figures:
        assert_axes_read_right(fig)
    legend = [t.get_text() for t in figures[0].axes[0].get_legend().get_texts()]
    assert "open loop Gumbel fit" in legend  # the distribution by its name, not its key
    # a bootstrap band that runs away (upper bound 1e20 times the level) does not set the axis:
    # the peaks and the fitted levels do
    import dataclasses

    wild = {k: dataclasses.replace(f, upper=f.upper * 1e20) for k, f in fits.items()}
    ps.plot_extremes(samples, wild, "stress increase", "MPa", 1e-6, tmp_path / "w.png")
    top = max(float(np.max(v)) for v in samples.values()) * 1e-6
    assert figures[-1].axes[1].get_ylim()[1] < 3 * top


def test_mode_figure_draws_the_listed_modes_each_scaled_to_one(tmp_path, figures, capsys):
    """`modes --count K --plot` draws the modes its table lists (not every mode searched), in
    the table's order, each drawn component with a largest |value| of 1."""
    import json

    from scenario_factory import tethered_balloon
    from tetherdyn.cli import main
    from tetherdyn.plotting.linear import plot_modes
    from tetherdyn.solvers.modes import modes

    sc = tethered_balloon(environment={"wind": {"profile": "uniform", "speed": 3.0}},
                          tether={"elements": 6, "drag_coefficient": 1.2})
    ms = modes(sc, 12)
    plot_modes(ms, tmp_path, [3, 1])
    shown = [ax for ax in figures[-1].axes if ax.get_visible()]
    assert [ax.get_title().split(":")[0] for ax in shown] == ["3", "1"]
    for ax in shown:
        assert np.max(np.abs(ax.lines[-1].get_xdata())) == pytest.approx(1.0)
    with pytest.raises(ValueError, match="mode number"):
        plot_modes(ms, tmp_path, [len(ms.labels) + 1])
    assert main(["modes", "lab-balloon", "--count", "2", "--wind", "design", "--json",
                 "--plot", str(tmp_path / "cli")]) == 0
    table = json.loads(capsys.readouterr().out)["design wind"]
    listed = [row["mode"] for rows in table["oscillatory"].values() for row in rows]
    listed += [row["mode"] for row in table["real"]]
    drawn = [ax for ax in figures[-1].axes if ax.get_visible()]
    assert [int(ax.get_title().split(":")[0]) for ax in drawn] == listed
    # a damping ratio for each oscillation, none for a real pole (its ratio is 1 by definition)
    assert main(["modes", "vhatb-ship", "--set", "tether.elements=6", "--count", "1", "--wind", "design",
                 "--json", "--plot", str(tmp_path / "vhatb")]) == 0
    table = json.loads(capsys.readouterr().out)["design wind"]
    drawn = [ax for ax in figures[-1].axes if ax.get_visible()]
    real = {row["mode"] for row in table["real"]}
    assert real and all(("zeta" in ax.get_title()) != (int(ax.get_title().split(":")[0]) in real)
                        for ax in drawn)


def test_validation_figures_read_right(tmp_path, figures):
    """Every fast validation case's figure and a linear-vs-nonlinear one: units in the labels
    ([-] for a ratio), no offsets, every point inside the axes, every legend inside its axes;
    the response difference in % of its peak, against its
    tolerance band."""
    from tetherdyn.plotting.validation import plot_responses
    from tetherdyn.validation import CaseResult, Check, cases, run_cases

    results = run_cases([name for name, case in cases().items() if case.fast], plots_dir=tmp_path)
    t = np.linspace(0.0, 40.0, 401)
    bump = np.exp(-((t - 9.0) / 3.0) ** 2)
    responses = CaseResult("linear-vs-nonlinear", "small gust",
                           [Check("max |linear - nonlinear| / peak, balloon_x", 0.0, 1e-4, 3e-3,
                                  relative=False)],
                           data={"time": t, "outputs": ["balloon_x"], "nonlinear": (0.04 * bump)[:, None],
                                 "linear": (0.04 * bump * (1 + 1e-4 * t / 40))[:, None]})
    plot_responses(responses, tmp_path / "responses.png")
    assert len(figures) == sum(1 for r in results if r.plots) + 1
    for fig in figures:
        assert_axes_read_right(fig)
        fig.canvas.draw()
        renderer = fig.canvas.get_renderer()
        for ax in fig.axes:
            legend = ax.get_legend()
            if legend is not None:
                box, frame = legend.get_window_extent(renderer), ax.get_window_extent(renderer)
                assert frame.x0 - 1 <= box.x0 and box.x1 <= frame.x1 + 1, ax.get_title()
    diff = figures[-1].axes[1]
    assert diff.get_ylabel() == "difference / peak [%]"
    assert "balloon x" in figures[-1].axes[0].get_ylabel()
    bands = sorted(line.get_ydata()[0] for line in diff.lines if line.get_transform() != diff.transData)
    assert bands == pytest.approx([-0.3, 0.3])


def test_control_figures_read_right(tmp_path, figures):
    """`control --plots`: units, no offsets, points inside the axes; a frequency response
    never spans more than DYNAMIC_RANGE below its panel's peak (the cross-wind lean's 1e-18
    round-off was drawn)."""
    from tetherdyn.control.design import design_for_scenario
    from tetherdyn.plotting.common import DYNAMIC_RANGE
    from tetherdyn.plotting.control import plot_frequency_responses, plot_poles, plot_tradeoff
    from tetherdyn.scenarios.loader import load_scenario

    lm, design = design_for_scenario(load_scenario("vhatb-ship", {"tether.elements": 10}))
    plot_frequency_responses(lm, design, tmp_path)
    plot_poles(design, tmp_path)
    rows = [{"weight": "q", "value": v, "in-plane_thrust_change_N": 1e6 * v,
             "out-of-plane_thrust_change_N": 2e6 * v, "in-plane_altitude_reduction_pct": 30 * v,
             "in-plane_stress_reduction_pct": 20 * v, "out-of-plane_lean_reduction_pct": 40 * v}
            for v in (0.5, 1.0, 1.5)]
    plot_tradeoff(rows, tmp_path, 3e6)
    assert len(figures) == 3
    for fig in figures:
        assert_axes_read_right(fig)
    # the lean's closed loop coincides with its open loop at short periods (out of the LQR's band)
    assert sum(assert_coinciding_curves_visible(ax) for ax in figures[0].axes) > 0
    for ax in figures[0].axes:
        magnitudes = np.concatenate([line.get_ydata() for line in ax.lines])
        shown = magnitudes[np.isfinite(magnitudes)]
        assert shown.min() >= DYNAMIC_RANGE * shown.max() * (1 - 1e-12)
        assert "_" not in ax.get_ylabel()
