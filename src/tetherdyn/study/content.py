"""What the VHATB study report says: summary and verdict, tables, figures (rendered by :mod:`.report`).

Every number in the prose comes from the data it describes: the scenario (:func:`scenario_facts`),
the steady state and the runs' records. Nothing about the system is written here as a literal.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from tetherdyn.analysis import metrics as M
from tetherdyn.io.results import read_dataset
from tetherdyn.plotting import statistics as PS
from tetherdyn.plotting import study as P
from tetherdyn.plotting import view3d as view
from tetherdyn.scenarios.schema import FatigueCurve, WallAllowables
from tetherdyn.study.cases import AXES
from tetherdyn.study.report import fmt, write_report
from tetherdyn.study.strength import governing
from tetherdyn.study.turbulence import PEAKS, RETURN_PERIODS

MPA = 1e-6
MN = 1e-6
THESIS = {"in-plane": 65.0, "out-of-plane": 90.0}  # %, the thesis's practical controllers


def _pct(value) -> str:
    return "-" if value is None or not math.isfinite(value) else f"{value:.0f} %"


# --------------------------------------------------------------------------- facts
def scenario_facts(sc, wind_field=None) -> dict:
    """The scenario's values that the report's prose quotes (SI units)."""
    t, b = sc.tether, sc.balloon
    facts = {"tether_length_m": t.length, "elements": t.elements,
             "outer_diameter_m": t.outer_diameter, "inner_diameter_m": t.inner_diameter,
             "wall_density_kg_m3": t.wall_density, "fluid_density_kg_m3": t.fluid_density,
             "youngs_modulus_Pa": t.youngs_modulus,
             "tether_drag_coefficient": t.drag_coefficient}
    if b is not None:
        facts.update(balloon_diameter_m=b.diameter, balloon_gas=b.gas.value,
                     balloon_drag_coefficient=b.drag_coefficient)
    ship = sc.base.ship
    if ship is not None:
        facts.update(ship_mass_kg=ship.mass, ship_added_mass_kg=ship.added_mass,
                     ship_max_thrust_N=ship.max_thrust, ship_max_speed_m_s=ship.max_speed,
                     ship_max_acceleration_m_s2=ship.max_acceleration)
    if sc.control is not None:
        w = sc.control.weights
        facts.update(weight_altitude_m=w.altitude, weight_stress_Pa=w.stress,
                     weight_ship_displacement_m=w.ship_displacement,
                     weight_ship_speed_m_s=w.ship_speed, weight_lean_m=w.lean,
                     weight_effort=w.effort, control_interval_s=sc.control.interval)
    if wind_field is not None:
        z = np.linspace(0.0, 25e3, 501)
        speed = np.linalg.norm(wind_field.steady(z), axis=1)
        k = int(np.argmax(speed))
        facts.update(wind_peak_m_s=float(speed[k]), wind_peak_altitude_m=float(z[k]))
    return facts


def system_sentence(f: dict) -> str:
    """One sentence naming the system from its facts."""
    parts = [f"a {f['balloon_diameter_m']:.0f} m {f['balloon_gas']} sphere"
             if "balloon_diameter_m" in f else "",
             f"a {1e3 * f['outer_diameter_m']:.0f}/{1e3 * f['inner_diameter_m']:.0f} mm pipe-tether "
             f"{f['tether_length_m']:.0f} m long (unstretched) filled with fluid of "
             f"{f['fluid_density_kg_m3']:.0f} kg/m3"]
    if "ship_mass_kg" in f:
        parts.append(f"a ship of {f['ship_mass_kg'] / 1e3:,.0f} t plus "
                     f"{f['ship_added_mass_kg'] / 1e3:,.0f} t of added mass with "
                     f"{f['ship_max_thrust_N'] * MN:.3g} MN of thrust per axis")
    if "wind_peak_m_s" in f:
        parts.append(f"a design wind peaking at {f['wind_peak_m_s']:.0f} m/s at "
                     f"{f['wind_peak_altitude_m'] / 1e3:.1f} km")
    return ", ".join(p for p in parts if p)


def band_sentence(bands: dict) -> str:
    """The linear model's wind bands in words: {name: [lower, upper] m (None: unbounded)}."""
    def span(lo, hi):
        if lo is None and hi is None:
            return "every altitude"
        if hi is None:
            return f"above {lo / 1e3:.1f} km"
        return f"{lo / 1e3:.1f}-{hi / 1e3:.1f} km"

    names = dict.fromkeys(n.rsplit("_", 1)[-1] for n in bands)
    return "; ".join(f"{n}: {span(*bands[next(k for k in bands if k.endswith('_' + n))])}"
                     for n in names)


def weights_sentence(f: dict) -> str:
    """The nominal LQR weights (Bryson allowances) in words."""
    if "weight_altitude_m" not in f:
        return "the scenario has no [control] table"
    return (f"{f['weight_altitude_m']:g} m of altitude, {f['weight_stress_Pa'] * MPA:g} MPa of stress, "
            f"{f['weight_lean_m']:g} m of lean, {f['weight_ship_displacement_m']:g} m of ship "
            f"motion and {f['weight_ship_speed_m_s']:g} m/s of ship speed, effort factor "
            f"{f['weight_effort']:g}")


# --------------------------------------------------------------------------- verdict
def _duration(row: dict) -> str:
    """A case's disturbance duration in words: a gust's length, or the step's rise time."""
    return f"{row['gust_duration_s']:g} s {'rise' if row.get('shape') == 'step' else 'gust'}"


def _completed(rows):
    return [r for r in rows if r["status"] == "completed"]


def strength_check(study: dict) -> dict:
    """Steady and worst-gust Tsai-Hill strength ratios (:mod:`.strength`), open and closed loop."""
    s = study["steady"]
    allow = WallAllowables(**s["allowables"])
    prof = s["profile"]
    out = {"required": allow.required_strength_ratio, "steady": s["min_strength_ratio"]}
    for loop in ("open", "closed"):
        rows = [r for r in study["cases"] if math.isfinite(r.get(f"{loop}_stress_increase_Pa", math.nan))]
        if not rows:
            continue
        worst = max(rows + _searched(study, loop), key=lambda r: r[f"{loop}_stress_increase_Pa"])
        g = governing(prof["longitudinal_Pa"], prof["hoop_Pa"], allow,
                      worst[f"{loop}_stress_increase_Pa"])
        out[loop] = {**g, "case": worst["title"], "gust_duration_s": worst["gust_duration_s"],
                     "shape": worst.get("shape"),
                     "increase_Pa": worst[f"{loop}_stress_increase_Pa"],
                     "altitude_m": float(prof["altitude_m"][g["index"]])}
    return out


def _searched(study: dict, loop: str) -> list[dict]:
    """The worst-gust search's stress case of ``loop`` as a case-table row (none if not run)."""
    w = study.get("worst_gust", {}).get("worst", {}).get(f"stress/{loop}")
    if w is None:
        return []
    title = f"searched: {AXES[w['axis']]} 1-cos gust, {w['profile']}"
    return [{"title": title, "gust_duration_s": w["gust_duration_s"],
             f"{loop}_stress_increase_Pa": w["value"]}]


def _worst_gust_blocks(study: dict) -> list:
    """The search's worst gusts (tetherdyn.study.worst_gust) against the mode periods."""
    w = study.get("worst_gust", {})
    b = [("h", 2, "Worst gust, searched")]
    if w.get("status") != "ok":
        return b + [("p", f"Not available: {w.get('status', 'not run')}.")]
    lo, hi = w["durations_s"]
    b.append(("p", f"1-cos gusts of {lo:.3g}-{hi:.3g} s (half the shortest to twice the longest relevant "
                   f"mode period) over the case bands, both axes and loops: a coarse sweep refined by a "
                   f"bounded optimiser, {w['evaluations']} runs (`{w['folder']}`). The governing strength "
                   "check above takes the larger of this and the gust set."))
    rows = [[k, e["value"] * (MPA if e["objective"] == "stress_increase_Pa" else 1.0), e["gust_duration_s"],
             e["profile"], e["axis"], (e["placement"].get("nearest_mode") or {}).get("period_s", math.nan),
             e["placement"].get("duration_over_period", math.nan)] for k, e in w["worst"].items()]
    return b + [("table", ["objective/loop", "worst [MPa or m]", "gust [s]", "profile", "axis",
                           "nearest mode period [s]", "T / period"], rows)]


def effort_rows(study: dict) -> list[dict]:
    """The ship's effort in every run of the gust cases, open and nominal closed loop (sorted
    by case, gust duration, open first)."""
    rows = [r for r in study["runs"] if r["loop"] in ("open", "closed") and r["status"] == "completed"]
    return sorted(rows, key=lambda r: (r["case"], r["gust_duration_s"], r["loop"] != "open"))


def _checks(study: dict) -> list[tuple[bool, str]]:
    s = study["steady"]
    f = s["facts"]
    st = strength_check(study)
    req = st["required"]
    checks = [(s["lift_margin"] > 1.0, f"lift margin {s['lift_margin']:.2f} > 1 (net lift / tether weight)"),
              (s["min_tension_N"] > 0.0, "tether in tension everywhere in the steady state"),
              (st["steady"] >= req, f"steady strength ratio {st['steady']:.2f} >= {req:g} "
                                    f"(Tsai-Hill, creep-rupture allowance) at "
                                    f"{s['min_strength_ratio_altitude_m'] / 1e3:.1f} km")]
    for loop in ("open", "closed"):
        if loop in st:
            g = st[loop]
            checks.append((g["strength_ratio"] >= req,
                           f"{loop}-loop worst gust ({g['case']}, {_duration(g)}, "
                           f"+{g['increase_Pa'] * MPA:.2f} MPa): strength ratio "
                           f"{g['strength_ratio']:.2f} >= {req:g}"))
    rows = study["cases"]
    checks.append((len(_completed(rows)) == len(rows),
                   f"{len(_completed(rows))} of {len(rows)} open-loop cases completed"))
    closed = [r for r in effort_rows(study) if r["loop"] == "closed"]
    if closed and "ship_max_thrust_N" in f:
        sat = [r for r in closed if r.get("ship_saturated_fraction", 0.0) > 0.0]
        checks.append((not sat, f"thrust within the {f['ship_max_thrust_N'] * MN:.3g} MN limit: "
                                f"saturated in {len(sat)} of {len(closed)} closed-loop runs"
                                + (f" (up to {100 * max(r['ship_saturated_fraction'] for r in sat):.0f} % "
                                   "of the samples)" if sat else "")))
        for key, limit, unit, what in (("ship_speed_axis_m_s", "ship_max_speed_m_s", "m/s", "speed"),
                                       ("ship_acceleration_axis_m_s2", "ship_max_acceleration_m_s2",
                                        "m/s2", "acceleration")):
            peak = max(r.get(key, 0.0) for r in closed)
            checks.append((peak <= f[limit], f"peak ship {what} {peak:.3g} {unit} <= "
                                             f"{f[limit]:g} {unit} ({100 * peak / f[limit]:.0f} %)"))
        if "weight_ship_displacement_m" in f:
            peak = max(r.get("ship_displacement_m", 0.0) for r in closed)
            allowance = f["weight_ship_displacement_m"]
            checks.append((peak <= allowance, f"peak ship displacement {peak:.0f} m <= the "
                                              f"{allowance:g} m allowance of the design"))
    short = [r for r in study["runs"] if r.get("cut_short") and r["loop"] in ("open", "closed")]
    checks.append((not short, "every run settled before its end" if not short else
                   f"{len(short)} run(s) only look safe because they were cut short: "
                   + "; ".join(f"{r['key']} ({', '.join(r['cut_short_reasons'])})" for r in short[:4])
                   + (" ..." if len(short) > 4 else "")))
    return checks


def verdict(study: dict) -> tuple[bool, list[tuple[bool, str]]]:
    """(safe, checks): every check passes; each check is (passed, text)."""
    checks = _checks(study)
    return all(c for c, _ in checks), checks


def summary_lines(study: dict) -> list[str]:
    """The verdict and the governing numbers in plain text (terminal and report summary)."""
    safe, checks = verdict(study)
    st = strength_check(study)
    lines = [f"Verdict: {'SAFE' if safe else 'NOT SAFE'} "
             f"({sum(not c for c, _ in checks)} of {len(checks)} checks fail)"]
    lines += [f"  {'ok  ' if c else 'FAIL'} {text}" for c, text in checks]
    g = st.get("open")
    if g:
        lines.append(f"Governing case (strength): {g['case']}, {_duration(g)}, "
                     f"strength ratio {g['strength_ratio']:.2f} against {st['required']:g} "
                     f"required, at {g['altitude_m'] / 1e3:.1f} km")
    ok = _completed(study["cases"])
    if ok:
        a = max(ok, key=lambda r: r["open_altitude_deviation_m"])
        lines.append(f"Largest altitude deviation (open loop): {a['open_altitude_deviation_m']:.1f} m "
                     f"in {a['title']}, {_duration(a)}")
    closed = [r for r in effort_rows(study) if r["loop"] == "closed" and "ship_thrust_fraction" in r]
    if closed:
        h = max(closed, key=lambda r: r["ship_thrust_fraction"])
        lines.append(f"Hardest case for the ship: {h['key']}, thrust {100 * h['ship_thrust_fraction']:.0f} % "
                     f"of the limit, speed {100 * h['ship_speed_fraction']:.0f} %")
    return lines


# --------------------------------------------------------------------------- tables
def _case_rows(rows: list[dict]) -> list[list]:
    return [[r["title"], r["gust_duration_s"], r["status"], r["open_altitude_deviation_m"],
             r["open_stress_increase_Pa"] * MPA, r["closed_altitude_deviation_m"],
             r["closed_stress_increase_Pa"] * MPA, r["altitude_reduction_pct"],
             r["stress_reduction_pct"]] for r in rows]


def _effort_table(study: dict) -> list[list]:
    f = study["steady"]["facts"]
    rows = []
    for r in effort_rows(study):
        pct = lambda k: 100 * r[k] if k in r else math.nan  # noqa: E731
        rows.append([r["case"][6:], r["gust_duration_s"], r["loop"],
                     r.get("ship_thrust_axis_N", math.nan) * MN, pct("ship_thrust_fraction"),
                     pct("ship_saturated_fraction"), r.get("ship_speed_axis_m_s", math.nan),
                     pct("ship_speed_fraction"), r.get("ship_acceleration_axis_m_s2", math.nan),
                     pct("ship_acceleration_fraction"), r.get("ship_displacement_m", math.nan),
                     r.get("ship_end_speed_m_s", math.nan),
                     "CUT SHORT: " + "; ".join(r["cut_short_reasons"]) if r.get("cut_short") else "settled"])
    head = ["case", "gust [s]", "loop", "peak thrust/axis [MN]",
            f"of {f.get('ship_max_thrust_N', math.nan) * MN:.3g} MN [%]", "saturated samples [%]",
            "peak speed/axis [m/s]", f"of {f.get('ship_max_speed_m_s', math.nan):g} m/s [%]",
            "peak acc./axis [m/s2]", f"of {f.get('ship_max_acceleration_m_s2', math.nan):g} m/s2 [%]",
            "peak displacement [m]", "speed at the end [m/s]", "end of run"]
    return head, rows


def _mode_blocks(m: dict) -> list:
    if m.get("status") != "ok":
        return [("p", f"Modes: {m.get('status')}.")]
    b = [("p", "Natural modes of the linear model about the steady state in the design wind "
               "(tetherdyn.solvers.modes), classified by where the eigenvector's mass-weighted motion goes: "
               "along the tether (axial), across it in the x-z plane (in-plane) or along y "
               "(out-of-plane). Damping ratios smaller than round-off are shown as '-'."
               + (f" Not listed: {m['rigid']} rigid ship-drift mode(s) (nothing holds the "
                  "free-floating ship but its thrust)." if m["rigid"] else ""))]
    for kind, rows in m["oscillatory"].items():
        if rows:
            b += [("h", 3, f"Oscillatory modes: {kind}"),
                  ("table", ["mode", "damped period [s]", "undamped period [s]", "damping ratio",
                             "share in-plane / out-of-plane / axial"],
                   [[r["mode"], r["damped_period_s"], r["period_s"], r["damping_ratio"],
                     " / ".join(f"{v:.2f}" for v in r["shares"].values())] for r in rows])]
    if m["real"]:
        b += [("h", 3, "Overdamped (real) poles"),
              ("p", "Real eigenvalues have no period: a time constant -1/Re(lambda)."),
              ("table", ["mode", "kind", "time constant [s]"],
               [[r["mode"], r["kind"], r["time_constant_s"]] for r in m["real"]])]
    periods = [r["damped_period_s"] for rows in m["oscillatory"].values() for r in rows]
    if periods:
        b.append(("p", f"The listed oscillatory periods span {min(periods):.3g}-{max(periods):.3g} s."))
    return b


# --------------------------------------------------------------------------- figures
def _figures(study: dict, outdir: Path) -> dict:

    figdir = outdir / "figures"
    s = study["steady"]
    st = strength_check(study)
    figs = {"stress_profile": P.plot_stress_profile(s["profile"], st["required"],
                                                    figdir / "steady_stress.png"),
            "sensitivity": P.plot_sensitivity(
                s["sensitivity"], figdir / "sensitivity.png",
                {"balloon drag coefficient": s["facts"].get("balloon_drag_coefficient"),
                 "tether drag coefficient": s["facts"].get("tether_drag_coefficient")})}
    fr = s.get("frequency_response", {})
    if fr.get("status") == "ok":
        figs["bode"] = P.plot_frequency_responses(fr, figdir / "frequency_response.png")
    by_case: dict = {}
    step = {r["case"] for r in study["runs"] if r.get("shape") == "step"}
    for r in study["runs"]:
        if r.get("file") and Path(r["file"]).exists() and r["loop"] in ("open", "closed"):
            runs = by_case.setdefault(r["case"], {}).setdefault((r["gust_duration_s"], r["title"]), {})
            runs[r["loop"]] = r["file"]
    views = {}
    for case, items in by_case.items():
        T, title = min(items)  # the shortest gust: the one nearest the system's periods
        dsets = {loop: read_dataset(f) for loop, f in items[(T, title)].items()}
        limits = {k: s["facts"].get(k) for k in ("ship_max_thrust_N", "ship_max_speed_m_s")}
        figs[f"history:{case}"] = P.plot_time_histories(
            dsets, f"{title}, {'rise time' if case in step else 'gust duration'} {T:g} s",
            figdir / f"history_{case}.png", limits)
        if case.endswith("-jet") or case == "vhatb-step":
            for loop, ds in dsets.items():
                figs[f"shape:{case}:{loop}"] = P.plot_shapes(
                    ds, f"tether shapes, {title}, {loop} loop", figdir / f"shape_{case}_{loop}.png")
            views[case] = items[(T, title)].get("closed") or items[(T, title)]["open"]
    red = [dict(r, label=f"{r['case'][6:]} {r['gust_duration_s']:g}s") for r in study["cases"]
           if math.isfinite(r["altitude_reduction_pct"])]
    if red:
        figs["reductions"] = P.plot_reductions(red, THESIS, figdir / "reductions.png")
    study["views"] = views
    return {k: str(v) for k, v in figs.items()}


# --------------------------------------------------------------------------- report
def _long_run(study: dict) -> str:
    """The closed-loop step case (a persistent wind change, run for cases.LONG_RUN s): whether
    it holds a new constant (tetherdyn.analysis.metrics.holding), with the measures against
    their allowed sizes, from its own record."""
    step = [r for r in study["runs"] if r.get("shape") == "step" and r["loop"] == "closed"
            and r["status"] == "completed"]
    if not step:
        return "no closed-loop run of the step case completed."
    r = step[0]
    g = lambda k: r.get(k, math.nan)  # noqa: E731

    def held(name: str) -> str:
        return (f"drift {g(f'hold_{name}_drift_m'):.2g} m, oscillation {g(f'hold_{name}_oscillation_m'):.2g} m, "
                f"each allowed {g(f'hold_{name}_allowed_m'):.2g} m = {100 * M.HOLD_FRACTION:g} % of its "
                f"{g(f'hold_{name}_peak_m'):.3g} m peak")

    z = g("hold_altitude_level_m")
    thrust = (f"; the thrust stays at most {100 * r['hold_thrust_fraction']:.0f} % of its limit "
              "(allowed: below 100 %)" if "hold_thrust_fraction" in r else "")
    state = ("NOT settled (" + "; ".join(r["cut_short_reasons"]) + "): " if r.get("cut_short")
             else "settled at a new constant: ")
    return (f"{r['title']} ({r['case']}), closed loop with the scenario's integral action, run for "
            f"{r['sim_duration_s']:.0f} s: {state}over the last {g('hold_window_s') / 60:.0f} min the "
            f"ship holds a station {g('hold_ship_level_m'):.3g} m from the start ({held('ship')}) and "
            f"the balloon an altitude {abs(z):.3g} m {'below' if z < 0 else 'above'} the start "
            f"({held('altitude')}){thrust}.")


def _summary_blocks(study: dict) -> list:
    safe, checks = verdict(study)
    lines = summary_lines(study)
    text = [f"**Verdict: {'SAFE' if safe else 'NOT SAFE'}** under the design wind and the gust set "
            f"({sum(not c for c, _ in checks)} of {len(checks)} checks fail)."]
    text += [("OK: " if c else "**FAILS:** ") + t for c, t in checks]
    text += lines[len(checks) + 1:]
    text.append("**Long-run behaviour under a persistent wind change:** " + _long_run(study))
    return [("verdict", "\n".join(text))]


def _steady_blocks(study: dict, figs: dict) -> list:
    s = study["steady"]
    a = s["allowables"]
    st = strength_check(study)
    b = [("h", 2, "Steady state under the design wind"),
         ("table", ["quantity", "value"], [
             ["balloon altitude [km]", f"{s['balloon_altitude_m'] / 1e3:.3f}"],
             ["downwind offset [km]", s["downwind_offset_m"] / 1e3],
             ["still-air balloon altitude [km]", f"{s['still_air_altitude_m'] / 1e3:.3f}"],
             ["blow-down angle of the base-balloon chord [deg]", s["blowdown_angle_chord_deg"]],
             ["blow-down angle at the balloon [deg]", s["blowdown_angle_top_deg"]],
             ["blow-down angle at the base [deg]", s["blowdown_angle_base_deg"]],
             ["top / base tension [MN]", f"{s['top_tension_N'] * MN:.3g} / {s['base_tension_N'] * MN:.3g}"],
             ["max axial / bending stress [MPa]", f"{s['max_axial_stress_Pa'] * MPA:.4g} / "
               f"{s['max_bending_stress_Pa'] * MPA:.3g}"],
             ["max longitudinal stress (axial + bending) [MPa]", s["max_longitudinal_stress_Pa"] * MPA],
             ["max hoop stress (Lame, bore, base) [MPa]", s["max_hoop_stress_Pa"] * MPA],
             ["minimum strength ratio (Tsai-Hill) [-]", s["min_strength_ratio"]],
             ["required strength ratio (creep rupture) [-]", st["required"]],
             ["lift margin: net lift / tether weight [-]", s["lift_margin"]],
             ["tether force on the ship (x, y, z) [MN]",
              ", ".join(f"{v * MN:.3g}" for v in s["base_force_N"])],
             ["base force elevation above horizontal [deg]", s["base_force_elevation_deg"]],
             ["ship trim thrust x [MN]", s["trim_thrust_N"][0] * MN]]),
         ("h", 3, "Strength of the composite wall"),
         ("p", "The wall is a filament-wound composite: it has separate allowables along the pipe "
               "(axial) and around it (hoop), much lower in compression than in tension. The check "
               "is the Tsai-Hill interaction criterion (R. M. Jones, Mechanics of Composite "
               "Materials, sec. 2.9.4) on the longitudinal stress (axial + bending) and the Lame "
               "hoop stress at the bore. The one safety factor of this report is the **strength "
               "ratio** R: the factor on every wall stress that brings the wall to the failure "
               "envelope (R = allowable / stress under a single stress). The creep-rupture allowance "
               f"is the required ratio R >= {st['required']:g}: the sustained stress of the wall "
               f"must stay below 1/{st['required']:g} of its short-term strength (for aramid, 3 is "
               "the stress ratio of the composite gas-cylinder standards, ISO/TR 13086-1). The radial stress "
               "(-p at the bore) is outside this plane-stress criterion. Allowables from "
               f"{s['allowables_source']}; their sources are in its docstring."),
         ("table", ["allowable", "tension [MPa]", "compression [MPa]"],
          [["axial", a["axial_tension"] * MPA, a["axial_compression"] * MPA],
           ["hoop", a["hoop_tension"] * MPA, a["hoop_compression"] * MPA]]),
         ("img", figs["stress_profile"], "Steady stresses along the tether and the strength ratio "
          "with the required ratio. Hoop stress from the bore pressure rho_f g (z_top - z) "
          "(delivery pressure 0).")]
    for name, rows in s["sensitivity"].items():
        b += [("h", 3, f"Sensitivity to the {name}"),
              ("table", [name, "altitude [km]", "offset [km]", "blow-down at top [deg]",
                         "top tension [MN]", "max long. stress [MPa]", "min strength ratio"],
               [[r["value"], f"{r['balloon_altitude_m'] / 1e3:.3f}", r["downwind_offset_m"] / 1e3,
                 r["blowdown_angle_top_deg"], r["top_tension_N"] * MN,
                 r["max_longitudinal_stress_Pa"] * MPA, r["min_strength_ratio"]] for r in rows])]
    b.append(("img", figs["sensitivity"], "Steady state against the balloon and tether drag "
              "coefficients (changes from the nominal value)."))
    return b


def _comparison_blocks(study: dict) -> list:
    f = study["steady"]["facts"]
    b = [("h", 2, "Comparison with the thesis"),
         ("p", f"Our system: {system_sentence(f)}. The thesis's chapter 9 parameters are not all "
               "known; ours are documented in the scenario files. Differences to expect: the "
               "balloon and tether drag (a factor of about 3 of uncertainty in the balloon's), the "
               "ship model (mass, damping, thrust limit), the gust set and the LQR weights.")]
    rows = []
    models = study.get("input_models") or {}
    medians = models.get("medians", [])
    for plane, ref in THESIS.items():
        p = [r for r in study["cases"] if r["plane"] == plane and math.isfinite(r["altitude_reduction_pct"])]
        ours = (f"{np.median([r['altitude_reduction_pct'] for r in p]):.0f} % / "
                f"{np.median([r['stress_reduction_pct'] for r in p]):.0f} %") if p else "-"
        per_input = "; ".join(f"{m['input']} {_pct(m['altitude_reduction_pct'])} / "
                              f"{_pct(m['stress_reduction_pct'])}" for m in medians
                              if m["plane"] == plane) or models.get("status", "not run")
        rows.append([f"{plane}: reduction of the critical parameters by control",
                     f"about {ref:.0f} %", ours, per_input])
    b.append(("table", ["claim", "thesis", "ours, force-driven ship, LQR (median altitude / stress)",
                        "ours under each ship input model, jet-level gusts (median altitude / stress)"],
              rows))
    if medians:
        b.append(("p", "The ship's input models side by side (tetherdyn.control.comparison; "
                       "docs/control.md): the same LQR weights, full-state feedback (output "
                       "feedback is not in this table), each input's own open loop (thrust: the "
                       "steady thrust held; motion: the DP loop holding the station), jet-level "
                       "1-cos gusts of the study's durations. Effort: the largest peak over the "
                       "gusts, against the limit."))
        b.append(("table", ["input model", "plane", "altitude [%]", "stress [%]",
                            "peak thrust [MN] / limit", "peak speed [m/s]",
                            "peak acceleration [m/s2]", "peak displacement [m]"],
                  [[m["input"], m["plane"], _pct(m["altitude_reduction_pct"]),
                    _pct(m["stress_reduction_pct"]),
                    f"{m['closed_ship_peak_thrust_N_horizontal'] * MN:.3g} / {m['max_thrust_N'] * MN:.3g}",
                    m["closed_ship_peak_speed_m_s_horizontal"],
                    m["closed_ship_peak_acceleration_m_s2_horizontal"],
                    m["closed_ship_peak_displacement_m_horizontal"]] for m in medians]))
    if study["cost_study"]:
        best = {}
        for r in study["cost_study"]:
            if math.isfinite(r["altitude_reduction_pct"]):
                if (r["case"] not in best
                        or r["altitude_reduction_pct"] > best[r["case"]]["altitude_reduction_pct"]):
                    best[r["case"]] = r
        for r in best.values():
            b.append(("p", f"Best weighting of the cost study on {r['case']}: {r['weighting']}, "
                           f"altitude {r['altitude_reduction_pct']:.0f} %, stress "
                           f"{r['stress_reduction_pct']:.0f} %, for {r['ship_displacement_m']:.0f} m "
                           f"of ship motion and {r['thrust_change_N'] * MN:.2g} MN of thrust change."))
        sat = [r for r in effort_rows(study)
               if r["loop"] == "closed" and r.get("ship_saturated_fraction", 0) > 0]
        b.append(("p", f"Why ours can be lower: the nominal weights ({weights_sentence(f)}) are "
                       "loose against gust responses of a few to tens of metres; the ship is a "
                       "force-driven mass of "
                       f"{(f.get('ship_mass_kg', 0) + f.get('ship_added_mass_kg', 0)) / 1e3:,.0f} t "
                       f"(with added mass) whose {f.get('ship_max_thrust_N', math.nan) * MN:.3g} MN "
                       f"thrust limit is reached in {len(sat)} of the closed-loop runs, while a "
                       "displacement-commanded base would act faster; and the stress reductions are "
                       "ratios of small numbers where the open-loop increase is a few MPa."))
    return b


def _turbulence_blocks(study: dict, outdir: Path, figs: dict) -> list:
    """The turbulence section: what was run, per-loop peaks, return values, exceedance of the
    allowed deviations and fatigue, with the figures of :mod:`tetherdyn.plotting.statistics`
    (added to ``figs``)."""

    sec = study.get("turbulence")
    b: list = [("h", 2, "Turbulence")]
    loops = {k: v for k, v in (sec or {}).get("loops", {}).items() if v.get("runs")}
    if not loops:
        b.append(("p", "Not available: no completed turbulence run."))
        return b
    t = sec["turbulence"]
    first = next(iter(loops.values()))
    counts = ", ".join(f"{k}: {v['runs']} completed, {v['failed']} failed" for k, v in loops.items())
    b.append(("p", f"Continuous turbulence ({t['model'].replace('_', ' ')}, MIL-F-8785C intensities "
                   f"at probability of exceedance {t['probability_of_exceedance']:g}, components "
                   f"{', '.join(t['components'])}, {t['coherence']} coherence, cut off at "
                   f"{t['cutoff_frequency']:g} Hz, ramped in over {t['ramp']:g} s) on the design wind, "
                   f"no gust; {first['runs']} seeds of {first['duration_s']:g} s per loop "
                   f"({counts}). "
                   "Peaks are per run, relative to the steady state at t = 0; return values are "
                   "exceeded once in T runs on average (maximum-likelihood fit, "
                   "bootstrap interval); limits are the allowed deviations of the LQR weights."))
    head = ["loop", "quantity", "mean peak", "largest peak", "fit"]
    head += [f"{T:g}-run value" for T in RETURN_PERIODS] + ["limit", "runs over limit",
                                                          "P(run > limit), fitted"]
    rows = []
    for loop, e in loops.items():
        for key, (label, unit, factor) in PEAKS.items():
            item = e[key]
            ex = item["exceedance"]
            levels = [f"{fmt(v * factor)} ({fmt(lo * factor)} to {fmt(hi * factor)})" for v, lo, hi
                      in zip(item.get("levels", []), item.get("lower", []), item.get("upper", []))]
            levels += ["-"] * (len(RETURN_PERIODS) - len(levels))
            rows.append([loop, f"{label} [{unit}]", item["mean"] * factor, item["max"] * factor,
                         item.get("distribution", item.get("fit_status", "-")), *levels,
                         ex["limit"] * factor, f"{ex['exceeded']} of {ex['runs']}",
                         ex.get("fitted", math.nan)])
    b.append(("table", head, rows))
    fig = outdir / "figures"
    for key, (label, unit, factor) in PEAKS.items():
        samples = {loop: np.array(e[key]["peaks"]) for loop, e in loops.items()}
        fits = {loop: e[key]["fit"] for loop, e in loops.items() if "fit" in e[key]}
        name = key.split("_")[0]
        figs[f"turbulence:{name}:extremes"] = str(PS.plot_extremes(
            samples, fits, label, unit, factor, fig / f"turbulence_{name}_extremes.png"))
        figs[f"turbulence:{name}:exceedance"] = str(PS.plot_exceedance(
            samples, fits, sec["limits"][key], label, unit, factor,
            fig / f"turbulence_{name}_exceedance.png"))
        b.append(("img", figs[f"turbulence:{name}:extremes"],
                  f"Per-run peak {label} in turbulence: distribution and return values."))
        b.append(("img", figs[f"turbulence:{name}:exceedance"],
                  f"Probability that a run's peak {label} exceeds a value, against the limit."))
    fat = {loop: e["fatigue"] for loop, e in loops.items()}

    curve = FatigueCurve(**sec["fatigue_curve"])
    b.append(("p", "Fatigue of the wall (rainflow count of the maximum longitudinal stress, Miner's "
                   f"rule, S-N curve: {curve.source}): "
                   + "; ".join(f"{loop} loop, mean damage {f['mean_damage']:.3g} per "
                               f"{loops[loop]['duration_s']:g} s run, i.e. a life of "
                               f"{f['life_years']:.3g} years in continuous turbulence of this level"
                               for loop, f in fat.items()) + "."))
    figs["turbulence:fatigue"] = str(PS.plot_fatigue(
        {loop: f["example"] for loop, f in fat.items()}, curve, fig / "turbulence_fatigue.png"))
    b.append(("img", figs["turbulence:fatigue"],
              "Rainflow spectrum of the wall stress of each loop's most damaging run against "
              "the S-N curve."))
    return b


def build_report(study: dict, outdir: Path) -> dict:
    """Draw the figures and the 3-D views, write report.md and report.html; returns
    {figure name: path}."""

    figs = _figures(study, outdir)
    s = study["steady"]
    f = s["facts"]
    b: list = [("h", 2, "Summary"), *_summary_blocks(study),
               ("p", f"The system: {system_sentence(f)}. Mode: **{study['mode']}**, N = "
                     f"{study['elements']} elements, {study['workers']} worker process(es). Scenario: "
                     f"built-in `{s['scenario']}` with "
                     f"{', '.join(f'{k} = {v}' for k, v in s['overrides'].items()) or 'no overrides'}. "
                     "The ship holds the steady state with its trim thrust; open loop: that thrust "
                     "held constant; closed loop: LQR feedback with the nominal weights "
                     f"({weights_sentence(f)}), "
                     f"updated every {f.get('control_interval_s', math.nan):g} s. Every run is a netCDF "
                     "file in `runs/`; each disturbance case is a built-in scenario (`tetherdyn "
                     "scenarios`, names `vhatb-...`).")]
    b += _steady_blocks(study, figs)
    b += [("h", 2, "System modes"), *_mode_blocks(s["modes"])]
    b.append(("h", 2, "Frequency responses"))
    if "bode" in figs:
        b += [("p", "Bode magnitude of the linear model from a wind offset [m/s] in one altitude band "
                    f"({band_sentence(s['frequency_response'].get('bands', {}))}) to the critical "
                    "parameters, with the "
                    "trim thrust held (open) and with the nominal LQR (closed). Peaks mark the "
                    "frequencies a gust must avoid; the gust set's durations T excite up to about 1/T."),
              ("img", figs["bode"],
               "Disturbance-to-critical-parameter frequency responses, open vs closed loop.")]
    else:
        b.append(("p", f"Not available: {s.get('frequency_response', {}).get('status')}."))
    b += [("h", 2, "Disturbance cases: critical parameters"),
          ("p", "Relative to the equilibrium at t = 0: peak |balloon altitude deviation| and peak "
                "increase of the maximum longitudinal stress (axial + bending). Reduction = "
                "100 (1 - closed/open)."),
          ("table", ["case", "gust [s]", "status", "open: altitude dev. [m]",
                     "open: stress incr. [MPa]", "closed: altitude dev. [m]",
                     "closed: stress incr. [MPa]", "altitude reduction [%]",
                     "stress reduction [%]"], _case_rows(study["cases"]))]
    b += _worst_gust_blocks(study)
    if "reductions" in figs:
        b.append(("img", figs["reductions"], "Reductions by control against the thesis's values."))
    for k, v in figs.items():
        if k.startswith("history:"):
            b.append(("img", v, f"Time histories, open vs closed loop: {k.split(':')[1]} "
                                "(the gust window, or the step's rise, shaded; ship thrust against "
                                "its limit)."))
    b += _turbulence_blocks(study, outdir, figs)
    head, rows = _effort_table(study)
    b += [("h", 2, "Ship effort against its limits"),
          ("p", "Per horizontal axis, as the limits are defined (tetherdyn.scenarios.schema.Ship). "
                "Saturated samples: output samples with a thrust axis at its limit. A run is cut "
                f"short when, in its last {100 * M.END_WINDOW:.0f} % of the time, the ship is still "
                f"moving away (its distance grew by more than {100 * M.DRIFT_GROWTH:.0f} % of its "
                f"peak at a mean speed above {100 * M.DRIFT_SPEED:g} % of its limit) or a critical "
                f"parameter still reaches {100 * M.UNSETTLED_FRACTION:.0f} % of its peak "
                "(tetherdyn.analysis.metrics.settling). The step is held, so its runs must instead "
                f"hold a new constant: over the last {M.HOLD_WINDOW / 60:.0f} min the drift and the "
                "oscillation of the ship's displacement and of the altitude deviation each within "
                f"{100 * M.HOLD_FRACTION:g} % of its peak, the thrust below its limit "
                "(tetherdyn.analysis.metrics.holding)."),
          ("table", head, rows)]
    b.append(("h", 2, "Tether shapes and 3-D views"))
    for k, v in figs.items():
        if k.startswith("shape:"):
            b.append(("img", v, f"Tether shapes, {k[6:].replace(':', ', ')} loop: the x-z plane at true "
                                "scale, and the x and y deflections from t = 0 in metres."))
    for case, path in study.get("views", {}).items():
        page = view.write_view(path, outdir / "views" / f"{case}.html", title=Path(path).stem)
        b.append(("view", path, str(page), f"Interactive 3-D view of {case} (play, scrub, rotate, "
                                           "zoom; colour: tension; exaggeration of the deflection "
                                           "from t = 0)."))
    b += [("h", 2, "Cost-function study")]
    if study["cost_study"]:
        b.append(("table", ["case", "weighting", "altitude red. [%]", "stress red. [%]",
                            "ship displ. [m]", "ship speed [m/s]", "ship acc. [m/s2]",
                            "thrust change [MN]", "max Re(pole) [1/s]", "margins"],
                  [[r["case"], r["weighting"], r["altitude_reduction_pct"], r["stress_reduction_pct"],
                    r["ship_displacement_m"], r["ship_speed_m_s"], r["ship_acceleration_m_s2"],
                    r["thrust_change_N"] * MN, r["max_real_pole"], r["margins"]]
                   for r in study["cost_study"]]))
    else:
        b.append(("p", "No cost-function runs in this study."))
    b += _comparison_blocks(study)
    b += [("h", 2, "Reading this report"),
          ("p", "See docs/study.md. Rerun one case: `tetherdyn run vhatb-in-plane-jet --set "
                "environment.gusts[0].duration=480` (note: `tetherdyn run` starts from the scenario's "
                "own steady state; the study starts each run from the trimmed ship). Open a run in "
                "3-D: `tetherdyn view runs/FILE.nc`.")]
    write_report(b, outdir, "VHATB 20 km case study")
    study["summary"] = summary_lines(study)
    return figs
