"""The stress the sensor noise alone causes through the LQG loop (docs/control.md, section 10).

On vhatb-out-of-plane-jet (``--elements``, default 10; ``--set KEY=VALUE`` changes the
scenario as the CLI's does, e.g. ``--set control.estimator.recovery_thrust=1e6``) the LQG
design of ``[control.estimator]`` is closed around the sampled linear plant, the measurement
noise of the data sheets as its only input. Printed per measured channel: the standard deviation
of the top element's axial stress (where the maximum longitudinal stress lies in these runs)
and of the thrust, each from the closed loop's frequency response,
var = (1/pi) int_0^pi |G(e^{jw})|^2 dw per unit white noise [w in rad per interval]
(independent channels add); the share of the variance below a few frequencies; the disk
margin at the plant input of the LQG loop. Then the nonlinear model is run with the gust's
amplitude zero and noisy sensors (the stress increase is then noise alone), and, with
``--gusts``, the open, full-state and LQG loops of the out-of-plane and in-plane jet cases
(reductions of altitude / stress, and the LQG's as a share of the full state's).

    .venv/bin/python benchmarks/bench_lqg_noise.py [--elements 10] [--set KEY=VALUE ...] [--gusts]
"""
from __future__ import annotations

import argparse
import math

import numpy as np

OMEGA = np.logspace(-5.0, math.log10(0.999 * math.pi), 4000)  # rad per interval (dt = 1 s)
BANDS = (0.03, 0.1, 0.2, 0.5, 1.0, 2.0)  # rad/s
CRIT = ("altitude_deviation_m", "stress_increase_Pa")


def noise_loop(sc):
    """(closed loop from the whitened sensor noises to [top stress, thrusts], LqgDesign, disk margin)."""
    import control

    from tetherdyn.control.design import design_for_scenario
    from tetherdyn.control.lqg import (
        controller_matrices,
        design_lqg,
        lqg_loop,
        plant_states,
        sampled_omega,
    )
    from tetherdyn.control.margins import disk_margin
    from tetherdyn.control.sensors import measurement_matrix
    from tetherdyn.model.build import build_model

    lm, design = design_for_scenario(sc)
    model = build_model(sc)
    dt = sc.control.interval
    lqg = design_lqg(lm, design, model, sc.control.estimator, dt)
    Ac, Bc, Cc, Dc = controller_matrices(lqg)
    p = lqg.plant
    index = plant_states(design, model)
    x0 = np.empty(index.size)
    x0[index] = design.x0[: index.size]
    tube = sc.tether
    area = math.pi / 4.0 * (tube.outer_diameter**2 - tube.inner_diameter**2)
    Ct = np.zeros((1, p.Phi.shape[0]))
    Ct[:, : index.size] = measurement_matrix(model, x0, ["top_tension"])[:, index] / area
    Cx = lqg.C_x
    A = np.block([[p.Phi + p.Gamma_u @ Dc @ Cx, p.Gamma_u @ Cc], [Bc @ Cx, Ac]])
    noise = lqg.sensors.noise  # the plant's sensors (a motion input's reference is read exactly)
    B = np.vstack([p.Gamma_u @ Dc, Bc])[:, : noise.size] * noise[None, :]
    C = np.vstack([np.hstack([Ct, np.zeros((1, Ac.shape[0]))]), np.hstack([Dc @ Cx, Cc])])
    loop = control.ss(A, B, C, np.zeros((C.shape[0], B.shape[1])), dt)
    return loop, lqg, disk_margin(lqg_loop(lqg), sampled_omega(dt))


def main() -> None:
    from tetherdyn.control.margins import frequency_response
    from tetherdyn.control.performance import critical_parameters, reductions
    from tetherdyn.control.run_scenario import run as run_scenario
    from tetherdyn.scenarios.loader import load_scenario, parse_override

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--elements", type=int, default=10)
    ap.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--gusts", action="store_true", help="also run the jet cases (open, full state, LQG)")
    args = ap.parse_args()
    over = {"tether.elements": args.elements, **dict(parse_override(s) for s in args.overrides)}
    lqg_on = {**over, "control.estimator.enabled": True}
    sc = load_scenario("vhatb-out-of-plane-jet", lqg_on)
    loop, lqg, margin = noise_loop(sc)
    g = frequency_response(loop, OMEGA / sc.control.interval)
    psd = np.abs(g) ** 2  # (omega, output, channel)
    var = np.trapezoid(psd, OMEGA, axis=0) / math.pi  # (output, channel)
    print(f"LQG disk margin at the plant input {margin:.3f}; {lqg.n_meas} channels, "
          f"delay {lqg.delay} interval(s)")
    for j, name in enumerate(lqg.sensors.channels):
        thrust = ", ".join(f"{math.sqrt(v) / 1e3:.1f}" for v in var[1:, j])
        print(f"  {name:20s} top stress std {math.sqrt(var[0, j]) / 1e3:6.2f} kPa, thrust std [{thrust}] kN")
    total = psd[:, 0, :].sum(axis=1)
    cum = np.concatenate([[0.0], np.cumsum(0.5 * (total[1:] + total[:-1]) * np.diff(OMEGA))])
    below = [100.0 * np.interp(w * sc.control.interval, OMEGA, cum) / cum[-1] for w in BANDS]
    print(f"all channels: top stress std {math.sqrt(var[0].sum()) / 1e3:.2f} kPa; variance below "
          + ", ".join(f"{w:g} rad/s {b:.0f} %" for w, b in zip(BANDS, below)), flush=True)
    quiet = load_scenario("vhatb-out-of-plane-jet", {**lqg_on, "environment.gusts[0].amplitude": 0.0})
    ds = run_scenario(quiet).dataset
    s = ds["max_longitudinal_stress"].values
    print("nonlinear, gust amplitude 0, noisy sensors: stress increase peak "
          f"{np.max(s - s[0]) / 1e3:.1f} kPa, "
          f"std {np.std(s - s[0]) / 1e3:.1f} kPa over {ds['time'].values[-1]:g} s", flush=True)
    if not args.gusts:
        return
    for case in ("vhatb-out-of-plane-jet", "vhatb-in-plane-jet"):
        peaks = {loop: critical_parameters(run_scenario(load_scenario(case, {**over, **extra})).dataset)
                 for loop, extra in (("open", {"control.enabled": False}), ("full-state", {}),
                                     ("lqg", {"control.estimator.enabled": True}))}
        red = {loop: reductions({k: peaks["open"][k] for k in CRIT}, {k: peaks[loop][k] for k in CRIT})
               for loop in ("full-state", "lqg")}
        r = {loop: [red[loop][f"{k}_reduction_pct"] for k in CRIT] for loop in red}
        share = [100.0 * a / b for a, b in zip(r["lqg"], r["full-state"])]
        print(f"{case}: full state {r['full-state'][0]:.1f} / {r['full-state'][1]:.1f} %, "
              f"LQG {r['lqg'][0]:.1f} / {r['lqg'][1]:.1f} % "
              f"({share[0]:.0f} / {share[1]:.0f} % of full state)", flush=True)


if __name__ == "__main__":
    main()
