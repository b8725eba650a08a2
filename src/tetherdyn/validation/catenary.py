"""Case 6: the elastic catenary (Irvine), between two supports and under a balloon.

Reference (docs/validation.md, case 6). A cable of unstretched length L, weight w per
unstretched metre and axial rigidity EA, with s the unstretched arc length from its lower
end A. With no load but its weight, the horizontal tension H is constant and the vertical
component grows as V(s) = V_A + w s. The stretched element ds (1 + T/EA) points along
(H, V)/T, T = sqrt(H^2 + V^2), which integrates to

    x(s) = H s / EA + (H / w) (asinh(V / H) - asinh(V_A / H))
    z(s) = w s^2 / (2 EA) + V_A s / EA + (H / w) (sqrt(1 + (V / H)^2) - sqrt(1 + (V_A / H)^2)).

Between two supports (x(L), z(L)) = (X, Z) fixes H and V_A (two equations, solved by
Newton). Under a balloon whose tether carries no drag, the top force is known: H the
balloon's drag 0.5 rho Cd A U^2 and V(L) its net lift, so V_A = V(L) - w L and the profile
gives the balloon's position directly.
"""
from __future__ import annotations

import math

import numpy as np
from scipy import optimize

from tetherdyn.validation import CaseResult, Check, register
from tetherdyn.validation.balloon_modes import BALLOON, HEAVY, LENGTH, balloon_constants
from tetherdyn.validation.common import AIR_DENSITY, GRAVITY, SAFETY, equilibrium, richardson_error, scenario

CABLE = {"length": LENGTH, "outer_diameter": 0.01, "wall_density": 7800.0, "youngs_modulus": 2.0e9}
SUPPORT = (80.0, 30.0)  # m, (X, Z) of the top support above and beside the base
ELEMENTS = 20
WIND = 5.0  # m/s, uniform, along x
BALLOON_DRAG = 0.5
RICHARDSON = "{:g} x Richardson estimate of the O(1/N^2) error (N = {} vs {})"
STEADY_FLOOR = 1e-8  # relative: the steady solver stops at 1e-10 of the weight or lift


def irvine_profile(h: float, v_a: float, w: float, ea: float, s: np.ndarray):
    """x(s), z(s) [m] and tension T(s) [N] of the elastic catenary (module docstring)."""
    s = np.asarray(s, float)
    v = v_a + w * s
    x = h * s / ea + h / w * (np.arcsinh(v / h) - np.arcsinh(v_a / h))
    z = w * s**2 / (2 * ea) + v_a * s / ea + h / w * (np.hypot(1.0, v / h) - np.hypot(1.0, v_a / h))
    return x, z, np.hypot(h, v)


def irvine_between(span: float, rise: float, length: float, w: float, ea: float) -> tuple[float, float]:
    """(H, V_A) [N] of a cable of unstretched ``length`` whose upper end is ``span`` m across
    and ``rise`` m above its lower end (Newton on log H and V_A from a parabola's guess)."""
    chord = math.hypot(span, rise)
    sag = math.sqrt(max(3.0 * chord * (length - chord) / 8.0, 1e-6 * chord**2))
    h0 = w * length * chord / (8.0 * sag)

    def residual(p):
        x, z, _ = irvine_profile(math.exp(p[0]), p[1], w, ea, np.array([length]))
        return [(x[0] - span) / length, (z[0] - rise) / length]

    sol = optimize.root(residual, [math.log(h0), h0 * rise / span - 0.5 * w * length],
                        method="hybr", tol=1e-13)
    if max(abs(r) for r in residual(sol.x)) > 1e-12:
        raise RuntimeError(f"elastic catenary: no solution for span {span} m, rise {rise} m: {sol.message}")
    return math.exp(sol.x[0]), float(sol.x[1])


def stretched_parabola(n_nodes: int, span: float, rise: float, arc: float) -> np.ndarray:
    """Nodes (n_nodes, 3) equally spaced along a vertical-sag parabola of arc length ``arc``
    from the origin to (span, 0, rise): a start for the steady solver that knows nothing of
    the catenary (the solver's own start fails for deep sags, see docs/validation.md)."""
    u = np.linspace(0.0, 1.0, 4001)

    def curve(sag):
        return np.column_stack([span * u, rise * u - 4.0 * sag * u * (1.0 - u)])

    def arc_length(sag):
        return float(np.sum(np.linalg.norm(np.diff(curve(sag), axis=0), axis=1)))

    sag = optimize.brentq(lambda a: arc_length(a) - arc, 0.0, arc)
    p = curve(sag)
    along = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
    at = np.linspace(0.0, along[-1], n_nodes)
    r = np.zeros((n_nodes, 3))
    r[:, 0], r[:, 2] = np.interp(at, along, p[:, 0]), np.interp(at, along, p[:, 1])
    return r


def _end_forces(model, st) -> dict:
    """H and the end tensions of the model: element tension components with half an element's
    weight taken off (bottom) or added (top), the load the fixed end node carries itself."""
    r, tension = st.positions, st.tension
    e = np.diff(r, axis=0)
    e /= np.linalg.norm(e, axis=1)[:, None]
    h = tension * e[:, 0]
    half_weight = 0.5 * model.tether.mass_per_length * model.gravity * model.tether.element_length
    v_base = tension[0] * e[0, 2] - half_weight
    v_top = tension[-1] * e[-1, 2] + half_weight
    return {"H": float(np.mean(h)), "base": math.hypot(h[0], v_base), "top": math.hypot(h[-1], v_top)}


def _cable_run(elements: int):
    tether = {**CABLE, "elements": elements}
    sc = scenario("catenary", tether, base={"kind": "fixed"},
                  top={"kind": "pinned", "position": [SUPPORT[0], 0.0, SUPPORT[1]]},
                  simulation={"initial": "steady"})
    area = math.pi * CABLE["outer_diameter"] ** 2 / 4.0
    w, ea = CABLE["wall_density"] * area * GRAVITY, CABLE["youngs_modulus"] * area
    start = stretched_parabola(elements + 1, *SUPPORT, LENGTH * (1.0 + w * LENGTH / ea))
    return equilibrium(sc, start)


def _balloon_run(elements: int):
    sc = scenario("catenary-balloon", {**HEAVY, "length": LENGTH, "elements": elements},
                  environment={"wind": {"profile": "uniform", "speed": WIND}},
                  balloon={**BALLOON, "drag_coefficient": BALLOON_DRAG},
                  simulation={"initial": "steady"})
    return equilibrium(sc)


def _checks(theory: dict, coarse: dict, fine: dict, elements: int) -> list[Check]:
    """Rows for the scalar quantities (relative) and the node positions (absolute, m)."""
    rows = []
    for key, label, unit in (("H", "horizontal tension H", "N"), ("base", "base tension", "N"),
                             ("top", "top tension", "N"), ("x_top", "top x", "m"),
                             ("z_top", "top z", "m")):
        if key not in theory:
            continue
        estimate = abs(float(richardson_error(coarse[key], fine[key], 2)))
        rows.append(Check(label, theory[key], coarse[key], SAFETY * estimate + STEADY_FLOOR, unit, True,
                          RICHARDSON.format(SAFETY, elements, 2 * elements)))
    estimate = float(np.max(np.linalg.norm(coarse["nodes"] - fine["nodes"][::2], axis=1))) / 0.75
    rows.append(Check("node positions: max |r - r_Irvine|", 0.0, coarse["deviation"],
                      SAFETY * estimate + STEADY_FLOOR * LENGTH, "m", False,
                      RICHARDSON.format(SAFETY, elements, 2 * elements)))
    return rows


def _model_values(run, theory_nodes) -> dict:
    model, st = run
    out = _end_forces(model, st)
    r = st.positions - st.positions[0]
    out.update(nodes=r, x_top=float(r[-1, 0]), z_top=float(r[-1, 2]),
               deviation=float(np.max(np.linalg.norm(r[:, [0, 2]] - theory_nodes(r.shape[0]), axis=1))))
    return out


@register("catenary-supports", "elastic catenary between two supports vs Irvine", plot="catenary")
def supports() -> CaseResult:
    area = math.pi * CABLE["outer_diameter"] ** 2 / 4.0
    w, ea = CABLE["wall_density"] * area * GRAVITY, CABLE["youngs_modulus"] * area
    h, v_a = irvine_between(*SUPPORT, LENGTH, w, ea)

    def nodes(n):
        x, z, _ = irvine_profile(h, v_a, w, ea, np.linspace(0.0, LENGTH, n))
        return np.column_stack([x, z])

    _, _, t_ends = irvine_profile(h, v_a, w, ea, np.array([0.0, LENGTH]))
    theory = {"H": h, "base": float(t_ends[0]), "top": float(t_ends[1])}
    coarse = _model_values(_cable_run(ELEMENTS), nodes)
    fine = _model_values(_cable_run(2 * ELEMENTS), nodes)
    return CaseResult("", "", _checks(theory, coarse, fine, ELEMENTS),
                      data={"model_nodes": coarse["nodes"], "theory": nodes(400),
                            "label": f"two supports, N = {ELEMENTS}"})


@register("catenary-balloon", "elastic catenary under a balloon in wind (tether without drag) vs Irvine",
          plot="catenary")
def balloon() -> CaseResult:
    c = balloon_constants(HEAVY)
    h = 0.5 * AIR_DENSITY * BALLOON_DRAG * math.pi * BALLOON["diameter"] ** 2 / 4.0 * WIND**2
    v_a = c["F"] - c["w"] * LENGTH

    def nodes(n):
        x, z, _ = irvine_profile(h, v_a, c["w"], c["EA"], np.linspace(0.0, LENGTH, n))
        return np.column_stack([x, z])

    x, z, t_ends = irvine_profile(h, v_a, c["w"], c["EA"], np.array([0.0, LENGTH]))
    theory = {"H": h, "base": float(t_ends[0]), "top": float(t_ends[1]),
              "x_top": float(x[1]), "z_top": float(z[1])}
    coarse = _model_values(_balloon_run(HEAVY["elements"]), nodes)
    fine = _model_values(_balloon_run(2 * HEAVY["elements"]), nodes)
    return CaseResult("", "", _checks(theory, coarse, fine, HEAVY["elements"]),
                      data={"model_nodes": coarse["nodes"], "theory": nodes(400),
                            "label": f"balloon in {WIND:g} m/s wind, N = {HEAVY['elements']}"})
