"""Strength check of a filament-wound composite pipe wall: the Tsai-Hill strength ratio.

The wall carries a longitudinal stress sigma_a (axial + bending fibre stress) and a hoop
stress sigma_h (Lame, at the bore). With separate laminate allowables along the axis
(X_a, tension or compression by the sign of sigma_a) and around it (X_h, by the sign of
sigma_h), the Tsai-Hill index of plane stress without shear is (R. M. Jones, Mechanics of
Composite Materials, 2nd ed., Taylor & Francis 1999, sec. 2.9.4)

    I = (sigma_a / X_a)^2 - sigma_a sigma_h / X_a^2 + (sigma_h / X_h)^2,   failure at I = 1.

The one safety factor of the study is the **strength ratio** R: the factor by which every
wall stress can grow (proportional loading) before the wall reaches the failure envelope.
I is homogeneous of degree 2 in the stresses (for fixed signs), so R = 1 / sqrt(I); under a
uniaxial stress R is simply allowable / stress. The radial stress (-p at the bore) is not part
of this plane-stress criterion. The creep-rupture allowance is the required ratio
(``WallAllowables.required_strength_ratio``; the default 3, for aramid, keeps the sustained
wall stress below a third of the short-term envelope).
"""
from __future__ import annotations

import numpy as np

from tetherdyn.scenarios.schema.tether import Tether, WallAllowables


def allowables_of(tether: Tether) -> tuple[WallAllowables, str]:
    """The tether's wall allowables and where they come from (the scenario or the defaults)."""
    if tether.allowables is not None:
        return tether.allowables, "the scenario's [tether.allowables]"
    return WallAllowables(), "the defaults (tetherdyn.scenarios.schema.tether.WallAllowables)"


def tsai_hill_index(axial, hoop, allow: WallAllowables) -> np.ndarray:
    """Tsai-Hill index I [-] of wall stresses ``axial``, ``hoop`` [Pa] (see module doc)."""
    sa, sh = np.asarray(axial, dtype=float), np.asarray(hoop, dtype=float)
    xa = np.where(sa >= 0.0, allow.axial_tension, allow.axial_compression)
    xh = np.where(sh >= 0.0, allow.hoop_tension, allow.hoop_compression)
    return (sa / xa) ** 2 - sa * sh / xa**2 + (sh / xh) ** 2


def strength_ratio(axial, hoop, allow: WallAllowables) -> np.ndarray:
    """Strength ratio R = 1 / sqrt(I) [-] (inf for an unstressed wall)."""
    index = tsai_hill_index(axial, hoop, allow)
    with np.errstate(divide="ignore"):
        return np.where(index > 0.0, 1.0 / np.sqrt(np.maximum(index, 1e-300)), np.inf)


def governing(axial, hoop, allow: WallAllowables, axial_increase: float = 0.0) -> dict:
    """The smallest strength ratio along the tether with ``axial_increase`` [Pa] added to every
    longitudinal stress (a gust's peak increase, placed where it hurts most), its index, and
    the stresses there."""
    sa = np.asarray(axial, dtype=float) + axial_increase
    r = strength_ratio(sa, hoop, allow)
    i = int(np.argmin(r))
    return {"strength_ratio": float(r[i]), "index": i, "axial_Pa": float(sa[i]),
            "hoop_Pa": float(np.asarray(hoop, dtype=float)[i])}
