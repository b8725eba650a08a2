"""Save and load an LQR design (``K.nc``): the gain with its state and input names.

The file is netCDF (xarray), written atomically: variables ``K`` (control, state) [N per
state unit], ``S`` (state, state_in), the set point ``x0`` (state) and ``u0`` (control) [N],
the closed- and open-loop poles (real and imaginary parts, pole index) [1/s], the cost
outputs with their weights; attributes the weights used (JSON), the scenario's name and
TOML text, and ``kind = "tetherdyn LQR design"``.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..errors import ScenarioError
from .lqr import LqrDesign

FILE_KIND = "tetherdyn LQR design"


def design_dataset(design: LqrDesign, scenario_toml: str = ""):
    """The design as an xarray Dataset (see the module docstring)."""
    import xarray as xr  # noqa: PLC0415

    from .. import __version__  # noqa: PLC0415

    def var(dims, values, units, long_name):
        return (dims, np.asarray(values, float), {"units": units, "long_name": long_name})

    data = {
        "K": var(("control", "state"), design.K, "N per state unit", "state-feedback gain, du = -K dx"),
        "S": var(("state", "state_in"), design.S, "cost units", "Riccati solution"),
        "x0": var(("state",), design.x0, "m or m/s", "steady state (set point)"),
        "u0": var(("control",), design.u0, "N", "steady thrust"),
        "pole_real": var(("pole",), design.poles.real, "1/s", "closed-loop poles, real part"),
        "pole_imag": var(("pole",), design.poles.imag, "rad/s", "closed-loop poles, imaginary part"),
        "open_pole_real": var(("pole",), design.open_loop_poles.real, "1/s", "open-loop poles, real part"),
        "open_pole_imag": var(("pole",), design.open_loop_poles.imag, "rad/s",
                              "open-loop poles, imaginary part"),
        "cost_weight": var(("cost_output",), design.cost_weights, "1/unit^2", "Bryson weight W_z"),
        "thrust_weight": var(("control",), design.thrust_weights, "1/N^2", "thrust weight R_u"),
    }
    coords = {"state": design.state_names, "state_in": design.state_names,
              "control": design.control_names, "cost_output": design.cost_outputs,
              "pole": np.arange(design.poles.size)}
    attrs = {"kind": FILE_KIND, "scenario_name": design.scenario_name, "scenario_toml": scenario_toml,
             "weights": json.dumps(design.weights), "solver": design.solver,
             "tetherdyn_version": __version__, "law": "u = u0 - K (y - x0)",
             "info": json.dumps(design.info)}
    return xr.Dataset(data, coords=coords, attrs=attrs)


def save_design(design: LqrDesign, path, scenario_toml: str = "") -> Path:
    """Write ``design`` to netCDF at ``path`` atomically; returns the path."""
    from ..io.results import write_dataset  # noqa: PLC0415

    return write_dataset(design_dataset(design, scenario_toml), path)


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


def load_design(path) -> tuple[LqrDesign, str]:
    """(design, scenario TOML text) from a file written by :func:`save_design`.

    Raises :class:`ScenarioError` when the file is missing or is not a usable design file
    (:func:`design_problem`).
    """
    from ..io.results import read_dataset  # noqa: PLC0415

    problem = design_problem(path)
    if problem:
        raise ScenarioError(f"gain file {str(path)!r}: {problem}")
    ds = read_dataset(path)
    design = LqrDesign(
        K=ds["K"].values, S=ds["S"].values,
        poles=ds["pole_real"].values + 1j * ds["pole_imag"].values,
        open_loop_poles=ds["open_pole_real"].values + 1j * ds["open_pole_imag"].values,
        state_names=[str(s) for s in ds["state"].values],
        control_names=[str(s) for s in ds["control"].values],
        x0=ds["x0"].values, u0=ds["u0"].values,
        cost_outputs=[str(s) for s in ds["cost_output"].values],
        cost_weights=ds["cost_weight"].values, thrust_weights=ds["thrust_weight"].values,
        weights=json.loads(ds.attrs["weights"]), scenario_name=str(ds.attrs["scenario_name"]),
        solver=str(ds.attrs["solver"]), info=json.loads(ds.attrs.get("info", "{}")))
    return design, str(ds.attrs.get("scenario_toml", ""))


def check_fits(design: LqrDesign, design_toml: str, scenario, model, path) -> None:
    """Raise :class:`ScenarioError` unless the gain of ``path`` acts on ``model``'s states,
    naming the scenario and element count it was designed for and how to design one that fits."""
    import tomllib  # noqa: PLC0415

    from .motion import REFERENCE_STATES, is_motion  # noqa: PLC0415

    names = model.state_names()
    if is_motion(design) == bool(model.is_ship and model.ship_props.dp):
        names = names + list(REFERENCE_STATES) * is_motion(design)  # the DP reference's states
        if sorted(design.state_names) == sorted(names):
            return
    try:
        designed = f" with tether.elements = {tomllib.loads(design_toml)['tether']['elements']}"
    except (tomllib.TOMLDecodeError, KeyError, TypeError):
        designed = ""
    raise ScenarioError(
        f"gain file {str(path)!r} does not fit scenario {scenario.name!r}: its "
        f"{len(design.state_names)} states do not match the model's {len(names)} (designed for "
        f"{design.scenario_name!r}{designed}; this run has tether.elements = "
        f"{scenario.tether.elements})",
        [f"design a gain for this run: `tetherdyn control {scenario.name} --out {path}` with "
         "the same --set options as the run",
         "or drop --controller: a scenario with a [control] table designs its gain at the start"])
