"""The study's verdict: the checks (lift, tension, strength, ship limits, settling), the summary
lines for the terminal and the report's summary block with the long-run line.
"""
from __future__ import annotations

import math

from tetherdyn.analysis import metrics as M
from tetherdyn.study.facts import MN, MPA
from tetherdyn.study.runs_section import effort_rows
from tetherdyn.study.steady_section import strength_check


def _duration(row: dict) -> str:
    """A case's disturbance duration in words: a gust's length, or the step's rise time."""
    return f"{row['gust_duration_s']:g} s {'rise' if row.get('shape') == 'step' else 'gust'}"


def _completed(rows):
    return [r for r in rows if r["status"] == "completed"]


def _checks(study: dict) -> list[tuple[bool, str]]:
    s = study["steady"]
    f = s["facts"]
    st = strength_check(study)
    req = st["required"]
    checks = [(s["lift_margin"] > 1.0,
               f"lift margin {s['lift_margin']:.2f} (net lift / tether weight; required: above 1)"),
              (s["min_tension_N"] > 0.0, "tether in tension everywhere in the steady state"),
              (st["steady"] >= req, f"steady strength ratio {st['steady']:.2f} (required: at least {req:g}; "
                                    f"Tsai-Hill, creep-rupture allowance) at "
                                    f"{s['min_strength_ratio_altitude_m'] / 1e3:.1f} km")]
    for loop in ("open", "closed"):
        if loop in st:
            g = st[loop]
            checks.append((g["strength_ratio"] >= req,
                           f"{loop}-loop worst gust ({g['case']}, {_duration(g)}, "
                           f"+{g['increase_Pa'] * MPA:.2f} MPa): strength ratio "
                           f"{g['strength_ratio']:.2f} (required: at least {req:g})"))
    for loop, g in st.get("turbulence", {}).items():
        checks.append((g["strength_ratio"] >= req,
                       f"{loop}-loop turbulence (largest peak of {g['runs']} runs of "
                       f"{g['duration_s']:.0f} s, +{g['increase_Pa'] * MPA:.2f} MPa): strength ratio "
                       f"{g['strength_ratio']:.2f} (required: at least {req:g})"))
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
            checks.append((peak <= f[limit], f"peak ship {what} {peak:.3g} {unit} (limit "
                                             f"{f[limit]:g} {unit}: {100 * peak / f[limit]:.0f} %)"))
        if "weight_ship_displacement_m" in f:
            peak = max(r.get("ship_displacement_m", 0.0) for r in closed)
            allowance = f["weight_ship_displacement_m"]
            checks.append((peak <= allowance, f"peak ship displacement {peak:.0f} m (the "
                                              f"design's allowance: {allowance:g} m)"))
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


def hardest(record: dict) -> tuple:
    """Order of a run's ship effort: thrust fraction of its limit, then the fraction of
    samples saturated, then the speed fraction (many runs reach the thrust limit)."""
    return tuple(record.get(k, 0.0) for k in ("ship_thrust_fraction", "ship_saturated_fraction",
                                               "ship_speed_fraction"))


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
        h = max(closed, key=hardest)
        lines.append(f"Hardest case for the ship: {h['key']}, thrust {100 * h['ship_thrust_fraction']:.0f} % "
                     f"of the limit ({100 * h.get('ship_saturated_fraction', 0.0):.0f} % of the samples "
                     f"saturated), speed {100 * h['ship_speed_fraction']:.0f} %")
    return lines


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
        return (f"drift {g(f'hold_{name}_drift_m'):.2g} m, "
                f"oscillation {g(f'hold_{name}_oscillation_m'):.2g} m, "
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


def summary_blocks(study: dict) -> list:
    safe, checks = verdict(study)
    lines = summary_lines(study)
    text = [f"**Verdict: {'SAFE' if safe else 'NOT SAFE'}** under the design wind and the gust set "
            f"({sum(not c for c, _ in checks)} of {len(checks)} checks fail)."]
    text += [("OK: " if c else "**FAILS:** ") + t for c, t in checks]
    text += lines[len(checks) + 1:]
    text.append("**Long-run behaviour under a persistent wind change:** " + _long_run(study))
    return [("verdict", "\n".join(text))]
