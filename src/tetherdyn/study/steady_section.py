"""The study report's steady-state section: the composite wall's strength check (steady and under
the worst gust, :mod:`.strength`), the steady-state and sensitivity tables, the system modes.
"""
from __future__ import annotations

import math

from tetherdyn.scenarios.schema.tether import WallAllowables
from tetherdyn.study.cases import AXES
from tetherdyn.study.facts import MN, MPA
from tetherdyn.study.strength import governing


def strength_check(study: dict) -> dict:
    """Steady, worst-gust and turbulence Tsai-Hill strength ratios (:mod:`.strength`), open and
    closed loop; turbulence with the largest peak stress increase of its runs (``turbulence``
    by loop, when the study ran them)."""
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
    for loop, entry in study.get("turbulence", {}).get("loops", {}).items():
        peak = entry.get("stress_increase_Pa", {}).get("max")
        if peak is None:
            continue
        g = governing(prof["longitudinal_Pa"], prof["hoop_Pa"], allow, peak)
        out.setdefault("turbulence", {})[loop] = {
            **g, "increase_Pa": peak, "runs": entry["runs"], "duration_s": entry["duration_s"],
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


def wall_paragraph(allowables: dict, origin: str) -> str:
    """The strength section's account of the wall and its check, from ``allowables`` (a dumped
    :class:`WallAllowables`) found in ``origin`` (the scenario or the defaults)."""
    a, required = allowables, allowables["required_strength_ratio"]
    return (f"The wall is a filament-wound {a['material']} composite: it has separate allowables "
            "along the pipe (axial) and around it (hoop), much lower in compression than in "
            "tension. The check is the Tsai-Hill interaction criterion (R. M. Jones, Mechanics of "
            "Composite Materials, sec. 2.9.4) on the longitudinal stress (axial + bending) and the "
            "Lame hoop stress at the bore. The one safety factor of this report is the **strength "
            "ratio** R: the factor on every wall stress that brings the wall to the failure "
            "envelope (R = allowable / stress under a single stress). The creep-rupture allowance "
            f"is the required ratio R >= {required:g}: the sustained stress of the wall must stay "
            f"below 1/{required:g} of its short-term strength. The radial stress (-p at the bore) "
            f"is outside this plane-stress criterion. Allowables and required ratio from {origin}: "
            f"{a['source']}.")


def steady_blocks(study: dict, figs: dict) -> list:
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
         ("p", wall_paragraph(a, s["allowables_source"])),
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


def mode_blocks(m: dict) -> list:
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
