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

from tetherdyn.control.lqr import LqrDesign
from tetherdyn.errors import ScenarioError
from tetherdyn.scenarios.gain_file import FILE_KIND, design_problem


def design_dataset(design: LqrDesign, scenario_toml: str = ""):
    """The design as an xarray Dataset (see the module docstring)."""
    import xarray as xr  # noqa: PLC0415

    from tetherdyn import __version__  # noqa: PLC0415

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
    gains = design.integral
    if gains is not None:  # integral action: its gains, rows and settings
        data["Ki"] = var(("control", "integrator"), gains.Ki, "N per unit s", "integrator gain, du = -Ki xi")
        data["Ci"] = var(("integrator", "state"), gains.Ci, "unit per state unit",
                         "integrated outputs, xi' = Ci dx")
        coords["integrator"] = gains.outputs
    attrs = {"kind": FILE_KIND, "scenario_name": design.scenario_name, "scenario_toml": scenario_toml,
             "weights": json.dumps(design.weights), "solver": design.solver,
             "tetherdyn_version": __version__, "law": "u = u0 - K (y - x0)",
             "info": json.dumps(design.info)}
    if gains is not None:
        attrs["integral"] = json.dumps({"station": list(map(float, gains.station)),
                                        "allowance": gains.allowance, "anti_windup": gains.anti_windup,
                                        "tracking_time": gains.tracking_time})
        attrs["law"] = "u = u0 - K (y - x0) - Ki xi, xi' = Ci (y - x0)"
    if design.rolloff is not None:  # a roll-off designed into the gain: its corner and K_f
        data["Kf"] = var(("control", "control_in"), design.rolloff.Kf, "1", "gain on the thrusters' filter")
        coords["control_in"] = design.control_names
        attrs["rolloff_rad_s"] = design.rolloff.corner
        attrs["law"] += "; thrust low-passed: u_k = Ad u_(k-1) + (I - Ad) u, Ad = exp(-(I + Kf) rolloff dt)"
    return xr.Dataset(data, coords=coords, attrs=attrs)


def save_design(design: LqrDesign, path, scenario_toml: str = "") -> Path:
    """Write ``design`` to netCDF at ``path`` atomically; returns the path."""
    from tetherdyn.io.results import write_dataset  # noqa: PLC0415

    return write_dataset(design_dataset(design, scenario_toml), path)


def load_design(path) -> tuple[LqrDesign, str]:
    """(design, scenario TOML text) from a file written by :func:`save_design`.

    Raises :class:`ScenarioError` when the file is missing or is not a usable design file
    (:func:`design_problem`).
    """
    from tetherdyn.io.results import read_dataset  # noqa: PLC0415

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
        solver=str(ds.attrs["solver"]), info=json.loads(ds.attrs.get("info", "{}")),
        integral=_integral_gains(ds), rolloff=_rolloff_gains(ds))
    return design, str(ds.attrs.get("scenario_toml", ""))


def _integral_gains(ds):
    """The IntegralGains stored in a design file, or None (a design without integral action)."""
    if "Ki" not in ds.variables:
        return None
    from tetherdyn.control.integral import IntegralGains  # noqa: PLC0415

    settings = json.loads(ds.attrs["integral"])
    return IntegralGains(Ki=ds["Ki"].values, Ci=ds["Ci"].values,
                         outputs=[str(s) for s in ds["integrator"].values],
                         station=np.array(settings["station"], float), allowance=float(settings["allowance"]),
                         anti_windup=str(settings["anti_windup"]),
                         tracking_time=float(settings["tracking_time"]))


def _rolloff_gains(ds):
    """The RolloffGains stored in a design file, or None (a design without roll-off)."""
    if "Kf" not in ds.variables:
        return None
    from tetherdyn.control.rolloff import RolloffGains  # noqa: PLC0415

    return RolloffGains(corner=float(ds.attrs["rolloff_rad_s"]), Kf=ds["Kf"].values)


def check_fits(design: LqrDesign, design_toml: str, scenario, model, path) -> None:
    """Raise :class:`ScenarioError` unless the gain of ``path`` acts on ``model``'s states,
    naming the scenario and element count it was designed for and how to design one that fits."""
    import tomllib  # noqa: PLC0415

    from tetherdyn.control.motion import REFERENCE_STATES, is_motion  # noqa: PLC0415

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
