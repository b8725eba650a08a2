"""The netCDF file of a linear model (``tetherdyn linearize --out``; docs/linearisation.md):
the matrices with the state, input and output names as coordinates, the wind bands of the
disturbance inputs, the method and warnings as attributes."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from tetherdyn.errors import ScenarioError
from tetherdyn.io.results import read_dataset, write_dataset

FILE_KIND = "tetherdyn linear model"


def linear_model_dataset(lm):
    """The dataset of a :class:`tetherdyn.solvers.linearize.LinearModel` ``lm``: names as
    coordinates, units as attributes or coordinates."""
    import xarray as xr  # noqa: PLC0415

    from tetherdyn import __version__  # noqa: PLC0415

    dofs = lm.state_names[: lm.n_dof]
    controls = lm.input_names[: lm.n_control]
    disturbances = lm.input_names[lm.n_control:]

    def var(dims, values, units, long_name):
        return (dims, np.asarray(values, float), {"units": units, "long_name": long_name})

    data = {
        "A": var(("state", "state_in"), lm.A, "1/s or 1/s^2", "state matrix"),
        "B": var(("state", "input"), lm.B, "mixed", "input matrix"),
        "C": var(("output", "state_in"), lm.C, "mixed", "output matrix"),
        "D": var(("output", "input"), lm.D, "mixed", "feedthrough matrix"),
        "x0": var(("state",), lm.x0, "m or m/s", "equilibrium state"),
        "y0": var(("output",), lm.y0, "mixed", "outputs at the equilibrium"),
        "u0": var(("control",), lm.u0, "N", "control inputs at the equilibrium"),
        "M": var(("dof", "dof_in"), lm.M, "kg", "mass matrix"),
        "C_damping": var(("dof", "dof_in"), lm.C_damping, "N s/m", "damping matrix"),
        "K": var(("dof", "dof_in"), lm.K, "N/m", "stiffness matrix"),
        "B_u": var(("dof", "control"), lm.B_u, "1", "force per control input"),
        "B_w": var(("dof", "disturbance"), lm.B_w, "N s/m", "force per wind offset"),
        "B_wdot": var(("dof", "disturbance"), lm.B_wdot, "kg",
                      "force per wind acceleration (balloon fluid inertia)"),
        "band_axis": (("disturbance",), np.array([b[1] for b in lm.wind_bands], int)),
        "band_lower": var(("disturbance",), [b[2] for b in lm.wind_bands], "m",
                          "lower altitude of the disturbance band"),
        "band_upper": var(("disturbance",), [b[3] for b in lm.wind_bands], "m",
                          "upper altitude of the disturbance band"),
    }
    coords = {
        "state": lm.state_names, "state_in": lm.state_names, "input": lm.input_names,
        "output": lm.output_names, "dof": dofs, "dof_in": dofs, "control": controls,
        "disturbance": disturbances,
        "input_units": ("input", lm.input_units), "output_units": ("output", lm.output_units),
    }
    attrs = {"kind": FILE_KIND, "scenario_name": lm.scenario_name, "method": lm.method,
             "n_control": lm.n_control, "warnings": "\n".join(lm.warnings),
             "tetherdyn_version": __version__,
             "state_definition": "x = [dq, dq' - M^-1 B_wdot dw] (docs/linearisation.md)",
             "max_stress_definition": "longitudinal stress of the element with the largest "
                                      "one at the steady state, linearised there"}
    attrs.update({f"info_{k}": v for k, v in lm.info.items()
                  if isinstance(v, (int, float, str))})
    return xr.Dataset(data, coords=coords, attrs=attrs)


def write_linear_model(lm, path) -> Path:
    """Write :func:`linear_model_dataset` of ``lm`` to netCDF atomically."""
    return write_dataset(linear_model_dataset(lm), path)


def read_linear_model(path) -> dict:
    """The constructor arguments of the LinearModel in a file written by
    :func:`write_linear_model`; :class:`ScenarioError` if it is not one."""
    ds = read_dataset(path)
    if ds.attrs.get("kind") != FILE_KIND:
        raise ScenarioError(f"{path}: not a tetherdyn linear-model file")
    names = [str(n) for n in ds["disturbance"].values]
    bands = [(n, int(a), float(lo), float(hi)) for n, a, lo, hi in zip(
        names, ds["band_axis"].values, ds["band_lower"].values, ds["band_upper"].values)]
    return dict(
        A=ds["A"].values, B=ds["B"].values, C=ds["C"].values, D=ds["D"].values,
        state_names=[str(s) for s in ds["state"].values],
        input_names=[str(s) for s in ds["input"].values],
        output_names=[str(s) for s in ds["output"].values],
        n_control=int(ds.attrs["n_control"]), x0=ds["x0"].values, y0=ds["y0"].values,
        M=ds["M"].values, C_damping=ds["C_damping"].values, K=ds["K"].values,
        B_u=ds["B_u"].values, B_w=ds["B_w"].values, B_wdot=ds["B_wdot"].values,
        u0=ds["u0"].values, scenario_name=ds.attrs["scenario_name"],
        input_units=[str(s) for s in ds["input_units"].values],
        output_units=[str(s) for s in ds["output_units"].values], wind_bands=bands,
        method=ds.attrs["method"],
        warnings=[w for w in str(ds.attrs.get("warnings", "")).split("\n") if w],
        info={k[5:]: v for k, v in ds.attrs.items() if k.startswith("info_")})
