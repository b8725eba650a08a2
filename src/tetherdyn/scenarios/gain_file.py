"""The contract of a gain file (``K.nc`` of ``tetherdyn control``, named by
``control.gain_file``): what it must hold for a scenario to name it. Checked when the scenario
loads (:mod:`tetherdyn.scenarios.named_files`), before anything is computed; written and read by
:mod:`tetherdyn.control.design_io`.
"""
from __future__ import annotations

import json
from pathlib import Path

FILE_KIND = "tetherdyn LQR design"
DESIGN_VARIABLES = {  # name: dimensions
    "K": ("control", "state"), "S": ("state", "state_in"), "x0": ("state",), "u0": ("control",),
    "pole_real": ("pole",), "pole_imag": ("pole",), "open_pole_real": ("pole",),
    "open_pole_imag": ("pole",), "cost_weight": ("cost_output",), "thrust_weight": ("control",),
}
DESIGN_ATTRS = ("weights", "scenario_name", "solver")


def design_problem(path) -> str | None:
    """What makes ``path`` unusable as a design file (missing, not netCDF, not a design, a
    variable or attribute missing or of the wrong shape, a non-finite gain), or None.
    Names the file and the variable, never the file's contents."""
    import numpy as np  # noqa: PLC0415 (loading a scenario, and `tetherdyn scenarios`, need no numpy)
    import xarray as xr  # noqa: PLC0415

    path = Path(path)
    if not path.is_file():
        return f"{path}: No such file or directory" if not path.is_dir() else f"{path} is a folder"
    try:
        ds = xr.open_dataset(path, engine="netcdf4")
    except Exception:  # noqa: BLE001 (any reader failure means: not a usable netCDF file)
        return f"{path} is not a readable netCDF file"
    with ds:
        if ds.attrs.get("kind") != FILE_KIND:
            return (f"{path} is not a tetherdyn LQR design "
                    "(write one with `tetherdyn control SCENARIO --out K.nc`)")
        for name, dims in DESIGN_VARIABLES.items():
            if name not in ds.variables:
                return f"{path} has no variable {name!r}"
            if ds[name].dims != dims:
                return f"{path}: variable {name!r} must have dimensions {dims}"
        missing = [a for a in DESIGN_ATTRS if not isinstance(ds.attrs.get(a), str)]
        if missing:
            return f"{path} lacks the attribute {missing[0]!r}"
        if "Ki" in ds.variables:
            problem = _integral_problem(ds, path)
            if problem:
                return problem
        try:
            json.loads(ds.attrs["weights"])
            json.loads(ds.attrs.get("info", "{}"))
            values = [np.asarray(ds[name].values, dtype=float) for name in ("K", "x0", "u0")]
        except Exception:  # noqa: BLE001 (truncated data, text where numbers belong)
            return f"{path}: the gain, set point or attributes cannot be read"
    if ds.sizes.get("control", 0) == 0 or ds.sizes.get("state", 0) == 0:
        return f"{path}: the gain K is empty"
    if not all(np.all(np.isfinite(v)) for v in values):
        return f"{path}: the gain K or the set point holds NaN or infinite values"
    return None


def _integral_problem(ds, path) -> str | None:
    """What is wrong with the integral-action part of a design file, or None."""
    import numpy as np  # noqa: PLC0415 (as in design_problem)

    for name, dims in (("Ki", ("control", "integrator")), ("Ci", ("integrator", "state"))):
        if name not in ds.variables or ds[name].dims != dims:
            return f"{path}: variable {name!r} must have dimensions {dims}"
    try:
        settings = json.loads(ds.attrs["integral"])
        float(settings["allowance"]), float(settings["tracking_time"]), str(settings["anti_windup"])
        if len(settings["station"]) != 2:
            raise ValueError
        values = [np.asarray(ds[name].values, dtype=float) for name in ("Ki", "Ci")]
    except Exception:  # noqa: BLE001 (missing or malformed attribute, unreadable data)
        return f"{path}: the integral-action gains or their attribute 'integral' cannot be read"
    if not all(np.all(np.isfinite(v)) for v in values):
        return f"{path}: the integral gains hold NaN or infinite values"
    return None
