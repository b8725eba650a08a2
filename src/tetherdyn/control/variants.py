"""Reports of the controller variants for `tetherdyn control`: the LQG loop's margins and the
MPC's solve times (docs/control.md)."""
from __future__ import annotations

import numpy as np

from tetherdyn.control.closed_loop import ShipLimits, laws_for
from tetherdyn.control.integral import sampled_law
from tetherdyn.control.lqg import lqg_loop, sampled_omega, state_feedback_loop
from tetherdyn.control.margins import disk_margin
from tetherdyn.control.mpc import MpcLaw, solve_time_stats
from tetherdyn.control.performance import linear_gust_response


def variant_report(scenario, lm, design, plant) -> dict:
    """``lqg``: sensors, delay, the filter's spectral radius and the disk margins at the plant
    input of the LQG and the sampled full-state loops; ``mpc``: the QP's size and the solve
    times over the in-plane design gust in the sampled linear loop (no saturation beyond the
    MPC's own constraints)."""
    from tetherdyn.model.build import build_model  # noqa: PLC0415

    control = scenario.control
    model = build_model(scenario)
    u0 = np.asarray(getattr(lm, "u0", np.zeros(lm.n_control)), float)[: lm.n_control]
    lqg, mpc = laws_for(scenario, design, model, u0, lm)
    out: dict = {}
    omega = sampled_omega(control.interval)
    if lqg is not None:
        out["lqg"] = {"sensors": lqg.sensors.names, "channels": lqg.n_meas, "delay_intervals": lqg.delay,
                      "kalman_spectral_radius": lqg.kalman.spectral_radius,
                      "lqg_disk_margin": disk_margin(lqg_loop(lqg), omega),
                      "full_state_disk_margin": disk_margin(
                          state_feedback_loop(plant.Phi, plant.Gamma_u, design, control.interval), omega)}
    if mpc is not None:
        law = MpcLaw(problem=mpc.problem, index=np.arange(len(design.state_names)), fallback=mpc.fallback,
                     thrust_scale=ShipLimits.from_scenario(scenario).max_thrust)
        peaks = linear_gust_response(lm, sampled_law(law.command, design.integral, control.interval),
                                     "in-plane", plant)
        out["mpc"] = {"horizon": control.mpc.horizon, "block": control.mpc.block,
                      "interval_s": control.interval,
                      "variables": int(mpc.problem.H.shape[0]), "constraints": int(mpc.problem.G.shape[0]),
                      "in-plane_linear": peaks, **solve_time_stats(law.log)}
    return out
